# PointMaze_UMaze-v3 (sparse): a point mass steered to a goal in a maze; start and goal cells drawn at each reset.
# state = [observation (x, y, vx, vy), achieved_goal, desired_goal] (float32), 300-step episodes. Reward 1 while
# the point is within 0.45 of the goal, else 0. Its dense twin (the oracle of the test bed) is env=pointmaze_umaze_dense.
name: pointmaze_umaze
family: maze
_registry_: {builder: 'ssrs_torchrl.envs:make_maze_env', schema: 'ssrs_torchrl.schema:ENV'}
id: PointMaze_UMaze-v3
dense_twin: pointmaze_umaze_dense  # the same task with the designer's dense reward: the analysis's oracle
action_type: continuous
base_reward: 0.0        # r0: not at the goal
n_z: 2                  # default N_z for SSRS: the rewards are binary
continuing_task: true   # reaching the goal does not end the episode: the agent must get there and stay
reset_target: false     # the goal stays put within an episode
normalize_obs: true     # standardise the state with statistics from random play (shared with the eval env)
norm_init_steps: 2000   # random env steps used for those statistics
reward_scale: none      # what the backbone sees after shaping: clip (sign) | scale | none
eval_max_steps: 300     # success = at the goal on the episode's last step (as Fetch's is_success)
