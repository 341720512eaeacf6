# @package _global_
# Potential-based SSRS: F = γΦ(s') − Φ(s) from the estimator's R_V head on every sampled transition.
defaults:
  - override /shaping: ssrs_potential
