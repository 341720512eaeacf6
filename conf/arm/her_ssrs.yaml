# @package _global_
# SSRS (paper defaults) on top of HER: does SSRS add anything to the usual fix for sparse goal tasks?
defaults:
  - override /shaping: her_ssrs
