# @package _global_
# The paper's Atari setting for hero: discrete_sac backbone, SSRS-S (entropy augmentation), 30k-transition buffer,
# 1M emulator frames = 250k env steps. Run: python train.py +experiment=paper_hero [shaping=none] [augment=cutout]
defaults:
  - override /env: hero
  - override /algo: discrete_sac
  - override /shaping: ssrs
  - override /augment: entropy

buffer_size: 30000
total_frames: 250000    # env steps (x4 = 1M emulator frames)
init_random_frames: 5000
frames_per_batch: 100
utd: 0.25
eval_every: 25000       # 10 evaluations per run: at 10000 the 25 evaluations take ~17 % of a 250k run, at 25000 ~7 % (benchmarks/perf.py --project)
eval_episodes: 5
