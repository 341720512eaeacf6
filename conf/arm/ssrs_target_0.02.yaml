# @package _global_
# SSRS with the dial named: 2 % of the sampled unlabelled rows shaped (φ*).
defaults:
  - override /shaping: ssrs
shaping:
  target_shaped_fraction: 0.02
