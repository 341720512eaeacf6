# @package _global_
# Hero RAM, several reward values (Z has more to learn), C51 with the paper's buffer, 100k env steps, 3 seeds:
#   python train.py -m hydra/launcher=local +experiment=sparse_hero hydra.sweep.dir=multirun/sparse_hero
defaults:
  - override /env: hero
  - override /algo: c51

buffer_size: 30000
total_frames: 100000
init_random_frames: 5000
frames_per_batch: 100
utd: 0.25
eval_every: 10000
eval_episodes: 5
progress: false
checkpoint:
  every: 25000
hydra:
  sweeper:
    params:
      shaping: none,ssrs
      seed: 0,1,2
