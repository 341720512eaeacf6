# @package _global_
# Calibration of PointMaze Medium (600-step episodes; random play meets no reward in 2000 steps): the plain
# backbone on the sparse task (floor) and its dense twin (oracle), 3 seeds, 300k env steps, evaluated every 10k.
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=calibrate_pointmaze_medium \
#     hydra.sweep.dir=multirun/calibrate_pointmaze_medium
# Rerun the same command to continue an interrupted grid (sweep jobs auto-resume their directory).
defaults:
  - override /algo: ddpg
  - override /shaping: none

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
      env: pointmaze_medium,pointmaze_medium_dense
