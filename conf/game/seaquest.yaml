# @package _global_
# seaquest RAM on the paper's backbone for it (c51: the paper runs Kangaroo and Seaquest on C51, the other three
# games on SAC). Joins a preset, or sweeps games within one: +game=hero,seaquest,kangaroo (see experiment/atari_grid).
defaults:
  - override /env: seaquest
  - override /algo: c51
