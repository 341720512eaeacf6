# @package _global_
# MontezumaRevenge RAM at the paper's budget (250k env steps = 1M emulator frames), its preset (discrete SAC,
# SSRS-S), 3 seeds: plain and SSRS. Every method is expected to score 0 below this budget:
#   python train.py -m hydra/launcher=local +experiment=sparse_montezuma hydra.sweep.dir=multirun/sparse_montezuma
defaults:
  - paper_montezuma
  - _self_

checkpoint:
  every: 25000
progress: false
hydra:
  sweeper:
    params:
      shaping: none,ssrs
      seed: 0,1,2
