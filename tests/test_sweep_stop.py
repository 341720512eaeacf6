"""Ctrl-C of a local sweep while its jobs are saving loses nothing: each finishes its save and returns."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from ssrs_torchrl.train.checkpointing import verify_integrity

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}
ARGS = ["-m", "hydra/launcher=local", "hydra.launcher.n_jobs=2", "seed=0,1", "shaping=none", "total_frames=4000",
        "init_random_frames=100", "frames_per_batch=50", "eval_every=2000", "eval_episodes=1", "batch_size=32",
        "checkpoint.every=250", "progress=false", "env.norm_init_steps=200", "utd=0.25"]


def _saving(sweep: Path) -> bool:
    """Whether a job of the sweep is writing a checkpoint now (torchrl's stage directory exists)."""
    return any(sweep.glob("*/checkpoints/.checkpoint-*.stage-*"))


@pytest.mark.slow
def test_ctrl_c_while_the_jobs_save_then_rerun_resumes_each(tmp_path):
    sweep = tmp_path / "sweep"
    command = [sys.executable, str(ROOT / "train.py"), *ARGS, f"hydra.sweep.dir={sweep}"]
    proc = subprocess.Popen(command, cwd=tmp_path, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)  # its own process group, as a terminal gives it
    jobs = [sweep / f"{k}-fetch_reach-ddpg-none-seed{k}" for k in range(2)]
    deadline = time.time() + 400
    while time.time() < deadline and proc.poll() is None and not (
            all(any(d.glob("checkpoints/checkpoint-*")) for d in jobs) and _saving(sweep)):
        time.sleep(0.002)
    assert proc.poll() is None and _saving(sweep), "no save was under way to signal"
    os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C does: every process of the sweep gets it
    out = proc.communicate(timeout=300)[0].decode()
    assert proc.returncode == 130, out[-3000:]
    assert "Traceback" not in out
    for d in jobs:
        assert "signal 2: checkpoint saved at env step" in (d / "train.log").read_text()
        assert not list((d / "checkpoints").glob(".*")), "a save was cut short"
        for checkpoint in (d / "checkpoints").glob("checkpoint-*"):
            verify_integrity(checkpoint)  # every checkpoint whole, the one being written included
    stopped = {d: json.loads(d.joinpath("checkpoints").glob("checkpoint-*").__next__().joinpath(
        "manifest.json").read_text()) for d in jobs}
    assert len(stopped) == 2
    proc = subprocess.run(command, cwd=tmp_path, env=ENV, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for d in jobs:
        assert json.loads((d / "summary.json").read_text())["env_steps"] == 4000
        history = OmegaConf.to_container(OmegaConf.load(d / "config_history.yaml"))
        assert [h["session"] for h in history] == ["start", "auto-resume"] and history[1]["env_steps"] > 0
