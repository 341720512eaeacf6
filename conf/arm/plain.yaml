# @package _global_
# The test bed's floor: the plain backbone on the sparse task (its oracle is env=<task>_dense with this arm).
defaults:
  - override /shaping: none
