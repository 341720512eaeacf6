# @package _global_
# The supervised estimator (β = 0, no L_QV: conf/arm/supervised.yaml) held at φ* = 2 % of the sampled unlabelled
# rows shaped, as ssrs_target_0.02 is: does a gain at 2 % need SSRS's semi-supervised terms?
defaults:
  - override /shaping: ssrs
shaping:
  beta: 0.0
  monotonicity: false
  target_shaped_fraction: 0.02
