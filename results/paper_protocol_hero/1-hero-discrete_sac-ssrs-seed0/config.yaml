env:
  name: hero
  family: atari
  _registry_:
    builder: ssrs_torchrl.envs:make_atari_env
    schema: ssrs_torchrl.schema:ENV
  id: ALE/Hero-v5
  action_type: discrete
  frame_skip:
  - 2
  - 5
  sticky_actions: 0.0
  base_reward: 0.0
  n_z: 12
  reward_scale: clip
  eval_max_steps: 54000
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
  name: ssrs
  _registry_:
    builder: ssrs_torchrl.shaping.ssrs:SSRSShaping
    schema: ssrs_torchrl.schema:SSRS
    requires:
      sparse_reward: true
    why: SSRS infers the rewards of the transitions that carry r0
  n_z: 12
  threshold: 0.8
  beta: 0.5
  p_u: 0.1
  c: 0.5
  base_supervision: balanced
  monotonicity: true
  strong_mask: false
  labelled_confidence_mask: false
  base_weight: 1.0
  target_shaped_fraction: null
  mode: sample
  relabel_every: 1000
  adaptive_p_u: false
  update_every: 25
  update_every_env_steps: null
  lr: 0.001
  hidden:
  - 128
  - 64
  - 32
  dropout: 0.2
  labelled_capacity: 100000
  labelled_batch_size: 64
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
seed: 0
total_frames: 1000000
init_random_frames: 5000
frames_per_batch: 100
utd: 0.25
batch_size: 256
buffer_size: 30000
eval_every: 50000
eval_exploration: random
eval_episodes: 5
eval_envs: 10
reward_scale: clip
reward_scale_factor: 0.01
threads: 1
device: cpu
progress: false
verbose: false
resume: /work/atari/sweeps/paper_protocol_hero/1-hero-discrete_sac-ssrs-seed0
checkpoint:
  every: 25000
  keep_last: 2
  save_buffer: true
  auto_resume: null
