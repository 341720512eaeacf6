# @package _global_
# The paper's Atari games where rewards are met (Hero, Seaquest, Kangaroo), each on the paper's backbone for it
# (conf/game/), at the paper's schedule (paper_atari: 250k env steps = 1M frames), 3 paired seeds, seeds outermost
# so that a partial grid is balanced (one seed of every cell first). Arms: the plain backbone, SSRS at the paper's
# defaults, and the test bed's best shaping variant (conf/arm/; φ* = 0.02 led the PointMaze Medium test bed).
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=atari_grid \
#     hydra.sweep.dir=multirun/atari_grid
# Rerun the same command to continue an interrupted grid (sweep jobs auto-resume their directory).
defaults:
  - paper_atari

progress: false
# Evaluate the policy discrete SAC learned, its draws, not their argmax: the argmax of its categorical actor
# (target entropy ½ log|A|) stood still in Hero for every 4500-step evaluation episode (return 0 at 25k-100k
# env steps) while its sampled training episodes scored up to 2540. C51 (Seaquest, Kangaroo) stays greedy.
eval_exploration: random
# Play an evaluation episode as long as ALE lets a training episode run (27k env steps = 108k frames): from 75k env
# steps on, Hero episodes last 5200-5500 steps, and the presets' 4500-step cap cut every evaluation episode short
# (2782 against 2812 at 125k env steps, the same policy).
env:
  eval_max_steps: 27000
checkpoint:
  every: 25000
hydra:
  sweeper:
    params:
      seed: 0,1,2
      +game: hero,seaquest,kangaroo
      +arm: plain,ssrs,ssrs_target_0.02
