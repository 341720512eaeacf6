# ALE/MontezumaRevenge-v5 from RAM: 128 bytes scaled to [0, 1], 18 actions, sticky actions 0.25.
# One env step = frame_skip emulator frames; total_frames counts env steps, summary.frames counts emulator frames.
name: montezuma
family: atari
_registry_: {builder: 'ssrs_torchrl.envs:make_atari_env', schema: 'ssrs_torchrl.schema:ENV'}
id: ALE/MontezumaRevenge-v5
action_type: discrete
frame_skip: 4           # passed explicitly: torchrl's GymEnv would otherwise replace v5's 4 with 1
sticky_actions: 0.25
base_reward: 0.0        # r0: most steps give nothing
n_z: 12                 # default N_z for SSRS (the paper's Atari setting)
reward_scale: clip      # what the backbone sees after shaping: clip (sign) | scale | none
eval_max_steps: 4500    # cap per evaluation episode (18k emulator frames); ALE itself cuts at 27k steps
