# DDPG (torchrl.objectives.DDPGLoss): deterministic tanh actor with Gaussian exploration noise.
name: ddpg
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.algos.ddpg:make_ddpg
  schema: ssrs_torchrl.schema:DDPG
  requires: {actions: [continuous]}
hidden_sizes: [256, 256]
gamma: 0.98
tau: 0.005              # soft target-update rate
lr_actor: 1e-3
lr_critic: 1e-3
exploration_noise: 0.2  # std of the Gaussian action noise (actions in [-1, 1])
loss_function: l2
