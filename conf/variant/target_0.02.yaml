# @package shaping
# Name the amount: hold 2 % of the sampled unlabelled rows shaped (the controller steers a logit offset)
target_shaped_fraction: 0.02
