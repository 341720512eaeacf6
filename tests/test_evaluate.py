"""Restoring a run from its directory (read-only) and the two commands that read it: ``evaluate`` and
``analysis.consensus``, end to end on one tiny real FetchReach + SSRS run made by ``train.py``."""
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch

from ssrs_torchrl.errors import ConfigError
from ssrs_torchrl.train.evaluate import parse_args

ROOT = Path(__file__).resolve().parents[1]
TINY = ["total_frames=400", "init_random_frames=100", "frames_per_batch=50", "eval_every=200",
        "eval_episodes=1", "batch_size=32", "progress=false", "checkpoint.every=200"]
OUTPUTS = ("evaluate", "analysis")  # what the commands may write into a run directory


def run_module(*args, cwd):
    env = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}
    return subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True, env=env, timeout=300)


def snapshot(run_dir: Path) -> dict:
    """Every file of a run (outside the commands' own output folders) with its SHA-256."""
    return {str(p.relative_to(run_dir)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(run_dir.rglob("*")) if p.is_file() and p.relative_to(run_dir).parts[0] not in OUTPUTS}


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A 400-step FetchReach DDPG + SSRS run with checkpoints at 200 and 400 env steps."""
    run_dir = tmp_path_factory.mktemp("evaluate") / "run"
    proc = run_module(str(ROOT / "train.py"), "shaping=ssrs", *TINY, f"hydra.run.dir={run_dir}", cwd=run_dir.parent)
    assert proc.returncode == 0, proc.stderr[-3000:]
    names = sorted(p.name for p in (run_dir / "checkpoints").iterdir())
    assert names == ["checkpoint-000000000200", "checkpoint-000000000400"], names
    return run_dir


def test_both_commands_on_a_real_run_leave_it_untouched(tiny_run):
    before = snapshot(tiny_run)

    evaluate = ["-m", "ssrs_torchrl.evaluate", str(tiny_run), "episodes=2", "checkpoint=checkpoint-000000000200"]
    proc = run_module(*evaluate, "video=true", "video_episodes=1", cwd=tiny_run.parent)
    video = not (proc.returncode == 1 and "cannot render headless" in proc.stderr)
    if not video:  # no headless OpenGL on this machine: the error says what to do; evaluate without video
        assert "MUJOCO_GL" in proc.stderr
        warnings.warn(f"video not tested: {proc.stderr.strip()[-300:]}", stacklevel=1)
        proc = run_module(*evaluate, cwd=tiny_run.parent)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "success rate" in proc.stdout
    result = json.loads((tiny_run / "evaluate" / "checkpoint-000000000200.json").read_text())
    assert (result["env"], result["algo"], result["shaping"]) == ("fetch_reach", "ddpg", "ssrs")
    assert result["checkpoint"] == "checkpoint-000000000200" and result["env_steps"] == 200
    assert result["episodes"] == 2 and len(result["returns"]) == 2
    assert math.isfinite(result["return"]) and -50.0 <= result["return"] <= 0.0  # 50 steps of -1 / 0
    assert 0.0 <= result["success_rate"] <= 1.0 and len(result["successes"]) == 2
    assert all(math.isfinite(v) for v in result["shaping_metrics"].values())
    assert "ssrs/heldout_specificity" in result["shaping_metrics"]
    if video:
        (path,) = result["videos"]  # only the first episode was recorded
        assert path.endswith("episode_0_200.pt")
        frames = torch.load(path)
        assert frames.dtype == torch.uint8 and frames.shape[:3] == (1, 25, 3)  # 50 steps, every second, RGB
        assert frames.float().std() > 1.0  # a picture, not a blank frame

    out = tiny_run / "analysis" / "c.png"
    proc = run_module("-m", "ssrs_torchrl.analysis.consensus", str(tiny_run), "--samples", "120", "--repeats", "5",
                      "--clusters", "3", "--out", str(out), cwd=tiny_run.parent)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert out.is_file() and out.stat().st_size > 1000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    a = np.load(out.with_suffix(".npy"))
    assert a.shape == (120, 120)
    assert np.allclose(a, a.T) and np.allclose(np.diag(a), 1.0) and a.min() >= 0.0 and a.max() <= 1.0
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["samples"] == 120 and meta["clusters"] == 3 and meta["embedding"] == "features"
    assert meta["embedding_dim"] == 64 and meta["checkpoint"] == "checkpoint-000000000400"
    reward = np.array(meta["estimated_reward"])
    assert np.all(np.isfinite(reward)) and np.all(np.diff(reward) >= 0)  # matrix rows in reward order
    assert len(set(meta["buffer_index"])) == 120 and max(meta["buffer_index"]) < 400

    assert snapshot(tiny_run) == before  # no checkpoint, metric or config file was written, moved or renamed


def test_restore_skips_an_unreadable_checkpoint_without_renaming_it(tiny_run, tmp_path):
    from ssrs_torchrl.train.runs import RunRestoreError, load_checkpoint_readonly, restore_run

    run_dir = tmp_path / "run"
    shutil.copytree(tiny_run, run_dir, ignore=shutil.ignore_patterns(*OUTPUTS))
    newest = run_dir / "checkpoints" / "checkpoint-000000000400"
    victim = max((p for p in newest.rglob("*.memmap")), key=lambda p: p.stat().st_size)
    victim.write_bytes(victim.read_bytes()[: victim.stat().st_size // 2])  # a truncated tensor file
    before = snapshot(run_dir)

    run = restore_run(run_dir, checkpoint="latest")
    assert run.checkpoint_path.name == "checkpoint-000000000200" and run.state.env_steps == 200
    assert len(run.rb) == 200 and run.cfg.shaping.name == "ssrs"
    assert run.rotation.best() == newest  # checkpoint=best is the 400 one: refused, not swapped for another
    with pytest.raises(RunRestoreError, match="checkpoint-000000000400 is unreadable"):
        load_checkpoint_readonly(run.checkpoint, [newest], fall_back=False)  # what restore_run does for best
    with pytest.raises(RunRestoreError, match="checkpoint-000000000200"):  # a wrong name lists the real ones
        restore_run(run_dir, checkpoint="checkpoint-000000000999")
    assert snapshot(run_dir) == before  # resume= would have renamed it unreadable-checkpoint-...
    assert not list((run_dir / "checkpoints").glob("unreadable-*"))


def test_bad_arguments_are_refused_before_anything_loads(tiny_run, tmp_path):
    assert parse_args([str(tiny_run)])[1] == {"checkpoint": "latest", "video_format": "pt", "video": False,
                                              "video_episodes": 1, "out": None}
    assert parse_args([str(tiny_run), "episodes=7", "video=true"])[1]["episodes"] == 7
    for bad, text in [("epsiodes=3", "epsiodes=3"), ("episodes=0", "episodes"), ("video=maybe", "video"),
                      ("video_format=gif", "video_format"), ("best", "key=value")]:
        with pytest.raises(ConfigError, match=text):
            parse_args([str(tiny_run), bad])
    with pytest.raises(ConfigError, match="no config.yaml"):
        parse_args([str(tmp_path)])
