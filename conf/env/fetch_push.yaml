# FetchPush-v4: goal-conditioned, state = [observation, achieved_goal, desired_goal] (float32), 50-step episodes.
name: fetch_push
family: fetch
_registry_: {builder: 'ssrs_torchrl.envs:make_fetch_env', schema: 'ssrs_torchrl.schema:ENV'}
id: FetchPush-v4
dense_twin: fetch_push_dense  # the same task with the designer's dense reward: the analysis's oracle
action_type: continuous
base_reward: -1.0       # r0: the "nothing happened" reward (failure is -1, success 0)
n_z: 2                  # default N_z for SSRS: the rewards are binary
normalize_obs: true     # standardise the state with statistics from random play (shared with the eval env)
norm_init_steps: 2000   # random env steps used for those statistics
reward_scale: none      # what the backbone sees after shaping: clip (sign) | scale | none
eval_max_steps: 50
