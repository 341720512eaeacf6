# RCP (Kumar, Peng and Levine 2019): reward-conditioned policy, weighted maximum likelihood on replay data.
# Discrete (categorical) or continuous (tanh-Gaussian) actions. Use with shaping=none.
name: rcp
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.train.shaping.rcp:make_rcp
  schema: ssrs_torchrl.schema:RCP
  requires: {shapings: [none]}
  why: "RCP learns from env returns stored with each episode; it is a baseline to SSRS, not a backbone for it"
variant: R              # R: conditioned on return-to-go (RCP-R) | A: on the advantage, with a learned V (RCP-A)
hidden_sizes: [256, 256]
gamma: 0.99             # discount of the return-to-go
lr: 3e-4
beta: 1.0               # temperature of the weights exp((c - b) / beta)
max_weight: 20.0        # weights are clipped at this value
target_scale: 50.0      # the target enters the policy divided by this (keeps the input O(1))
max_grad_norm: 10.0
