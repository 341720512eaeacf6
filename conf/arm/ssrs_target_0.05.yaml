# @package _global_
# SSRS with the dial at φ* = 0.05 of the sampled unlabelled rows shaped (beside ssrs_target_0.02: does more shaping
# help more?).
defaults:
  - override /shaping: ssrs
shaping:
  target_shaped_fraction: 0.05
