# @package _global_
# The placebo at 2 %: a random 2 % of the sampled unlabelled rows given the rewarded value, no estimator
# (beside ssrs_target_0.02, which shapes the same share where its estimator is most confident).
defaults:
  - override /shaping: placebo
shaping:
  fraction: 0.02
