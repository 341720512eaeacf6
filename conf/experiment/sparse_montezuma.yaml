# @package _global_
# MontezumaRevenge RAM at the paper's budget (250k env steps = 1M emulator frames), its preset (discrete SAC,
# SSRS-S), 3 seeds: plain and SSRS. Every method is expected to score 0 below this budget:
#   python train.py -m hydra/launcher=local +experiment=sparse_montezuma hydra.sweep.dir=multirun/sparse_montezuma
defaults:
  - paper_montezuma
  - _self_

eval_every: 10000       # as its committed runs did (the paper preset now evaluates every 25000): new seeds pair with them
checkpoint:
  every: 25000
progress: false
hydra:
  sweeper:
    params:
      seed: 0,1,2       # outermost: one seed of both arms at a time (seed=1,2 continues the committed seed 0)
      shaping: none,ssrs
