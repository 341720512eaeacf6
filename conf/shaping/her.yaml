# HER (hindsight experience replay) through torchrl's HERReplayBuffer; goal-conditioned envs (Fetch, PointMaze).
name: her
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.train.shaping.her:HERShaping
  schema: ssrs_torchrl.schema:HER
  requires: {families: [fetch, maze]}
  why: "HER relabels goals and needs a goal-conditioned env"
her_ratio: 0.8          # fraction of each sampled batch whose goal is relabelled
strategy: future        # future | final | episode | random
