# DQN (torchrl.objectives.DQNLoss), optionally with double-DQN targets.
name: dqn
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.algos.dqn:make_dqn
  schema: ssrs_torchrl.schema:DQN
  requires: {actions: [discrete]}
hidden_sizes: [256, 256]
gamma: 0.99
lr: 1e-4
loss_function: smooth_l1
double_dqn: true
eps_init: 1.0
eps_end: 0.05
eps_steps: 50000
target_update_interval: 500
max_grad_norm: 10.0
