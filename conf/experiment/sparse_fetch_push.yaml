# @package _global_
# Where rewards are really sparse: FetchPush-v4 (plain DDPG fails at 20k steps), DDPG, 100k env steps, 3 seeds.
#   python train.py -m hydra/launcher=local +experiment=sparse_fetch_push hydra.sweep.dir=multirun/sparse_fetch_push
#   python train.py -m hydra/launcher=local +experiment=sparse_fetch_push shaping=ssrs +variant=target_0.02 \
#     hydra.sweep.dir=multirun/sparse_fetch_push_dialled
# Rerun the same command to continue an interrupted grid (sweep jobs auto-resume their directory).
defaults:
  - override /env: fetch_push
  - override /algo: ddpg

total_frames: 100000
eval_every: 5000
progress: false
checkpoint:
  every: 10000
hydra:
  sweeper:
    params:
      shaping: none,her,ssrs
      seed: 0,1,2
