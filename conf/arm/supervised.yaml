# @package _global_
# The supervised estimator SSRS is measured against, relabelling as SSRS does (β = 0, no L_QV).
defaults:
  - override /shaping: ssrs
shaping:
  beta: 0.0
  monotonicity: false
