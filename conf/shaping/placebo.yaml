# A placebo of reward shaping (issue 52's control): a random `fraction` of the sampled unlabelled rows (env reward
# r0) gets the rewarded value (the largest env reward stored so far), with no estimator. Beside SSRS held at the same
# share (shaping.target_shaped_fraction), it says whether SSRS's gain needs its estimator at all.
name: placebo
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.train.shaping.placebo:PlaceboShaping
  schema: ssrs_torchrl.schema:PLACEBO
  requires: {sparse_reward: true}
  why: "the placebo shapes the transitions that carry r0"
fraction: 0.02          # the share of sampled unlabelled rows given the rewarded value, in (0, 1]
