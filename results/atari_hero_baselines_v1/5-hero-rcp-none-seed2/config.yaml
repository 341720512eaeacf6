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
  name: rcp
  _registry_:
    builder: ssrs_torchrl.baselines.rcp:make_rcp
    schema: ssrs_torchrl.schema:RCP
    requires:
      shapings:
      - none
    why: RCP learns from env returns stored with each episode; it is a baseline to
      SSRS, not a backbone for it
  variant: R
  hidden_sizes:
  - 256
  - 256
  gamma: 0.99
  lr: 0.0003
  beta: 1.0
  max_weight: 20.0
  target_scale: 50.0
  max_grad_norm: 10.0
shaping:
  name: none
  _registry_:
    builder: ssrs_torchrl.shaping.base:NoShaping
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
resume: null
checkpoint:
  every: 25000
  keep_last: 2
  save_buffer: true
  auto_resume: null
