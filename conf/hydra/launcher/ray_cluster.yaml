# A sweep on a Ray cluster that is already running (pip install -e ".[ray]" on the driver and every node;
# the sweep directory must be on a filesystem all nodes share): one Ray task per job, one CPU each.
#   ray start --head                       # or an existing cluster: export RAY_ADDRESS=<head>:6379
#   python train.py -m hydra/launcher=ray_cluster seed=0,1,2 shaping=none,ssrs
# No requeue: rerun the command to continue an interrupted sweep (its jobs auto-resume their directories).
defaults:
  - ray

ray:
  init:
    runtime_env:        # a worker starts in its raylet's directory: the jobs' relative paths are the driver's
      env_vars:
        SSRS_DRIVER_CWD: ${hydra.runtime.cwd}
      worker_process_setup_hook: ssrs_torchrl.train.launchers.enter_driver_cwd
    address: ${oc.env:RAY_ADDRESS,auto}  # auto: the cluster `ray start` left on this machine
    # The plugin would set its own object-store size, which ray.init refuses when joining a cluster
    # ("object_store_memory must not be provided"): the cluster's own size stands.
    object_store_memory: null
  remote:
    num_cpus: 1         # a job is one env and one learner on `threads` torch threads (default 1)
