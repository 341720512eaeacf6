# @package _global_
# The FIRST test-bed grid (3 seeds, before the evaluation protocol and provenance were recorded): it made the
# committed results/testbed_pointmaze_medium/ runs; superseded by +experiment=testbed_pointmaze_medium.
# The test bed's arms on PointMaze Medium (DDPG, the calibrated budget, 3 paired seeds; seeds outermost so that a
# partial grid is balanced). The oracle (plain, dense twin) comes from +experiment=calibrate_pointmaze_medium,
# at the same budget and evaluation schedule:
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=testbed_pointmaze_medium_v1 \
#     hydra.sweep.dir=multirun/testbed_pointmaze_medium_v1
# Rerun the same command to continue an interrupted grid (sweep jobs auto-resume their directory).
defaults:
  - override /env: pointmaze_medium
  - override /algo: ddpg

total_frames: 300000
eval_every: 10000
eval_episodes: 10
progress: false
checkpoint:
  every: 20000
hydra:
  sweeper:
    params:
      seed: 0,1,2
      +arm: ssrs,ssrs_potential,ssrs_target_0.02,sors,her,supervised  # the SSRS arms first: a partial grid answers first what the test bed asks
