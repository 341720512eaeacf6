# @package _global_
# The paper's SSRS-ST: SSRS with the monotonicity constraint L_QV (the default, spelled out for sweeps).
shaping:
  monotonicity: true
