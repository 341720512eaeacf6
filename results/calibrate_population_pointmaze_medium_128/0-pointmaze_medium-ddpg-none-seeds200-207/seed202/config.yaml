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
  - 128
  - 128
  gamma: 0.98
  tau: 0.005
  lr_actor: 0.001
  lr_critic: 0.001
  exploration_noise: 0.2
  loss_function: l2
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
seed: 202
seeds: null
population:
  vmap: true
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
resume: /work/calib128/multirun/calibrate_population_pointmaze_medium_128/0-pointmaze_medium-ddpg-none-seeds200-207/seed202
checkpoint:
  every: 20000
  keep_last: 2
  save_buffer: true
  auto_resume: null
