# @package _global_
# The oracle test bed's calibration (DESIGN.md §5): the plain backbone on each PointMaze task's sparse form (the
# floor) and its dense twin (the oracle), 3 seeds, evaluated every 5k env steps so that the success curve says at
# which budget the two separate (dense >= 0.8 while sparse <= 0.3). Seeds outermost: a partial grid stays paired.
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=calibrate_pointmaze \
#     hydra.sweep.dir=multirun/calibrate_pointmaze
# PointMaze Medium: +experiment=calibrate_pointmaze_medium. Rerun the same command to continue an interrupted grid (sweep jobs auto-resume their directory).
defaults:
  - override /algo: ddpg
  - override /shaping: none

total_frames: 150000
eval_every: 5000
eval_episodes: 10
progress: false
checkpoint:
  every: 10000
hydra:
  sweeper:
    params:
      seed: 0,1,2
      env: pointmaze_umaze,pointmaze_umaze_dense
