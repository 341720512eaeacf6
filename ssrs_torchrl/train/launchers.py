"""What the Ray launcher presets need on a cluster's workers.

A Ray task runs in the working directory of its node's raylet, not the driver's, so a relative sweep
directory (the default ``multirun/<time>``, or ``hydra.sweep.dir=multirun/grid``) would land wherever
``ray start`` was typed. ``conf/hydra/launcher/ray_*.yaml`` pass the driver's working directory to the job's
workers (``runtime_env.env_vars``) and name :func:`enter_driver_cwd` as their ``worker_process_setup_hook``.
"""
from __future__ import annotations

import os

DRIVER_CWD = "SSRS_DRIVER_CWD"


def enter_driver_cwd() -> None:
    """Change a Ray worker's working directory to the driver's, before it runs any job."""
    cwd = os.environ.get(DRIVER_CWD)
    if not cwd:
        return
    if not os.path.isdir(cwd):  # another machine, without the driver's filesystem
        raise RuntimeError(f"{DRIVER_CWD}={cwd} does not exist on this Ray node: run the sweep from a directory on a "
                           f"filesystem every node shares, or give an absolute hydra.sweep.dir= on one")
    os.chdir(cwd)
