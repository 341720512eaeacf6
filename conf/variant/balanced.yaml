# @package shaping
# SSRS as configured by default: unlabelled rows supervised as r0 with class balancing (shapes the false positives)
base_weight: 1.0
target_shaped_fraction: null
