# @package _global_
# Calibration of a narrower test-bed backbone for populations (issue 51): the test bed's cell (PointMaze Medium,
# DDPG, 300k env steps, 10 evaluation episodes every 10k, conf/experiment/testbed_pointmaze_medium.yaml) with the
# actor and critic at 64² instead of 256², so that a population reaches its per-seed cost target
# (docs/performance.md). Floor (plain) and oracle (the dense twin), one population of 8 seeds each, seeds 200-207
# (never used by the test bed's seeds 0-9, the pilots' 100-101, or a confirmatory experiment's 1000 onwards).
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=1 +experiment=calibrate_population_pointmaze_medium \
#     +arm=plain,oracle hydra.sweep.dir=multirun/calibrate_population_pointmaze_medium
# Rerun the same command to continue an interrupted calibration (the populations auto-resume their directories).
#
# The criterion, fixed before the runs: the backbone separates floor from oracle when the mean over seeds of
# AUC(oracle) - AUC(floor) (AUC: the mean success over all 30 evaluations) is >= 0.2 at >= 5 seeds (the 256²
# test bed's gap is 0.25 over seeds 0-9). Met: 64² is the backbone of the next experiments. Not met: calibrate
# 128² the same way (a population at 128² is about 3x cheaper per seed than today's single run, not 5x).
defaults:
  - override /env: pointmaze_medium
  - override /algo: ddpg
  - override /shaping: none

algo:
  hidden_sizes: [64, 64]
seeds: [200, 201, 202, 203, 204, 205, 206, 207]
total_frames: 300000
eval_every: 10000
eval_episodes: 10
progress: false
checkpoint:
  every: 20000
