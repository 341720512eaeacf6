# @package _global_
# The paper's continuous-control comparison on FetchReach: DDPG alone, with SSRS, SORS and HER,
# 3 seeds, 20k env steps (all four are at 100 % by then). Run as a sweep: python train.py -m +experiment=compare_fetch
defaults:
  - override /env: fetch_reach
  - override /algo: ddpg

total_frames: 20000
progress: false
hydra:
  sweeper:
    params:
      shaping: none,ssrs,sors,her
      seed: 0,1,2
