# @package _global_
# hero RAM on the paper's backbone for it (discrete_sac: the paper runs Kangaroo and Seaquest on C51, the other three
# games on SAC). Joins a preset, or sweeps games within one: +game=hero,seaquest,kangaroo (see experiment/atari_grid).
defaults:
  - override /env: hero
  - override /algo: discrete_sac
