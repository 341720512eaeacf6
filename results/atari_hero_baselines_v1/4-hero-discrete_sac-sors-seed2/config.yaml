env:
  name: hero
  family: atari
  _registry_:
    builder: ssrs_torchrl.envs:make_atari_env
    schema: ssrs_torchrl.schema:ENV
  id: ALE/Hero-v5
  action_type: discrete
  frame_skip: 4
  sticky_actions: 0.25
  base_reward: 0.0
  n_z: 12
  reward_scale: clip
  eval_max_steps: 27000
algo:
  name: discrete_sac
  _registry_:
    builder: ssrs_torchrl.algos.discrete_sac:make_discrete_sac
    schema: ssrs_torchrl.schema:DISCRETE_SAC
    requires:
      actions:
      - discrete
  hidden_sizes:
  - 256
  - 256
  gamma: 0.99
  tau: 0.005
  lr_actor: 0.0003
  lr_critic: 0.0003
  lr_alpha: 0.0003
  alpha_init: 1.0
  target_entropy_weight: 0.5
  loss_function: l2
  max_grad_norm: 10.0
shaping:
  name: sors
  _registry_:
    builder: ssrs_torchrl.baselines.sors:SORSShaping
    schema: ssrs_torchrl.schema:SORS
  ensemble: 4
  hidden:
  - 64
  - 64
  lr: 0.0003
  trajectories: 200
  update_every: 1000
  updates: 50
  pairs: 16
  ties: half
augment:
  weak:
    name: gaussian
    sigma: 0.1
  strong:
    name: entropy
    n_chunks: 16
model:
  name: mlp
  _registry_:
    builder: ssrs_torchrl.models:make_mlp
    schema: ssrs_torchrl.schema:MLP
  activation: relu
  layer_norm: false
logger:
  backend: csv
seed: 2
total_frames: 250000
init_random_frames: 5000
frames_per_batch: 100
utd: 0.25
batch_size: 256
buffer_size: 30000
eval_every: 25000
eval_exploration: random
eval_episodes: 5
eval_envs: 10
reward_scale: clip
reward_scale_factor: 0.01
threads: 1
device: cpu
progress: false
verbose: false
resume: /work/atari/sweeps/atari_hero_baselines/4-hero-discrete_sac-sors-seed2
checkpoint:
  every: 25000
  keep_last: 2
  save_buffer: true
  auto_resume: null
