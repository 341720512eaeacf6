# Local parallel sweeps through joblib (pip install "ssrs_torchrl[launch]"): one process per job,
# n_jobs at a time (-1: one per CPU core; each job uses `threads` torch threads, default 1).
# Ctrl-C (or a kill of the sweep's process) stops the whole sweep: running jobs save and return, none starts
# after it, exit 128 + signum; rerun the command to continue (ssrs_torchrl/train/stopping.py).
#   python train.py -m hydra/launcher=local seed=0,1,2 shaping=none,ssrs [hydra.launcher.n_jobs=2]
defaults:
  - joblib

n_jobs: -1
