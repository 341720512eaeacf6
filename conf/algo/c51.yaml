# C51 (torchrl.objectives.DistributionalDQNLoss): distributional Q over a fixed support, ε-greedy.
name: c51
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.algos.c51:make_c51
  schema: ssrs_torchrl.schema:C51
  requires: {actions: [discrete]}
hidden_sizes: [256, 256]
num_atoms: 51
v_min: -10.0            # the support must cover the rewards fed to the loss (see reward_scale)
v_max: 10.0
gamma: 0.99
lr: 1e-4
eps_init: 1.0           # ε-greedy, annealed linearly over eps_steps env steps
eps_end: 0.05
eps_steps: 50000
target_update_interval: 500   # hard target update every N backbone updates
max_grad_norm: 10.0
