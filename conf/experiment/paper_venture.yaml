# @package _global_
# The paper's Atari setting for venture: discrete_sac backbone, SSRS-S (entropy augmentation), 30k-transition buffer,
# 1M emulator frames = 250k env steps. Run: python train.py +experiment=paper_venture [shaping=none] [augment=cutout]
defaults:
  - paper_atari
  - /game: venture
