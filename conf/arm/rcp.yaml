# @package _global_
# RCP (reward-conditioned policy): a baseline algorithm of its own, on the env's return, with no shaping.
defaults:
  - override /algo: rcp
  - override /shaping: none
