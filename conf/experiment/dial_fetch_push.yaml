# @package _global_
# How much SSRS shapes and where it lands on FetchPush-v4 (DDPG), the four estimator variants x 3 seeds:
#   python train.py -m +experiment=dial_fetch_push
defaults:
  - override /env: fetch_push
  - override /algo: ddpg
  - override /shaping: ssrs
total_frames: 10000
eval_every: 2000
shaping:
  update_every: 2       # as its committed runs (results/), from before the default became once per episode (25)
hydra:
  sweeper:
    params:
      +variant: balanced,weight_0.1,target_0.02,supervised
      seed: 0,1,2
