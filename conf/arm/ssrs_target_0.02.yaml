# @package _global_
# SSRS with the dial named: 2 % of the sampled unlabelled rows shaped (φ*). The dial is the variant's
# (conf/variant/target_0.02.yaml, which sets it on any SSRS shaping): one preset of the setting, not two.
defaults:
  - /variant: target_0.02
  - override /shaping: ssrs
