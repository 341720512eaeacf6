# FetchPushDense-v4: the dense twin of env=fetch_push (same task, episodes and success rule), rewarded
# -distance(object, goal) at every step. The plain backbone on it is the test bed's oracle.
name: fetch_push_dense
family: fetch
_registry_: {builder: 'ssrs_torchrl.envs:make_fetch_env', schema: 'ssrs_torchrl.schema:ENV'}
id: FetchPushDense-v4
sparse_twin: fetch_push  # the sparse task this env is the oracle of
action_type: continuous
base_reward: null       # a dense reward has no "nothing happened" value: SSRS refuses this env
n_z: 2
normalize_obs: true     # standardise the state with statistics from random play (shared with the eval env)
norm_init_steps: 2000   # random env steps used for those statistics
reward_scale: none      # what the backbone sees after shaping: clip (sign) | scale | none
eval_max_steps: 50
