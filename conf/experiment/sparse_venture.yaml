# @package _global_
# Venture RAM at the paper's budget (250k env steps = 1M emulator frames), its preset (discrete SAC,
# SSRS-S), 3 seeds: plain, SSRS, SSRS dialled (φ* = 0.02), SORS:
#   python train.py -m hydra/launcher=local +experiment=sparse_venture hydra.sweep.dir=multirun/sparse_venture
#   python train.py -m hydra/launcher=local +experiment=sparse_venture shaping=ssrs +variant=target_0.02 \
#     hydra.sweep.dir=multirun/sparse_venture_dialled
defaults:
  - paper_venture
  - _self_

eval_every: 10000       # as its committed runs did (the paper preset now evaluates every 25000): new seeds pair with them
checkpoint:
  every: 25000
progress: false
hydra:
  sweeper:
    params:
      shaping: none,ssrs,sors
      seed: 0,1,2
