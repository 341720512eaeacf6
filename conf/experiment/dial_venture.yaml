# @package _global_
# How much SSRS shapes and where it lands on Venture RAM (discrete SAC), the four estimator variants x 3 seeds:
#   python train.py -m +experiment=dial_venture
defaults:
  - override /env: venture
  - override /algo: discrete_sac
  - override /shaping: ssrs
total_frames: 20000
eval_every: 5000
eval_episodes: 3
shaping:
  update_every: 2       # as its committed runs (results/), from before the default became once per episode (25)
hydra:
  sweeper:
    params:
      +variant: balanced,weight_0.1,target_0.02,supervised
      seed: 0,1,2
