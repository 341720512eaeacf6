# @package _global_
# The paper's Atari protocol as its code ran it, on Hero with the paper's backbone for it (discrete SAC, conf/game/hero):
# v4 env semantics (no sticky actions, frame skip drawn from 2-4 each step), 1M agent steps, the paper's 30k buffer,
# SSRS-S; evaluation every 50k steps (experiment/paper_protocol, docs/atari_protocol.md). Its sweep, seed 0 of the
# plain backbone and SSRS, two jobs at once (~2-3 h each here, 4x the grid's 30-45 min; rerun the command to continue):
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=paper_protocol_hero \
#     hydra.sweep.dir=multirun/paper_protocol_hero
# One run: python train.py +experiment=paper_protocol_hero [shaping=none]
defaults:
  - paper_protocol
  - /game: hero
