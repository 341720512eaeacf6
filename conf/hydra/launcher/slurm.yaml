# SLURM through submitit (pip install "ssrs_torchrl[launch]"): one array task per job, at most
# array_parallelism at once. Before the time limit (signal_delay_s) SLURM sends SIGUSR2: the run saves a
# checkpoint and submitit requeues the job, which resumes from it (checkpoint.auto_resume); up to
# max_num_timeout requeues. Set your partition / account:
#   python train.py -m hydra/launcher=slurm hydra.launcher.partition=cpu +experiment=compare_atari
defaults:
  - submitit_slurm

timeout_min: 240        # per attempt; a 250k-step Atari run takes 40-50 min on one CPU core
cpus_per_task: 2        # the env and the learner; torch uses `threads` of them
mem_gb: 8               # a 100k-transition buffer with checkpoints fits in 2-3 GB
signal_delay_s: 120     # SIGUSR2 this long before the time limit: time to finish a batch and save
max_num_timeout: 5      # requeues after a time-out (0, submitit's default, would lose the run)
array_parallelism: 64
