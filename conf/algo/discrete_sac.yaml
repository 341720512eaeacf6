# Discrete SAC (torchrl.objectives.DiscreteSACLoss): categorical actor, twin Q over actions.
name: discrete_sac
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.algos.discrete_sac:make_discrete_sac
  schema: ssrs_torchrl.schema:DISCRETE_SAC
  requires: {actions: [discrete]}
hidden_sizes: [256, 256]
gamma: 0.99
tau: 0.005
lr_actor: 3e-4
lr_critic: 3e-4
lr_alpha: 3e-4
alpha_init: 1.0
target_entropy_weight: 0.5    # target entropy = weight × log(num_actions)
loss_function: l2
max_grad_norm: 10.0
