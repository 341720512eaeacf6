# SSRS on top of HER: HER relabels goals, then SSRS shapes what is still unrewarded (two replay-buffer
# relabellings composed, in that order). Every key of shaping=ssrs and of shaping=her applies.
defaults:
  - ssrs
  - _self_
name: her_ssrs
_registry_:
  builder: ssrs_torchrl.train.shaping.her_ssrs:HERSSRSShaping
  schema: ssrs_torchrl.schema:HER_SSRS
  requires: {families: [fetch, maze], sparse_reward: true}
  why: "HER relabels goals (a goal-conditioned env) and SSRS infers the rewards of the transitions that carry r0"
her_ratio: 0.8          # HER: fraction of each sampled batch whose goal is relabelled
strategy: future        # HER: future | final | episode | random
