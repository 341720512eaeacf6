# submitit's local executor (pip install "ssrs_torchrl[launch]"): each job a separate process with a
# wall-clock limit; SIGUSR2 30 s before it, then the job is requeued (up to 3 times) and resumes from its
# checkpoint, as on SLURM. For trying pre-emption and requeue on one machine:
#   python train.py -m hydra/launcher=local_submitit hydra.launcher.timeout_min=1 seed=0,1
defaults:
  - submitit_local

timeout_min: 240
