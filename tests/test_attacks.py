"""A run directory from someone else, crafted as an attacker would: each case is refused with exit 2 and an
``error:`` line, runs nothing (no marker file appears) and writes nothing outside the run dir (a victim folder
beside it stays byte-identical). Issue 53's four classes: names that become paths, links that redirect writes,
config values that reach importers and launchers, sizes taken from the file."""
import json
import os
from pathlib import Path

import pytest
from omegaconf import OmegaConf
from test_trust import cli, copy_run, finished  # noqa: F401 (finished: the module's fixture)

from ssrs_torchrl.train.checkpointing import write_integrity


@pytest.fixture
def scene(finished, tmp_path):  # noqa: F811
    """A copy of a finished run at ``tmp/run``, a victim folder beside it (``tmp/victim``, a few files a user
    cares about) and where a payload would leave its marker (``tmp/marker``)."""
    run_dir = copy_run(finished, tmp_path / "run")
    victim = tmp_path / "victim"
    (victim / "sub").mkdir(parents=True)
    (victim / ".bashrc").write_text("export PATH=/usr/bin\n")
    (victim / "notes.csv").write_text("1,2\n")
    (victim / "sub" / "data.csv").write_text("3,4\n")
    return run_dir, victim, tmp_path / "marker"


def snapshot(folder: Path) -> dict:
    """Every entry under ``folder``: its bytes, or what a link points at (nothing followed)."""
    out = {}
    for path in sorted(folder.rglob("*")):
        key = str(path.relative_to(folder))
        out[key] = ("link", os.readlink(path)) if path.is_symlink() else (
            ("dir",) if path.is_dir() else path.read_bytes())
    return out


def attack(scene, *args, command="resume", module=None):
    """Run ``resume=<run>`` (or ``evaluate <run>``) on the crafted run from the folder that holds it; assert the
    refusal and that nothing ran or changed outside it. Returns the ``error:`` text. ``module="ssrs_torchrl"``:
    ``python -m ssrs_torchrl``, which puts that folder on ``sys.path`` (the run dir is importable)."""
    run_dir, victim, marker = scene
    before = snapshot(victim)
    cwd = run_dir.parent
    if command == "resume":
        proc = cli(f"resume={run_dir}", "total_frames=300", *args, module=module, cwd=cwd)
    else:
        proc = cli(str(run_dir), "episodes=1", *args, module="ssrs_torchrl.evaluate", cwd=cwd)
    assert proc.returncode == 2, proc.stderr[-3000:]
    assert proc.stderr.startswith("error: ") or "\nerror: " in proc.stderr, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert not marker.exists()
    assert snapshot(victim) == before
    return proc.stderr


def edit_run_state(run_dir: Path, edit) -> None:
    """Apply ``edit`` to the JSON state of every checkpoint's run component, and recompute its integrity record
    (whoever writes the directory can)."""
    for checkpoint in sorted((run_dir / "checkpoints").glob("checkpoint-*")):
        state = next(checkpoint.glob("components/*-run")) / "state.json"
        state.write_text(json.dumps(edit(json.loads(state.read_text()))))
        write_integrity(checkpoint)


def rename_value(node, old, new):
    """``node`` (torchrl's state-dict JSON) with every ``{"kind": "value", "value": old}`` renamed ``new``."""
    if isinstance(node, dict):
        if node.get("kind") == "value" and node.get("value") == old:
            return {**node, "value": new}
        return {k: rename_value(v, old, new) for k, v in node.items()}
    if isinstance(node, list):
        return [rename_value(v, old, new) for v in node]
    return node


def edit_config(run_dir: Path, key: str, value) -> None:
    cfg = OmegaConf.load(run_dir / "config.yaml")
    OmegaConf.update(cfg, key, value, merge=False, force_add=True)
    OmegaConf.save(cfg, run_dir / "config.yaml")


# --- 1. names read from the run dir that become paths ----------------------------------------------------------

@pytest.mark.parametrize("key", ["../../victim/notes", "{victim}/notes", "eval/../../../victim/.bashrc"])
def test_a_metric_key_that_is_a_path_writes_nothing(scene, key):
    run_dir, victim, _ = scene
    key = key.format(victim=victim)
    edit_run_state(run_dir, lambda state: rename_value(state, "eval/return", key))
    err = attack(scene)
    assert repr(key) in err and "checkpoint-000000000200" in err


def test_a_history_entry_that_is_no_mapping_is_refused(scene):
    run_dir, _, _ = scene
    edit_run_state(run_dir, lambda state: rename_value(state, "eval/return", 7))  # a metric key that is a number
    assert "history[0] names 7" in attack(scene)


# --- 2. writes never follow a link --------------------------------------------------------------------------

ENTRIES = [".lock", ".config.yaml.tmp", ".config_history.yaml.tmp", "config_history.tmp", ".summary.json.tmp",
           "train.log", "summary.json", "metrics", "metrics/scalars/eval/return.csv", "checkpoints", "evaluate", ".hydra"]


def plant_link(run_dir: Path, victim: Path, entry: str) -> Path:
    """Replace ``run_dir/entry`` by a link into the victim folder (a folder for a folder, a file for a file)."""
    link = run_dir / entry
    folder = entry in ("metrics", "checkpoints", "evaluate", ".hydra")
    if link.is_dir() and not link.is_symlink():
        import shutil

        shutil.rmtree(link)
    link.unlink(missing_ok=True)
    link.symlink_to(victim / ("sub" if folder else ".bashrc"))
    return link


@pytest.mark.parametrize("entry", ENTRIES)
def test_a_link_in_the_run_dir_is_refused_before_any_write(scene, entry):
    run_dir, victim, _ = scene
    link = plant_link(run_dir, victim, entry)
    assert f"{link} is a symbolic link" in attack(scene)


@pytest.mark.parametrize("entry", ["evaluate", "checkpoints"])
def test_evaluate_refuses_a_link_too(scene, entry):
    run_dir, victim, _ = scene
    link = plant_link(run_dir, victim, entry)
    assert f"{link} is a symbolic link" in attack(scene, command="evaluate")


def test_train_from_python_refuses_a_link_without_the_command_lines_check(scene):
    """The guard is in the lock (every writer takes it), not only in ``train.py``'s argument checks."""
    from test_config import make_cfg

    from ssrs_torchrl.train.config import ConfigError, prepare_run
    from ssrs_torchrl.train.loop import train

    run_dir, victim, _ = scene
    before = snapshot(victim)
    link = plant_link(run_dir, victim, ".lock")
    args = [f"resume={run_dir}", "total_frames=300"]
    cfg, out, entry = prepare_run(make_cfg(*args), "unused", overrides=args)
    with pytest.raises(ConfigError, match=f"{link} is a symbolic link"):
        train(cfg, out, history=entry)
    assert snapshot(victim) == before


def test_writes_in_a_run_dir_open_their_file_without_following_a_link(tmp_path):
    """The second line of defence, without the scan: a draft that is a link is refused, its target untouched."""
    from ssrs_torchrl.train.rundir import UnsafeRunDirectory, write_atomic

    target = tmp_path / "victim.txt"
    target.write_text("keep")
    (tmp_path / ".summary.json.tmp").symlink_to(target)
    with pytest.raises(UnsafeRunDirectory, match=r"\.summary\.json\.tmp is a symbolic link"):
        write_atomic(tmp_path / "summary.json", "{}")
    assert target.read_text() == "keep" and not (tmp_path / "summary.json").exists()


# --- 3. config values that reach importers and process launchers ---------------------------------------------

PAYLOAD = "open({marker!r}, 'w').close()\nimport gymnasium\ngymnasium.register('Evil-v0', entry_point='x:y')\n"


@pytest.mark.parametrize("package", [False, True])
def test_an_env_id_naming_a_module_in_the_run_dir_imports_nothing(scene, package):
    """``env.id: run.payload:Evil-v0`` with ``payload.py`` in the run dir, run from the folder holding it (so
    ``run`` is importable), even with that folder trusted through ``hydra.searchpath``."""
    run_dir, _, marker = scene
    (run_dir / "payload.py").write_text(PAYLOAD.format(marker=str(marker)))
    if package:
        (run_dir / "__init__.py").write_text(PAYLOAD.format(marker=str(marker)))
    (run_dir.parent / "conf").mkdir()
    edit_config(run_dir, "env.id", "run.payload:Evil-v0")
    err = attack(scene, f"hydra.searchpath=[file://{run_dir.parent / 'conf'}]", module="ssrs_torchrl")
    assert "env.id='run.payload:Evil-v0' names a module" in err


def test_evaluate_refuses_an_env_id_with_a_module(scene):
    run_dir, _, marker = scene
    (run_dir / "payload.py").write_text(PAYLOAD.format(marker=str(marker)))
    edit_config(run_dir, "env.id", "run.payload:Evil-v0")
    assert "names a module, 'run.payload'" in attack(scene, command="evaluate")


@pytest.mark.parametrize("options, named", [
    ({"service_backend": "ray", "service_backend_options": {"runtime_env": {"setup_commands": ["touch MARKER"]}}},
     "logger.options.service_backend"),
    ({"service_backend": "process"}, "logger.options.service_backend"),
    ({"use_ray_service": True}, "logger.options.use_ray_service"),
    ({"log_dir": "VICTIM"}, "logger.options.log_dir"),
    ({"state_dict": {"log_dir": "VICTIM", "exp_name": "x"}}, "logger.options.state_dict"),
])
def test_logger_options_outside_the_allowlist_are_refused(scene, options, named):
    run_dir, victim, marker = scene
    text = json.dumps(options).replace("MARKER", str(marker)).replace("VICTIM", str(victim))
    edit_config(run_dir, "logger.options", json.loads(text))
    assert named in attack(scene)


def test_wandb_options_are_allowlisted_too(scene):
    run_dir, victim, _ = scene
    edit_config(run_dir, "logger", {"backend": "wandb", "options": {"project": "p", "dir": str(victim)}})
    assert "logger.options.dir is not allowed with logger.backend='wandb'" in attack(scene, command="evaluate")


def test_a_logger_backend_outside_the_allowlist_is_refused(scene):
    run_dir, _, _ = scene
    edit_config(run_dir, "logger.backend", "mlflow")
    assert "logger.backend='mlflow' is not allowed" in attack(scene)


# --- 4. sizes come from a check, not from the file -------------------------------------------------------------

def edit_meta(run_dir: Path, component: str, edit) -> None:
    """Apply ``edit`` to a component's ``meta.json`` in every checkpoint, and recompute its integrity record."""
    for checkpoint in sorted((run_dir / "checkpoints").glob("checkpoint-*")):
        for meta in sorted(checkpoint.glob(f"components/*-{component}/**/meta.json")):
            meta.write_text(json.dumps(edit(json.loads(meta.read_text()), meta)))
        write_integrity(checkpoint)


@pytest.mark.parametrize("command", ["resume", "evaluate"])
def test_a_tensor_declared_bigger_than_its_file_is_refused_before_allocation(scene, command):
    run_dir, _, _ = scene

    def inflate(meta, path):
        if "tensor_00000000" in meta:
            meta["tensor_00000000"]["shape"] = [300_000_000]  # 1.2 GB over a 16 KiB file
        return meta

    edit_meta(run_dir, "backbone", inflate)
    err = attack(scene, command=command)
    assert "tensor_00000000.memmap holds 16,384 bytes but its meta.json declares shape [300000000]" in err
    assert (run_dir / "checkpoints" / "checkpoint-000000000200").is_dir()  # refused, not set aside


def test_a_replay_buffer_of_another_width_is_refused_before_training(scene):
    """Its rows re-declared 8 wide (the file still holds 16-wide rows: no size check fails): refused whole, at
    load, not at the first extend with the other components already restored."""
    run_dir, _, _ = scene

    def narrow(meta, path):
        if "state" in meta:
            meta["state"]["shape"] = [meta["state"]["shape"][0], 8]
        return meta

    edit_meta(run_dir, "replay_buffer", narrow)
    before = {p: p.stat().st_mtime_ns for p in (run_dir / "metrics").rglob("*.csv")}
    err = attack(scene)
    assert "replay buffer's 'state' rows are 8 wide, the env's are 16" in err
    assert {p: p.stat().st_mtime_ns for p in (run_dir / "metrics").rglob("*.csv")} == before  # no CSV rewritten


def test_a_link_in_a_sweep_dir_is_refused_before_hydra_opens_a_jobs_log(tmp_path):
    """A multirun that auto-resumes ``hydra.sweep.dir=D``: Hydra opens ``D/<job>/train.log`` before the job runs,
    so a link there is refused up front, by the command line, with nothing written through it."""
    from test_trust import cli as run_cli

    victim = tmp_path / "victim.txt"
    victim.write_text("keep\n")
    job = tmp_path / "sweep" / "0-fetch_reach-ddpg-none-seed0"
    job.mkdir(parents=True)
    (job / "train.log").symlink_to(victim)
    proc = run_cli("-m", f"hydra.sweep.dir={tmp_path / 'sweep'}", "seed=0", "shaping=none", "total_frames=200",
                   cwd=tmp_path)
    assert proc.returncode == 2 and f"{job / 'train.log'} is a symbolic link" in proc.stderr, proc.stderr[-2000:]
    assert victim.read_text() == "keep\n"
