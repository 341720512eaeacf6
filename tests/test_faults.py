"""Every fault of a run directory is named: damaged manifests are set aside and kept, a full disk is an error."""
import logging
import os
import shutil
import subprocess

import pytest
from test_config import make_cfg
from test_trust import cli, copy_run, finished  # noqa: F401 (finished: the module's fixture)

from ssrs_torchrl.train.config import ConfigError, prepare_run
from ssrs_torchrl.train.loop import train


def resume(run_dir, *overrides):
    args = [f"resume={run_dir}", *overrides]
    cfg, out, entry = prepare_run(make_cfg(*args), "unused", overrides=args)
    return train(cfg, out, history=entry)


def test_a_damaged_manifest_is_named_and_its_checkpoint_kept_after_the_next_save(finished, tmp_path, caplog):  # noqa: F811
    run_dir = copy_run(finished, tmp_path / "run")
    newest = run_dir / "checkpoints" / "checkpoint-000000000200"
    manifest = newest / "manifest.json"
    damaged = manifest.read_bytes()[: len(manifest.read_bytes()) // 2]  # cut short
    manifest.write_bytes(damaged)
    with caplog.at_level(logging.WARNING):
        summary = resume(run_dir, "total_frames=300")  # resumes from 100, then saves at 200 and 300
    assert summary["env_steps"] == 300
    kept = run_dir / "checkpoints" / "unreadable-checkpoint-000000000200"
    assert f"checkpoint {newest} is unreadable (its manifest.json cannot be read" in caplog.text
    assert kept.is_dir() and (kept / "manifest.json").read_bytes() == damaged  # not overwritten by the new save at 200
    assert (run_dir / "checkpoints" / "checkpoint-000000000200" / "manifest.json").read_bytes() != damaged


def test_when_no_manifest_is_readable_both_are_named_and_kept(finished, tmp_path, caplog):  # noqa: F811
    run_dir = copy_run(finished, tmp_path / "run")
    damaged = {}
    for path in sorted((run_dir / "checkpoints").glob("checkpoint-*")):
        (path / "manifest.json").write_bytes(os.urandom(300))
        damaged[path.name] = (path / "manifest.json").read_bytes()
    with caplog.at_level(logging.WARNING):
        resume(run_dir, "total_frames=300")
    assert "no readable checkpoint; starting the run from scratch" in caplog.text
    for name, data in damaged.items():
        assert f"{name} is unreadable" in caplog.text
        assert (run_dir / "checkpoints" / f"unreadable-{name}" / "manifest.json").read_bytes() == data


def test_evaluate_names_a_damaged_manifest_and_leaves_it(finished, tmp_path, caplog):  # noqa: F811
    from ssrs_torchrl.train.runs import restore_run

    run_dir = copy_run(finished, tmp_path / "run")
    newest = run_dir / "checkpoints" / "checkpoint-000000000200"
    (newest / "manifest.json").write_text("{")
    with caplog.at_level(logging.WARNING):
        run = restore_run(run_dir, buffer=False)
    assert run.checkpoint_path.name == "checkpoint-000000000100" and f"{newest} is unreadable" in caplog.text
    assert (newest / "manifest.json").read_text() == "{"  # read-only: left as it is


# --- a full disk -----------------------------------------------------------------------------------------------

def test_the_free_space_check_refuses_with_the_numbers(tmp_path, monkeypatch):
    from ssrs_torchrl.train import checkpointing

    last = tmp_path / "checkpoint-000000000100"
    last.mkdir()
    (last / "a.memmap").write_bytes(b"\0" * (3 << 20))
    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(checkpointing.shutil, "disk_usage", lambda p: usage._replace(free=2 << 20))
    with pytest.raises(checkpointing.DiskFull) as info:
        checkpointing.check_free_space(tmp_path, last)
    message = str(info.value)
    assert "2.0 MiB free" in message and f"needs about {checkpointing.needed_bytes(3 << 20) / 2**20:.1f} MiB" in message
    assert str(tmp_path) in message and "resume=" in message
    monkeypatch.setattr(checkpointing.shutil, "disk_usage", lambda p: usage._replace(free=1 << 40))
    checkpointing.check_free_space(tmp_path, last)  # room enough: no error
    checkpointing.check_free_space(tmp_path, None)  # no checkpoint yet: nothing to go by


def test_stage_directories_of_earlier_sessions_are_removed(finished, tmp_path):  # noqa: F811
    run_dir = copy_run(finished, tmp_path / "run")
    stage = run_dir / "checkpoints" / ".checkpoint-000000000300.stage-0123abcd"
    (stage / "components").mkdir(parents=True)
    backup = run_dir / "checkpoints" / ".checkpoint-000000000100.backup-0123abcd"
    backup.mkdir()
    tombstone = run_dir / "checkpoints" / ".checkpoint-000000000050.delete-0123abcd"  # a prune killed mid-way
    (tombstone / "components").mkdir(parents=True)
    resume(run_dir, "total_frames=300")
    assert not stage.exists() and not backup.exists() and not tombstone.exists()
    assert sorted(p.name for p in (run_dir / "checkpoints").iterdir()) == [
        "checkpoint-000000000200", "checkpoint-000000000300"]


@pytest.fixture
def small_disk(tmp_path):
    """A real 9 MB file system (tmpfs), where the machine lets this process mount one."""
    mount = tmp_path / "disk"
    mount.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=9m", "tmpfs", str(mount)], capture_output=True, text=True)
    if proc.returncode:
        pytest.skip(f"no small real file system here (mount -t tmpfs: {proc.stderr.strip() or 'not permitted'}); "
                    "the free-space check is tested directly above")
    yield mount
    subprocess.run(["umount", "-l", str(mount)], capture_output=True)


def test_a_resume_onto_a_nearly_full_disk_is_refused_with_the_numbers(finished, small_disk, tmp_path):  # noqa: F811
    run_dir = small_disk / "run"
    shutil.copytree(finished, run_dir, ignore=shutil.ignore_patterns("checkpoint-000000000100"))
    filler = small_disk / "filler"
    free = shutil.disk_usage(small_disk).free
    last = sum(p.stat().st_size for p in (run_dir / "checkpoints" / "checkpoint-000000000200").rglob("*") if p.is_file())
    filler.write_bytes(b"\0" * max(0, free - last // 2))  # room for half a checkpoint
    before = sorted(p.relative_to(run_dir) for p in run_dir.rglob("*"))
    proc = cli(f"resume={run_dir}", "total_frames=300", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.startswith("error: the disk holding ") and " MiB free" in proc.stderr and "needs about" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not list((run_dir / "checkpoints").glob(".*stage-*"))  # no stage directory left
    assert sorted(p.relative_to(run_dir) for p in run_dir.rglob("*") if ".hydra" not in p.parts) == [
        p for p in before if ".hydra" not in p.parts]  # nothing of the run lost, nothing added


def test_a_disk_that_fills_during_the_run_stops_it_at_the_next_checkpoint(finished, tmp_path, monkeypatch):  # noqa: F811
    from ssrs_torchrl.train import checkpointing

    run_dir = copy_run(finished, tmp_path / "run")
    usage, calls = shutil.disk_usage(tmp_path), []

    def filling(path):  # room at the session's start, none at its first checkpoint
        calls.append(path)
        return usage._replace(free=(1 << 40) if len(calls) == 1 else 1 << 20)

    monkeypatch.setattr(checkpointing.shutil, "disk_usage", filling)
    with pytest.raises(ConfigError, match=r"the disk holding .* is nearly full: 1.0 MiB free"):
        resume(run_dir, "total_frames=400")
    assert len(calls) == 2 and sorted(p.name for p in (run_dir / "checkpoints").iterdir()) == [
        "checkpoint-000000000100", "checkpoint-000000000200"]  # the checkpoints it had, intact
    monkeypatch.undo()
    assert resume(run_dir, "total_frames=400")["env_steps"] == 400  # room again: it continues


# --- faults that were tracebacks (issue 53) --------------------------------------------------------------------

def test_an_unresolvable_interpolation_on_the_command_line_is_an_error_line(tmp_path):
    proc = cli("total_frames=${nope}", f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.startswith("error: total_frames=${nope} cannot be resolved")
    assert "Traceback" not in proc.stderr and not (tmp_path / "run").exists()


@pytest.mark.parametrize("damage", ["- a\n- b: !!python/name:os.system\n", "session: start\n", "- 1\n- 2\n"])
def test_a_damaged_config_history_is_refused_before_config_yaml_is_rewritten(finished, tmp_path, damage):  # noqa: F811
    run_dir = copy_run(finished, tmp_path / "run")
    (run_dir / "config_history.yaml").write_text(damage)
    config = (run_dir / "config.yaml").read_bytes()
    proc = cli(f"resume={run_dir}", "total_frames=300", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.startswith(f"error: {run_dir / 'config_history.yaml'} is damaged")
    assert "Traceback" not in proc.stderr
    assert (run_dir / "config.yaml").read_bytes() == config
    assert (run_dir / "config_history.yaml").read_text() == damage


def test_a_logger_backend_that_is_not_installed_is_an_error_line(tmp_path):
    from importlib.util import find_spec

    if find_spec("tensorboard") is not None:
        pytest.skip("tensorboard is installed here")
    proc = cli("logger=tensorboard", f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.startswith("error: logger=tensorboard: the tensorboard package is not")
    assert "pip install" in proc.stderr and "Traceback" not in proc.stderr and not (tmp_path / "run").exists()


def test_a_new_runs_first_checkpoint_that_cannot_fit_is_refused(small_disk, tmp_path):
    """No checkpoint on disk to go by: the run's state sizes the first one (else SIGBUS on tmpfs, or ENOSPC)."""
    from test_trust import TINY

    filler = small_disk / "filler"
    filler.write_bytes(b"\0" * max(0, shutil.disk_usage(small_disk).free - (2 << 20)))  # 2 MiB left: a run takes ~3
    proc = cli(*TINY, f"hydra.run.dir={small_disk / 'run'}", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.startswith("error: the disk holding ") and "with no checkpoint yet" in proc.stderr
    assert "Traceback" not in proc.stderr and not list(small_disk.rglob(".*stage-*"))


def test_the_disk_message_never_prints_one_number_for_free_and_needed(tmp_path, monkeypatch):
    from ssrs_torchrl.train import checkpointing

    last = tmp_path / "checkpoint-000000000100"
    last.mkdir()
    (last / "a.memmap").write_bytes(b"\0" * 1000)
    needed = checkpointing.needed_bytes(1000)
    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(checkpointing.shutil, "disk_usage", lambda p: usage._replace(free=needed - 100))
    with pytest.raises(checkpointing.DiskFull) as info:
        checkpointing.check_free_space(tmp_path, last)
    free, need = str(info.value).split(" free, and the next checkpoint needs about ")
    assert free.rsplit(": ", 1)[-1] != need.split(" (", 1)[0]
