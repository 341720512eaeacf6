# @package _global_
# The paper's Atari setting for kangaroo: c51 backbone, SSRS-S (entropy augmentation), 30k-transition buffer,
# 1M emulator frames = 250k env steps. Run: python train.py +experiment=paper_kangaroo [shaping=none] [augment=cutout]
defaults:
  - paper_atari
  - /game: kangaroo
