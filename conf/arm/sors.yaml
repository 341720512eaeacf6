# @package _global_
# SORS: a reward learned from ranking trajectories by return.
defaults:
  - override /shaping: sors
