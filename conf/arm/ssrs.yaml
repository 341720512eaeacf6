# @package _global_
# SSRS with the paper's defaults.
defaults:
  - override /shaping: ssrs
