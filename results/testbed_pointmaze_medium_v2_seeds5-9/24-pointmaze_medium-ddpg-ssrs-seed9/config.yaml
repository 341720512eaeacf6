env:
  name: pointmaze_medium
  family: maze
  _registry_:
    builder: ssrs_torchrl.envs:make_maze_env
    schema: ssrs_torchrl.schema:ENV
  id: PointMaze_Medium-v3
  dense_twin: pointmaze_medium_dense
  action_type: continuous
  base_reward: 0.0
  n_z: 2
  continuing_task: true
  reset_target: false
  normalize_obs: true
  norm_init_steps: 2000
  reward_scale: none
  eval_max_steps: 600
algo:
  name: ddpg
  _registry_:
    builder: ssrs_torchrl.algos.ddpg:make_ddpg
    schema: ssrs_torchrl.schema:DDPG
    requires:
      actions:
      - continuous
  hidden_sizes:
  - 256
  - 256
  gamma: 0.98
  tau: 0.005
  lr_actor: 0.001
  lr_critic: 0.001
  exploration_noise: 0.2
  loss_function: l2
shaping:
  name: ssrs
  _registry_:
    builder: ssrs_torchrl.shaping.ssrs:SSRSShaping
    schema: ssrs_torchrl.schema:SSRS
    requires:
      sparse_reward: true
    why: SSRS infers the rewards of the transitions that carry r0
  n_z: 2
  threshold: 0.8
  beta: 0.0
  p_u: 0.1
  c: 0.5
  base_supervision: balanced
  monotonicity: false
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
seed: 9
total_frames: 300000
init_random_frames: 1000
frames_per_batch: 50
utd: 0.5
batch_size: 256
buffer_size: 100000
eval_every: 10000
eval_exploration: deterministic
eval_episodes: 10
eval_envs: 10
reward_scale: none
reward_scale_factor: 0.01
threads: 1
device: cpu
progress: false
verbose: false
resume: null
checkpoint:
  every: 20000
  keep_last: 2
  save_buffer: true
  auto_resume: null
