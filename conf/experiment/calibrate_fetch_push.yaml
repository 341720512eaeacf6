# @package _global_
# Calibration of FetchPush (50-step episodes): the plain backbone on the sparse task (floor) and on
# FetchPushDense (oracle), 3 seeds, up to 500k env steps, evaluated every 10k, so that the success curve says at
# which budget (if any) the two separate. Plain DDPG, SSRS and HER all stayed at 0.06 final-3 on FetchPush at 100k.
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=calibrate_fetch_push \
#     hydra.sweep.dir=multirun/calibrate_fetch_push
# Rerun the same command to continue an interrupted grid (sweep jobs auto-resume their directory).
defaults:
  - override /algo: ddpg
  - override /shaping: none

total_frames: 500000
eval_every: 10000
eval_episodes: 10
progress: false
checkpoint:
  every: 20000
hydra:
  sweeper:
    params:
      seed: 0,1,2
      env: fetch_push_dense,fetch_push  # the oracle first: whether it ever reaches 0.8 decides if the task can judge shaping
