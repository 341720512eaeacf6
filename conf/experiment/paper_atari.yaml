# @package _global_
# The paper's Atari schedule, shared by every paper_<game> preset and the atari_grid sweep: SSRS-S (entropy
# augmentation), 30k-transition buffer, 1M emulator frames = 250k env steps. The game and its backbone come from
# +game=<game> (conf/game/): python train.py +experiment=paper_atari +game=hero, the same as +experiment=paper_hero.
# SSRS is the default shaping (conf/config.yaml), so it is not named here: a sweep's +arm=<arm> (conf/arm/) comes
# before +experiment in a job's overrides, and an `override /shaping` here would overrule the arm's.
defaults:
  - override /augment: entropy

buffer_size: 30000
total_frames: 250000    # env steps (x4 = 1M emulator frames)
init_random_frames: 5000
frames_per_batch: 100
utd: 0.25
eval_every: 25000       # 10 evaluations per run: at 10000 the 25 evaluations take ~17 % of a 250k run, at 25000 ~7 % (benchmarks/perf.py --project)
eval_episodes: 5
