# PointMaze_UMazeDense-v3: the dense twin of env=pointmaze_umaze (same maze, dynamics, episodes and success rule),
# rewarded exp(-distance to goal) at every step. The plain backbone on it is the test bed's oracle.
name: pointmaze_umaze_dense
family: maze
_registry_: {builder: 'ssrs_torchrl.envs:make_maze_env', schema: 'ssrs_torchrl.schema:ENV'}
id: PointMaze_UMazeDense-v3
sparse_twin: pointmaze_umaze  # the sparse task this env is the oracle of
action_type: continuous
base_reward: null       # a dense reward has no "nothing happened" value: SSRS and SORS refuse this env
n_z: 2
continuing_task: true
reset_target: false
normalize_obs: true
norm_init_steps: 2000
reward_scale: none
eval_max_steps: 300
