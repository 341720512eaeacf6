"""A run directory from someone else cannot run code: no pickle is loaded, builders come from an allowlist."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf
from tensordict import NonTensorData, TensorDict
from test_config import make_cfg

from ssrs_torchrl.checkpointing import SafeStateDict, UnsafeCheckpoint, unsafe_cause, write_integrity
from ssrs_torchrl.trainer import train

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}
TINY = ["total_frames=200", "init_random_frames=100", "frames_per_batch=50", "eval_every=100", "eval_episodes=1",
        "batch_size=32", "checkpoint.every=100", "progress=false", "env.norm_init_steps=200", "utd=0.25",
        "shaping=none", "logger=csv"]


class Boom:
    """Unpickling it runs ``touch <marker>``: the pickle names ``os.system`` only, so no class is needed to load it."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("trust") / "run"
    train(make_cfg(*TINY), run_dir)
    return run_dir


def copy_run(src, dst):
    shutil.copytree(src, dst)
    return dst


def plant_pickle(checkpoint: Path, marker: Path) -> Path:
    """Add a pickled ``NonTensorData`` entry to a state dict's tensordict payload, and recompute the checkpoint's
    integrity record as whoever wrote the directory can. Returns the pickle file."""
    state = sorted(checkpoint.glob("components/*/state"))[0]
    scratch = checkpoint.parent / ".scratch"
    TensorDict({"evil": NonTensorData(Boom(marker))}, []).memmap(scratch)
    shutil.move(scratch / "evil", state / "evil")
    shutil.rmtree(scratch)
    meta = json.loads((state / "meta.json").read_text())
    meta["evil"] = {"type": "NonTensorData"}
    (state / "meta.json").write_text(json.dumps(meta))
    write_integrity(checkpoint)
    return state / "evil" / "other.pickle"


def cli(*args, module=None, cwd=None):
    command = ["-m", module] if module else [str(ROOT / "train.py")]
    return subprocess.run([sys.executable, *command, *args], capture_output=True, text=True, env=ENV, cwd=cwd,
                          timeout=600)


def test_the_planted_pickle_is_live_for_torchrls_own_loader(tmp_path):
    """The attack the guards answer: torchrl's state-dict adapter unpickles the entry (a FutureWarning is all)."""
    from torchrl.checkpoint import Checkpoint

    marker = tmp_path / "marker"
    Checkpoint(net=torch.nn.Linear(2, 1)).save(tmp_path / "ck")
    plant_pickle(tmp_path / "ck", marker)
    with pytest.warns(FutureWarning, match="pickled non-tensor"):
        Checkpoint(net=torch.nn.Linear(2, 1)).load(tmp_path / "ck", strict="ignore")
    assert marker.exists()


def test_the_safe_adapter_refuses_a_pickle_without_the_file_scan(tmp_path):
    """The second guard alone (the file scan bypassed): tensordict's load with pickling off."""
    from torchrl.checkpoint import Checkpoint

    marker = tmp_path / "marker"
    Checkpoint(net=torch.nn.Linear(2, 1)).save(tmp_path / "ck")
    plant_pickle(tmp_path / "ck", marker)
    target = Checkpoint().register("net", torch.nn.Linear(2, 1), adapter=SafeStateDict())
    with pytest.raises(Exception) as info:
        target.load(tmp_path / "ck")
    assert isinstance(unsafe_cause(info.value), UnsafeCheckpoint) and not marker.exists()


@pytest.mark.parametrize("command", ["resume", "evaluate"])
def test_a_crafted_checkpoint_is_refused_and_runs_nothing(finished, tmp_path, command):
    run_dir = copy_run(finished, tmp_path / "run")
    marker = tmp_path / "marker"
    newest = sorted((run_dir / "checkpoints").glob("checkpoint-*"))[-1]
    planted = plant_pickle(newest, marker)
    before = sorted(p.relative_to(run_dir) for p in run_dir.rglob("*"))
    if command == "resume":
        proc = cli(f"resume={run_dir}", "total_frames=300", cwd=tmp_path)
    else:
        proc = cli(str(run_dir), "episodes=1", module="ssrs_torchrl.evaluate", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.startswith("error: ") and str(planted.relative_to(run_dir)) in proc.stderr
    assert "Traceback" not in proc.stderr and not marker.exists()
    assert newest.is_dir()  # refused, not set aside as unreadable nor skipped for the older checkpoint
    after = sorted(p.relative_to(run_dir) for p in run_dir.rglob("*") if not p.is_relative_to(run_dir / ".hydra"))
    assert [p for p in after if not p.parts[0] == ".hydra"] == [p for p in before if not p.parts[0] == ".hydra"]
