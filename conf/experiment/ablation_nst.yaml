# @package _global_
# The paper's SSRS-NST ablation: SSRS without the monotonicity constraint L_QV.
# Combine with a setting: python train.py +experiment=[paper_kangaroo,ablation_nst]
shaping:
  monotonicity: false
