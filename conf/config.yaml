# ssrs_torchrl: the top-level config. Every key can be overridden on the command line, e.g.
#   python train.py env=fetch_reach algo=sac shaping=none seed=3 total_frames=40000
defaults:
  - env: fetch_reach
  - algo: ddpg
  - shaping: ssrs
  - augment: entropy
  - model: mlp
  - logger: csv
  - _self_

seed: 0                 # every random stream (torch, numpy, random, each env, each transform) from (seed, stream name)
seeds: null             # a population: e.g. [0,1,2,3] trains those seeds side by side in one process, one run
                        # directory each (<run dir>/seed<k>/, each a single run at its seed); seed= is then unused
population:
  vmap: true            # members' DDPG policy calls and updates as one vmapped call (false: each member's own,
                        # which reproduces the single runs to the last digit; a population of one always does)
total_frames: 20000     # env steps (agent steps) to collect; Atari emulator frames = env steps × env.frame_skip
init_random_frames: 1000  # env steps of uniform-random actions before learning starts
frames_per_batch: 50    # env steps per collector batch (one Fetch episode)
utd: 0.5                # backbone gradient updates per collected env step (25 per 50-step episode)
batch_size: 256         # replay-buffer sample size
buffer_size: 100000     # replay-buffer capacity (transitions)
eval_every: 2000        # env steps between evaluations
eval_exploration: deterministic  # deterministic: each policy's mode (argmax, mean) | random: a stochastic policy samples
eval_episodes: 10       # episodes per evaluation; episode i is seeded from (seed, "eval/<i>"), the same each evaluation
eval_envs: 10           # of them played side by side (one SerialEnv, one policy call per step); no effect on the numbers
reward_scale: ${env.reward_scale}  # backbone reward after shaping: clip (sign) | scale | none; Z keeps raw rewards
reward_scale_factor: 0.01  # multiplier for reward_scale=scale
threads: 1              # torch CPU threads; 1 is fastest for these small MLPs
device: cpu             # cpu | cuda | cuda:N
progress: true          # tqdm progress bar
verbose: false          # also show library notices (torchrl's INFO lines, gymnasium-robotics' import notice)
resume: null            # a run directory to continue from its latest readable checkpoint (see README)

checkpoint:
  every: 5000           # env steps between checkpoints (0: only at the end and on SIGTERM / Ctrl-C)
  keep_last: 2          # newest checkpoints kept, besides the best one
  save_buffer: true     # include the replay buffer (false saves disk; a resumed run then refills it)
  auto_resume: null     # resume the run already in the output dir (a requeued or rerun sweep job); null: on in
                        # multirun, off in a single run (which then refuses a directory holding a run)

hydra:
  run:  # a resumed run continues in its own directory
    dir: ${ssrs.or:${resume},runs/${env.name}/${algo.name}-${shaping.name}/${ssrs.seed_label:${seed},${seeds}}_${now:%Y%m%d-%H%M%S}}
  output_subdir: .hydra/${now:%Y%m%d-%H%M%S}-${ssrs.pid:}  # one record per session (its pid: two in one second)
  sweep:
    dir: multirun/${now:%Y%m%d-%H%M%S}
    subdir: ${hydra.job.num}-${env.name}-${algo.name}-${shaping.name}-${ssrs.seed_label:${seed},${seeds}}  # short; job num keeps it unique
  callbacks:
    stop_local_sweep:  # a signal stops a local (joblib) sweep as a whole: ssrs_torchrl/train/stopping.py
      _target_: ssrs_torchrl.train.stopping.StopLocalSweep
  job:
    name: train         # train.log, whichever entry point runs (train.py, ssrs-train, python -m ssrs_torchrl)
    chdir: false
  help:
    app_name: "ssrs-train (train.py in a checkout)"
