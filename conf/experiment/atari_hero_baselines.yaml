# @package _global_
# The baselines of the Atari grid on Hero only (issue 22: "SORS and RCP on Hero only, 3 seeds"): SORS on Hero's
# paper backbone (discrete SAC) and RCP, at the grid's schedule (atari_grid), 3 paired seeds, seeds outermost.
# Their plain and SSRS partners are the grid's Hero cells. +game comes before +arm in a job's overrides, so the
# arm's algo (rcp) wins over the game's backbone.
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=atari_hero_baselines \
#     hydra.sweep.dir=multirun/atari_hero_baselines
defaults:
  - atari_grid

hydra:
  sweeper:
    params:
      seed: 0,1,2
      +game: hero
      +arm: sors,rcp
