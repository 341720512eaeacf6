# @package _global_
# The confirmatory experiment of issue 52, as docs/confirmatory.md fixed it before its first run: PointMaze Medium,
# DDPG at the backbone the population calibration chose: 128² (seeds 200-207, code 1f251d9: floor AUC 0.291, oracle
# 0.493, mean gap 0.202 >= 0.2, SD 0.077; 64² had missed at 0.156), the test bed's protocol (300k env steps, 10
# evaluation episodes every 10k, paired by seed), fresh seeds from 1000, n = 40 seeds per cell by the plan's rule
# (the smallest multiple of 8 at or above n_for(0.22 x gap) with the calibrated gap 0.202 and SD(d) = 0.10: n_for
# gives 33), each cell as populations of 8 seeds (vmapped DDPG): 8 cells x 5 populations = 40 jobs.
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=confirm_pointmaze_medium \
#     +arm=plain,oracle,ssrs_target_0.02,ssrs,supervised_target_0.02,placebo_0.02,ssrs_target_0.005,ssrs_target_0.05 \
#     hydra.sweep.dir=multirun/confirm_pointmaze_medium
# Rerun the same command, from a checkout of the same commit, to continue an interrupted experiment (each
# population auto-resumes its directory). One look: python -m ssrs_torchrl.analysis.confirm <the runs> prints the
# analysis only when every planned run has finished. The arms go on the command line, after +experiment= (a
# sweeper puts its own params first: an arm listed here would lose its env to the one below).
defaults:
  - override /env: pointmaze_medium
  - override /algo: ddpg
  - override /shaping: none  # the floor, where no +arm= is given

algo:
  hidden_sizes: [128, 128]
total_frames: 300000
eval_every: 10000
eval_episodes: 10
progress: false
checkpoint:
  every: 20000
hydra:
  sweeper:
    params:
      # outermost: every arm runs a block of 8 seeds before the next block starts, so a partial grid is balanced
      seeds: '[1000,1001,1002,1003,1004,1005,1006,1007],[1008,1009,1010,1011,1012,1013,1014,1015],[1016,1017,1018,1019,1020,1021,1022,1023],[1024,1025,1026,1027,1028,1029,1030,1031],[1032,1033,1034,1035,1036,1037,1038,1039]'
