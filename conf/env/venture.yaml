# ALE/Venture-v5 from RAM: 128 bytes scaled to [0, 1], 18 actions, sticky actions 0.25.
# One env step = frame_skip emulator frames; total_frames counts env steps, summary.frames counts emulator frames.
name: venture
family: atari
_registry_: {builder: 'ssrs_torchrl.envs:make_atari_env', schema: 'ssrs_torchrl.schema:ENV'}
id: ALE/Venture-v5
action_type: discrete
# v5's semantics. v4's (the paper's code ran <Game>-ram-v4): sticky_actions=0 and frame_skip=[2, 5], as
# experiment/paper_protocol sets them. A [low, high] frame skip is ALE's (low, high) tuple: each env step
# draws its skip uniformly from low to high - 1 (high is exclusive: [2, 5] is 2, 3 or 4 frames), and
# summary.frames counts the mean.
frame_skip: 4           # passed explicitly: torchrl's GymEnv would otherwise replace v5's 4 with 1
sticky_actions: 0.25    # ALE's repeat_action_probability: the chance each emulator frame repeats the previous action
base_reward: 0.0        # r0: most steps give nothing
n_z: 12                 # default N_z for SSRS (the paper's Atari setting)
reward_scale: clip      # what the backbone sees after shaping: clip (sign) | scale | none
eval_max_steps: 4500    # cap per evaluation episode (18k emulator frames); ALE itself cuts at 27k steps
