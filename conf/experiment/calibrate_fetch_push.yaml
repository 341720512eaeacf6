# @package _global_
# Calibration of FetchPush (50-step episodes): the plain backbone on FetchPushDense (the oracle) and on the sparse
# task (the floor), DDPG and SAC, 3 seeds, up to 500k env steps, evaluated every 10k, so that the success curves say
# at which budget (if any) the two separate, and with which backbone. Plain DDPG, SSRS and HER all stayed at 0.06
# final-3 on FetchPush at 100k.
# The oracle runs first, one seed of each backbone at a time: if it cannot reach 0.8 the task cannot judge a
# shaping whatever the floor does, and RESULTS.md's calibration table says so as soon as one seed makes it
# unreachable ("does not separate: ... even if its missing seeds all scored 1"); stop the sweep there.
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=calibrate_fetch_push \
#     hydra.sweep.dir=multirun/calibrate_fetch_push
# Rerun the same command to continue an interrupted grid (sweep jobs auto-resume their directory).
defaults:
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
      env: fetch_push_dense,fetch_push  # outermost: the oracle's runs first
      seed: 0,1,2
      algo: ddpg,sac
