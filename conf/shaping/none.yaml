# The plain backbone: same loop, no reward shaping.
name: none
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.train.shaping.base:NoShaping
