# @package _global_
# Potential-based SSRS: F = γΦ(s') − Φ(s) from the estimator's R_V head on every sampled transition, at the scale
# the potential pilot chose (+experiment=pilot_potential_pointmaze_medium, docs/testbed.md): 50 = 1/(1−γ) at the
# test bed's γ = 0.98, Φ in units of the return of staying at the goal.
defaults:
  - override /shaping: ssrs_potential
shaping:
  potential_scale: 50
