# @package _global_
# SSRS vs SORS vs the plain backbone on one Atari game (the paper's setting), 2 seeds.
# Run as a sweep: python train.py -m +experiment=compare_atari [env=kangaroo algo=c51]
# and RCP on the same budget: python train.py -m +experiment=compare_atari algo=rcp hydra.sweeper.params.shaping=none
defaults:
  - override /env: seaquest
  - override /algo: c51

buffer_size: 30000
total_frames: 250000
init_random_frames: 5000
frames_per_batch: 100
utd: 0.25
eval_every: 10000
eval_episodes: 5
progress: false
hydra:
  sweeper:
    params:
      shaping: none,ssrs,sors
      seed: 0,1
