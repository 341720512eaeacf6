env:
  name: fetch_push
  family: fetch
  _registry_:
    builder: ssrs_torchrl.envs:make_fetch_env
    schema: ssrs_torchrl.schema:ENV
  id: FetchPush-v4
  action_type: continuous
  base_reward: -1.0
  n_z: 2
  normalize_obs: true
  norm_init_steps: 2000
  reward_scale: none
  eval_max_steps: 50
algo:
  name: ddpg
  _registry_:
    builder: ssrs_torchrl.algos.ddpg:make_ddpg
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
  name: her
  _registry_:
    builder: ssrs_torchrl.baselines.her:HERShaping
    schema: ssrs_torchrl.schema:HER
    requires:
      families:
      - fetch
    why: HER relabels goals and needs a goal-conditioned env
  her_ratio: 0.8
  strategy: future
augment:
  weak:
    name: gaussian
    sigma: 0.1
  strong:
    name: entropy
    n_chunks: 16
logger:
  backend: csv
seed: 2
total_frames: 100000
init_random_frames: 1000
frames_per_batch: 50
utd: 0.5
batch_size: 256
buffer_size: 100000
eval_every: 5000
eval_episodes: 10
reward_scale: none
reward_scale_factor: 0.01
threads: 1
device: cpu
progress: false
verbose: false
resume: /work/exp_runs/sparse_fetch_push/5-fetch_push-ddpg-her-seed2
checkpoint:
  every: 10000
  keep_last: 2
  save_buffer: true
  auto_resume: null
