# A sweep on a Ray the launcher starts on this machine for the sweep, and stops after it
# (pip install -e ".[ray]"): one Ray task per job, `remote.num_cpus` CPUs each, so cores / num_cpus jobs at once.
#   python train.py -m hydra/launcher=ray_local seed=0,1,2 shaping=none,ssrs [hydra.launcher.ray.init.num_cpus=2]
# No requeue: rerun the command to continue an interrupted sweep (its jobs auto-resume their directories).
defaults:
  - ray

ray:
  init:
    runtime_env:        # a worker starts in its raylet's directory: the jobs' relative paths are the driver's
      env_vars:
        SSRS_DRIVER_CWD: ${hydra.runtime.cwd}
      worker_process_setup_hook: ssrs_torchrl.train.launchers.enter_driver_cwd
    num_cpus: null      # null: every core of this machine
  remote:
    num_cpus: 1         # a job is one env and one learner on `threads` torch threads (default 1)
