# SAC (torchrl.objectives.SACLoss): tanh-Gaussian actor, twin Q critics, learned temperature.
name: sac
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.algos.sac:make_sac
  schema: ssrs_torchrl.schema:SAC
  requires: {actions: [continuous]}
hidden_sizes: [256, 256]
gamma: 0.98
tau: 0.005
lr_actor: 3e-4
lr_critic: 3e-4
lr_alpha: 3e-4
alpha_init: 1.0
loss_function: l2
