# @package _global_
# The paper's Atari protocol as its code (Tianshou) ran it, issue 38; shared by paper_protocol_<game>, or
# +experiment=paper_protocol +game=<game> for any game. Two differences from paper_atari (docs/atari_protocol.md):
# - the v4 env semantics: gym.make("<Game>-ram-v4") played without sticky actions and with a frame skip drawn
#   from 2, 3, 4 at every step (ALE's (2, 5), high exclusive), here on ALE/<Game>-v5 given those two values;
# - "1000k frames" read as Tianshou counts env_step: 1M agent steps (~3M emulator frames at the mean skip of 3;
#   summary.frames counts that mean), four times paper_atari's 250k.
# The rest is paper_atari's (SSRS-S, the 30k-transition buffer, warm-up, update ratio), evaluated as the Atari grid
# evaluates (discrete SAC samples; episodes end at ALE's own 108k-frame cap, at most 54k steps at skip 2).
# Evaluation every 50k env steps (20 per run) keeps it under ~10 % of a run: the grid's Hero evaluations took ~5 ms
# a batched step of 5 episodes (~28 s for a 5.6k-step v5 episode) against ~8 ms per training step; v4's skip of 3
# stretches an episode of the same play to ~7.5k steps (~37 s), against 50k × 8 ms = 400 s of training: ~8 %.
# At 25k it would be ~15 %. Seaquest's shorter episodes cost ~1-4 %.
# Sweep: seed 0 (outermost: a later seed= list stays balanced), the plain backbone and SSRS (conf/arm/).
defaults:
  - paper_atari

total_frames: 1000000   # agent (env) steps: the 1M-agent-step reading of the paper's "1000k frames"
eval_every: 50000       # 20 evaluations of 5 episodes: ~8 % of a Hero run (header)
eval_exploration: random  # as atari_grid: discrete SAC's argmax stood still in Hero; C51 is greedy either way
progress: false
env:
  sticky_actions: 0.0   # v4: no sticky actions (v5: 0.25)
  frame_skip: [2, 5]    # v4: ALE's (2, 5), each step's skip drawn from 2, 3, 4 (high exclusive); v5: 4
  eval_max_steps: 54000  # never before ALE's own cap (108k frames = 54k steps at the smallest skip), as training
checkpoint:
  every: 25000
hydra:
  sweeper:
    params:
      seed: 0
      +arm: plain,ssrs
