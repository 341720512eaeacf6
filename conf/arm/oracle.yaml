# @package _global_
# The test bed's oracle: the plain backbone on the task's dense twin (env.dense_twin). Hydra cannot read the twin's
# name from the env, so this arm names the maze the test bed uses (pointmaze_medium); elsewhere pass env=<task>_dense.
defaults:
  - override /env: pointmaze_medium_dense
  - override /shaping: none
