# @package _global_
# The potential pilot: which potential_scale the test bed's ssrs_potential arm runs at, chosen before its seeds
# run, on seeds outside the test bed's (100, 101) and a third of its budget. Φ ∈ [0, 1] against Q values near
# 1/(1−γ) = 50 barely moves anything (PBRS acts like initialising Q with Φ), so the scales span 1 to 1/(1−γ) (Φ in
# units of the return of staying at the goal). Read ssrs/potential_bonus_abs against train/q_mean, and the success.
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=pilot_potential_pointmaze_medium \
#     hydra.sweep.dir=multirun/pilot_potential_pointmaze_medium
defaults:
  - override /env: pointmaze_medium
  - override /algo: ddpg
  - override /shaping: ssrs_potential

total_frames: 100000
eval_every: 10000
eval_episodes: 10
progress: false
checkpoint:
  every: 20000
hydra:
  sweeper:
    params:
      seed: 100,101
      shaping.potential_scale: 1,10,50
