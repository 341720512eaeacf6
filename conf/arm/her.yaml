# @package _global_
# Hindsight experience replay (goal relabelling): the usual fix for sparse goal tasks.
defaults:
  - override /shaping: her
