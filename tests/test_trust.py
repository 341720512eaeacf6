"""A run directory from someone else cannot run code: no pickle is loaded, builders come from an allowlist."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from conftest import child_env
from omegaconf import OmegaConf
from tensordict import NonTensorData, TensorDict
from test_config import make_cfg

from ssrs_torchrl.train.checkpointing import SafeStateDict, UnsafeCheckpoint, unsafe_cause, write_integrity
from ssrs_torchrl.train.loop import train

ROOT = Path(__file__).resolve().parents[1]
ENV = child_env(ROOT)  # the child imports this checkout's package (``-m ssrs_torchrl.evaluate`` runs elsewhere)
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
    assert [p for p in after if p.parts[0] != ".hydra"] == [p for p in before if p.parts[0] != ".hydra"]


# --- builders from an allowlist ------------------------------------------------------------------------------

def tamper(run_dir: Path, **sections) -> None:
    """Edit the run's saved config: ``section={key: value}`` merged into that section."""
    cfg = OmegaConf.load(run_dir / "config.yaml")
    for section, values in sections.items():
        cfg[section] = OmegaConf.merge(cfg.get(section, {}), values)
    OmegaConf.save(cfg, run_dir / "config.yaml")


@pytest.mark.parametrize("command", ["resume", "evaluate"])
def test_a_config_naming_subprocess_run_is_refused_and_runs_nothing(finished, tmp_path, command):
    run_dir = copy_run(finished, tmp_path / "run")
    marker = tmp_path / "marker"
    # model=... is built with its own section as the argument: its keys become subprocess.run's argv
    tamper(run_dir, model={"_registry_": {"builder": "subprocess:run"}})
    cfg = OmegaConf.load(run_dir / "config.yaml")
    cfg.model = OmegaConf.create({"touch": 1, str(marker): 1, **OmegaConf.to_container(cfg.model)})
    OmegaConf.save(cfg, run_dir / "config.yaml")
    if command == "resume":
        proc = cli(f"resume={run_dir}", "total_frames=300", cwd=tmp_path)
    else:
        proc = cli(str(run_dir), "episodes=1", module="ssrs_torchrl.evaluate", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.startswith("error: ") and "model._registry_.builder='subprocess:run'" in proc.stderr
    assert "Traceback" not in proc.stderr and not marker.exists() and not (tmp_path / "_registry_").exists()


def test_an_entry_outside_the_allowlist_is_refused_before_it_is_imported(tmp_path, monkeypatch):
    from ssrs_torchrl import registry
    from ssrs_torchrl.train.config import ConfigError, validate_config

    (tmp_path / "conf").mkdir()
    (tmp_path / "loud_module.py").write_text(f"open({str(tmp_path / 'imported')!r}, 'w').close()\nSCHEMA = None\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    cfg = make_cfg()
    cfg.algo._registry_.schema = "loud_module:SCHEMA"  # schemas are imported first, during validation
    with pytest.raises(ConfigError, match=r"algo._registry_.schema='loud_module:SCHEMA' names a module outside"):
        validate_config(cfg)
    assert not (tmp_path / "imported").exists()
    with pytest.raises(ConfigError, match="outside"):
        registry.load("posix:system")  # a built-in module has no file beside any config directory
    try:  # the user passes that config directory: its neighbour module is theirs, and is imported
        registry.allow_search_paths([f"file://{tmp_path / 'conf'}"])
        registry.check_allowed("loud_module:SCHEMA", "algo._registry_.schema")
        assert registry.load("loud_module:SCHEMA") is None and (tmp_path / "imported").exists()
    finally:
        registry.allow_search_paths([])


def test_resume_compares_the_saved_registry_with_this_checkouts(finished, tmp_path):
    """A builder of the project's own, but not the one the run's algo names, is a change like any other."""
    from ssrs_torchrl.train.config import ConfigError, prepare_run

    run_dir = copy_run(finished, tmp_path / "run")
    tamper(run_dir, algo={"_registry_": {"builder": "ssrs_torchrl.algos.sac:make_sac"}})
    args = [f"resume={run_dir}"]
    with pytest.raises(ConfigError, match=r"algo._registry_.builder \(ssrs_torchrl.algos.sac:make_sac -> "
                                          r"ssrs_torchrl.algos.ddpg:make_ddpg\)"):
        prepare_run(make_cfg(*args), "unused", overrides=args)
    # auto-resume (a rerun sweep job composing the same cell) compares it too
    cfg = make_cfg(*TINY, "checkpoint.auto_resume=true")
    with pytest.raises(ConfigError, match=r"algo._registry_.builder \(ssrs_torchrl.algos.sac:make_sac -> "):
        prepare_run(cfg, str(run_dir), overrides=[])


# --- every refusal an error: line, exit 2 ----------------------------------------------------------------------

def test_an_interpolation_in_the_saved_config_is_refused(finished, tmp_path):
    from ssrs_torchrl.train.config import ConfigError, prepare_run

    run_dir = copy_run(finished, tmp_path / "run")
    path = run_dir / "config.yaml"
    path.write_text(path.read_text().replace("seed: 0", "seed: ${nope}"))
    args = [f"resume={run_dir}"]
    with pytest.raises(ConfigError, match=r"seed=\$\{nope\} is an interpolation"):
        prepare_run(make_cfg(*args), "unused", overrides=args)


@pytest.mark.parametrize("damage", ["bad_value", "cut_short", "interpolation"])
def test_evaluate_validates_the_saved_config_as_resume_does(finished, tmp_path, capsys, damage):
    from ssrs_torchrl.train import evaluate

    run_dir = copy_run(finished, tmp_path / "run")
    path = run_dir / "config.yaml"
    text = path.read_text()
    if damage == "bad_value":
        path.write_text(text.replace("eval_episodes: 1", "eval_episodes: abc"))
        match = "eval_episodes='abc' is not allowed"
    elif damage == "cut_short":
        path.write_text("\n".join(text.splitlines()[:20]) + "\n")
        match = "lacks"
    else:
        path.write_text(text.replace("seed: 0", "seed: ${oc.env:HOME}"))
        match = "is an interpolation"
    assert evaluate.main([str(run_dir), "episodes=1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and match in err and str(path) in err
    assert not (run_dir / "evaluate").exists()  # a refusal leaves no empty directory


def _read_only_dir(tmp_path) -> Path:
    """A directory this process cannot write in: a read-only tmpfs (root) or a 0555 directory (a user)."""
    target = tmp_path / "ro"
    target.mkdir()
    if os.geteuid() != 0:
        target.chmod(0o555)
        return target
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(target)], capture_output=True).returncode:
        pytest.skip("running as root where mount is not permitted: no directory is read-only to this process")
    return target


def test_a_new_run_into_a_read_only_directory_is_refused(tmp_path):
    target = _read_only_dir(tmp_path)
    try:
        proc = cli(*TINY, f"hydra.run.dir={target / 'run'}", cwd=tmp_path)
        assert proc.returncode == 2 and proc.stderr.startswith(f"error: cannot create the run directory {target / 'run'}")
        assert "hydra.run.dir" in proc.stderr and "Traceback" not in proc.stderr
    finally:
        subprocess.run(["umount", str(target)], capture_output=True) if os.geteuid() == 0 else target.chmod(0o755)


def test_run_directories_with_spaces_and_non_ascii_names_work(tmp_path):
    run_dir = tmp_path / "shared runs" / "été 1"
    proc = cli(*TINY, "total_frames=100", f"hydra.run.dir={run_dir}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    proc = cli(f"resume={run_dir}", "total_frames=200", cwd=tmp_path)  # unquoted, as a shell passes it
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert json.loads((run_dir / "summary.json").read_text())["env_steps"] == 200
    proc = cli(f"resume='{run_dir}'", "total_frames=200", cwd=tmp_path)  # quoted for Hydra: the same directory
    assert proc.returncode == 0 and "already finished" in proc.stdout, proc.stderr[-2000:]


def test_a_refused_second_writer_keeps_the_live_runs_records(finished, tmp_path):
    import time

    from ssrs_torchrl.train import rundir

    run_dir = copy_run(finished, tmp_path / "run")
    now = time.time()  # the live run's records for every second the refused one may start in
    live = {time.strftime("%Y%m%d-%H%M%S", time.localtime(now + i)) + "-1" for i in range(-1, 120)}
    for name in live | {n[:-2] for n in live}:  # with and without a pid, as main named them
        (run_dir / ".hydra" / name).mkdir(parents=True)
    with rundir.hold(run_dir):
        proc = cli(f"resume={run_dir}", cwd=tmp_path)
    assert proc.returncode == 2 and "being written by" in proc.stderr
    assert {p.name for p in (run_dir / ".hydra").iterdir()} == live | {n[:-2] for n in live}


def test_the_saved_config_is_replaced_atomically(tmp_path, monkeypatch):
    from ssrs_torchrl.train import rundir
    from ssrs_torchrl.train.config import save_run_config

    (tmp_path / "config.yaml").write_text("seed: 0\n")

    def cut_short(fd, data):  # a kill (or a full disk) halfway through the write
        os.write(fd, data[:2])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(rundir, "_write_all", cut_short)
    with pytest.raises(OSError):
        save_run_config(OmegaConf.create({"seed": 1}), tmp_path)
    assert (tmp_path / "config.yaml").read_text() == "seed: 0\n"
