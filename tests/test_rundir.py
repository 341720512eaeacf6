"""A run directory nothing can corrupt: one writer, all-or-nothing loads, no silent defaults, clear refusals."""
import csv
import errno
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import child_env
from omegaconf import OmegaConf
from test_config import make_cfg

from ssrs_torchrl.train import rundir
from ssrs_torchrl.train.checkpointing import write_integrity
from ssrs_torchrl.train.cli import _Unbreakable, refusal
from ssrs_torchrl.train.config import ConfigError, prepare_run
from ssrs_torchrl.train.loop import train

ROOT = Path(__file__).resolve().parents[1]
ENV = child_env(ROOT)  # the children (train.py, tests/_killer.py) import this checkout's package
# 400 env steps: evaluations at 100..400, checkpoints at 100..400 (the last two kept)
SMALL = ["total_frames=400", "init_random_frames=100", "frames_per_batch=50", "eval_every=100", "eval_episodes=1",
         "batch_size=32", "checkpoint.every=100", "checkpoint.keep_last=2", "progress=false", "env.norm_init_steps=200",
         "utd=0.25", "logger=csv"]


def eval_steps(run_dir):
    path = run_dir / "metrics" / "scalars" / "eval" / "return.csv"
    return [int(r[0]) for r in csv.reader(path.open())] if path.exists() else []


def resume(run_dir, *overrides):
    """What ``train.py resume=<dir>`` does, in process: prepare_run, then train."""
    args = [f"resume={run_dir}", *overrides]
    cfg, out, entry = prepare_run(make_cfg(*args), "unused", overrides=args)
    return train(cfg, out, history=entry)


def cli(*args, cwd=None, **kw):
    return subprocess.run([sys.executable, str(ROOT / "train.py"), *args], cwd=cwd, capture_output=True, text=True,
                          env=ENV, timeout=600, **kw)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted run, and a copy stopped at step 200 (its checkpoints at 100 and 200, its logs up to 200)."""
    root = tmp_path_factory.mktemp("reference")
    straight = train(make_cfg(*SMALL, "shaping=ssrs", "shaping.update_every=2"), root / "straight")
    stopped = root / "stopped"
    train(make_cfg(*SMALL, "shaping=ssrs", "shaping.update_every=2", "total_frames=200"), stopped)
    (stopped / "summary.json").unlink()  # as a run killed after its checkpoint at 200 leaves it
    cfg = OmegaConf.load(stopped / "config.yaml")
    cfg.total_frames = 400
    OmegaConf.save(cfg, stopped / "config.yaml")
    return straight, stopped


def copy_run(src, dst):
    shutil.copytree(src, dst)
    return dst


def test_a_load_that_fails_partway_starts_really_from_scratch(reference, tmp_path, monkeypatch):
    straight, stopped = reference
    run_dir = copy_run(stopped, tmp_path / "run")
    from ssrs_torchrl.train.shaping.ssrs import SSRSShaping

    def incompatible(self, state, strict=True):  # the plug-in fails after the loop's counters were restored
        raise RuntimeError('Missing key(s) in state_dict: "controller.offset"')

    with monkeypatch.context() as m:
        m.setattr(SSRSShaping, "load_state_dict", incompatible)
        summary = resume(run_dir)
    # both checkpoints were unreadable: the run is the uninterrupted one, step for step
    assert [h["env_steps"] for h in summary["eval_history"]] == [100, 200, 300, 400]
    assert summary["eval_history"] == straight["eval_history"] and summary["updates"] == straight["updates"]
    assert eval_steps(run_dir) == [100, 200, 300, 400]
    aside = [p for p in run_dir.iterdir() if p.name.startswith("replaced-")]
    assert len(aside) == 1 and eval_steps(aside[0]) == [100, 200]  # what it had logged is kept, not overwritten


def test_a_second_writer_is_refused_naming_the_holder(reference, tmp_path):
    _, stopped = reference
    run_dir = copy_run(stopped, tmp_path / "run")
    with rundir.hold(run_dir):
        with pytest.raises(rundir.RunDirectoryBusy, match=rf"being written by pid {os.getpid()} on .* since "):
            resume(run_dir)
        proc = cli(f"resume={run_dir}")
        assert proc.returncode == 2 and f"pid {os.getpid()}" in proc.stderr
    assert eval_steps(run_dir) == [100, 200]  # nothing written by either refused writer
    resume(run_dir)  # released: the run continues
    assert eval_steps(run_dir) == [100, 200, 300, 400]


@pytest.mark.parametrize("damage", ["no_algo_section", "cut_short", "not_yaml", "bad_value"])
def test_a_damaged_saved_config_is_refused_and_nothing_is_touched(reference, tmp_path, damage):
    _, stopped = reference
    run_dir = copy_run(stopped, tmp_path / "run")
    path = run_dir / "config.yaml"
    text = path.read_text()
    if damage == "no_algo_section":
        cfg = OmegaConf.load(path)
        del cfg["algo"]
        OmegaConf.save(cfg, path)
        match = r"config.yaml lacks algo"
    elif damage == "cut_short":
        path.write_text("\n".join(text.splitlines()[:12]) + "\n")
        match = r"config.yaml lacks .*damaged"
    elif damage == "not_yaml":
        path.write_text(text[:200] + "\n  - : [unclosed\n")
        match = r"config.yaml is unreadable"
    else:
        path.write_text(text.replace("eval_episodes: 1", "eval_episodes: -3"))
        match = r"config.yaml fails its schema: eval_episodes=-3"
    before = {p.relative_to(run_dir): p.read_bytes() for p in run_dir.rglob("*") if p.is_file()}
    with pytest.raises(ConfigError, match=match):
        resume(run_dir)
    after = {p.relative_to(run_dir): p.read_bytes() for p in run_dir.rglob("*") if p.is_file()}
    assert after == before


def test_resume_accepts_the_runs_own_values_and_refuses_a_change(reference):
    _, stopped = reference
    same = ["env=fetch_reach", "algo=ddpg", "shaping=ssrs", "seed=0"]
    cfg, _, _ = prepare_run(make_cfg(*same, f"resume={stopped}"), "unused", overrides=[*same, f"resume={stopped}"])
    assert (cfg.env.name, cfg.algo.name, cfg.seed) == ("fetch_reach", "ddpg", 0)
    with pytest.raises(ConfigError, match=r"seed=3 cannot change"):
        prepare_run(make_cfg("seed=3", f"resume={stopped}"), "unused", overrides=["seed=3", f"resume={stopped}"])
    with pytest.raises(ConfigError, match=r"algo=sac cannot change"):
        prepare_run(make_cfg("algo=sac", f"resume={stopped}"), "unused", overrides=["algo=sac", f"resume={stopped}"])


def test_refusals_are_messages_not_tracebacks_and_leave_no_directory(tmp_path):
    proc = cli("resume=runs/does/not/exist", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.startswith("error: resume=runs/does/not/exist: no config.yaml")
    assert not (tmp_path / "runs").exists()  # the directory it named is not created
    proc = cli("env.id=FetchNope-v4", "total_frames=100", cwd=tmp_path)
    assert proc.returncode == 2 and "error: env.id='FetchNope-v4' cannot be made" in proc.stderr
    assert "Traceback" not in proc.stderr and not (tmp_path / "runs").exists()  # no empty run directory left
    proc = cli("shaping.threshold=1.5", cwd=tmp_path)
    assert proc.returncode == 2 and "shaping.threshold=1.5" in proc.stderr and not (tmp_path / "runs").exists()
    read_only = refusal(OSError(errno.EROFS, os.strerror(errno.EROFS), "/runs/x/config.yaml"))
    assert read_only.startswith("cannot write /runs/x/config.yaml (Read-only file system)") and "hydra.run.dir" in read_only


def test_a_full_disk_keeps_the_last_checkpoint_and_names_the_disk(reference, tmp_path, monkeypatch):
    _, stopped = reference
    run_dir = copy_run(stopped, tmp_path / "run")
    import ssrs_torchrl.train.loop as trainer

    real, calls = trainer.save_checkpoint, []

    def full(*args, **kwargs):  # the checkpoint at 300 runs out of space halfway through
        calls.append(kwargs.get("step"))
        path = real(*args, **kwargs)
        (path / "integrity.json").unlink()  # a save cut short: never verified
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    with monkeypatch.context() as m:
        m.setattr(trainer, "save_checkpoint", full)
        with pytest.raises(OSError) as info:
            resume(run_dir)
    message = refusal(info.value)
    assert calls == [300] and "is full" in message and "MiB free" in message and "resume=" in message
    summary = resume(run_dir)  # the run continues from the intact checkpoint at 200
    assert eval_steps(run_dir) == [100, 200, 300, 400] and summary["env_steps"] == 400


def test_a_broken_stream_swallows_writes():
    read, write = os.pipe()
    os.close(read)
    stream = _Unbreakable(os.fdopen(write, "w", buffering=1))
    for _ in range(3):
        assert stream.write("x" * 10 + "\n") == 11  # EPIPE: dropped, never raised
    stream.flush()


@pytest.mark.slow
def test_ctrl_c_behind_a_dead_tee_still_saves(tmp_path):
    run_dir = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, str(ROOT / "train.py"), *SMALL, "total_frames=20000", "checkpoint.every=0",
                             "progress=true",  # the bar writes to the dead pipe at every batch
                             "shaping=none", f"hydra.run.dir={run_dir}"], cwd=tmp_path, env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    deadline = time.time() + 300
    while time.time() < deadline and len(eval_steps(run_dir)) < 2:
        time.sleep(0.1)
    proc.stdout.close()  # `| tee log` is gone (the same Ctrl-C killed it)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=120) == 130
    saved = sorted((run_dir / "checkpoints").glob("checkpoint-*"))
    assert saved and (saved[-1] / "integrity.json").is_file()  # the stop's own checkpoint


def test_the_evaluation_checks_where_it_writes_before_it_runs(reference, tmp_path, capsys):
    from ssrs_torchrl.train import evaluate

    _, stopped = reference
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert evaluate.main([str(stopped), f"out={blocker}/evaluate"]) == 2
    assert "pass out=<a writable directory>" in capsys.readouterr().err
    assert evaluate.main([str(stopped), f"out={tmp_path / 'elsewhere'}", "episodes=1"]) == 0
    out = capsys.readouterr().out
    assert "return" in out and f"written to {tmp_path / 'elsewhere'}" in out
    assert not (stopped / "evaluate").exists()  # out= leaves the run directory as it was


def test_a_run_says_where_it_is_and_how_it_ended(tmp_path):
    proc = cli(*SMALL, "shaping=none", "total_frames=200", cwd=tmp_path)
    lines = [line for line in proc.stdout.splitlines() if line.strip()]
    assert proc.returncode == 0 and "run directory: " in lines[0] and "/runs/fetch_reach/ddpg-none/seed0_" in lines[0]
    assert "done: 200 env steps, best eval success_rate" in lines[-1] and " min" in lines[-1]
    (log,) = (tmp_path / "runs").rglob("train.log")
    assert "run directory:" in log.read_text() and "done:" in log.read_text()


# --- the torture test: kills aimed at each phase of a save, damage to what will be loaded, a second writer ---------
#
# Each trial copies the run stopped at 200 (checkpoints 100 and 200), does one thing to it, resumes it to 400 and
# checks: every evaluation in its CSV once, and the evaluation history equal to the uninterrupted run's wherever the
# run is deterministic. A resumed run is bit-identical up to its resume point only (the rebuilt collector resets the
# env: README, "What a resumed run does not reproduce"), so entries up to the checkpoint the trial must load from
# are compared; a run that must start over is compared whole. Each guard has trials that fail without it: the lock
# (a second writer), verify_integrity (a changed history value, a flipped tensor byte) and the all-or-nothing load
# (every checkpoint failing after some components loaded).

KILLER = Path(__file__).with_name("_killer.py")


def _session(run_dir, *args, phase=None, cwd):
    command = [str(KILLER), phase] if phase else [str(ROOT / "train.py")]
    return subprocess.Popen([sys.executable, *command, f"resume={run_dir}", *args], cwd=cwd, env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _edit_state(checkpoint: Path, component: str, edit) -> None:
    """Apply ``edit`` to a component's decoded state-dict schema (``state.json``)."""
    (path,) = checkpoint.glob(f"components/*-{component}/state.json")
    schema = json.loads(path.read_text())
    edit(schema)
    path.write_text(json.dumps(schema))


def _history_value(schema) -> None:
    """Change the first evaluation's return in the run component's state (valid JSON, another number)."""
    items = dict((k["value"], v) for k, v in schema["items"])
    first = items["history"]["items"][0]
    for key, value in first["items"]:
        if key["value"] == "eval/return":
            value["value"] += 7.0


def _break_keys(schema) -> None:
    schema["items"][0][1] = {"kind": "tensor", "key": "tensor_99999999", "device": "cpu"}


def _trial(kind: str, run_dir: Path, rng: random.Random, cwd: Path) -> dict:
    """Do ``kind`` to the run; returns what to expect: the step whose entries must match, and more."""
    checkpoints = run_dir / "checkpoints"
    newest = checkpoints / "checkpoint-000000000200"
    if kind.startswith("kill_at_"):  # a session resumed from 200, killed in a phase of its first save (at 300)
        proc = _session(run_dir, phase=kind.removeprefix("kill_at_"), cwd=cwd)
        assert proc.wait(timeout=600) == -signal.SIGKILL, proc.stderr.read()[-2000:]
        return {"equal_up_to": 200}
    if kind == "kill_random":
        proc = _session(run_dir, cwd=cwd)
        time.sleep(rng.uniform(4.0, 12.0))
        proc.kill()
        proc.wait()
        return {"equal_up_to": 200}
    if kind == "second_writer":  # the live run paused once restored (its state in memory); the second must be refused
        live = _session(run_dir, cwd=cwd)
        deadline = time.time() + 300
        while "resumed from" not in (run_dir / "train.log").read_text(errors="replace") if (
                run_dir / "train.log").exists() else True:
            assert time.time() < deadline and live.poll() is None
            time.sleep(0.05)
        live.send_signal(signal.SIGSTOP)
        try:
            second = _session(run_dir, cwd=cwd)
            second.wait(timeout=600)
        finally:
            live.send_signal(signal.SIGCONT)
        assert live.wait(timeout=600) == 0, live.stderr.read()[-2000:]
        # checked after the run's own data (below): without the lock it is the data that breaks first
        return {"equal_up_to": 200, "finished_by_session": True, "second": (second.returncode, second.stderr.read())}
    if kind == "history_value":  # valid JSON, another number: only its SHA-256 tells
        _edit_state(newest, "run", _history_value)
        return {"equal_up_to": 100, "set_aside": newest.name}
    if kind == "tensor_byte":
        victim = rng.choice(sorted(p for p in newest.rglob("*.memmap") if p.stat().st_size > 0))
        data = bytearray(victim.read_bytes())
        data[rng.randrange(len(data))] ^= 0xFF
        victim.write_bytes(bytes(data))
        return {"equal_up_to": 100, "set_aside": newest.name}
    if kind == "manifest":
        path = newest / "manifest.json"
        path.write_bytes(path.read_bytes()[: rng.randrange(1, path.stat().st_size)])
        return {"equal_up_to": 100, "set_aside": newest.name}
    if kind == "every_load_fails_partway":  # integrity-consistent, the last component refused after the others
        for checkpoint in sorted(checkpoints.glob("checkpoint-*")):
            _edit_state(checkpoint, "shaping_rng", _break_keys)
            write_integrity(checkpoint)
        return {"equal_up_to": 400}  # started over: the whole run is the uninterrupted one
    if kind == "config":
        path = run_dir / "config.yaml"
        lines = path.read_text().splitlines()
        path.write_text("\n".join(lines[: rng.randrange(1, len(lines))]) + "\n")
        return {"refused": True}
    raise AssertionError(kind)


TRIALS = ["kill_at_stage", "kill_at_publish", "kill_at_integrity", "kill_at_config", "kill_random",
          "kill_random", "second_writer", "history_value", "tensor_byte", "manifest", "every_load_fails_partway",
          "config"]


@pytest.mark.slow
def test_torture_kills_damage_and_a_second_writer(reference, tmp_path):
    straight, stopped = reference
    rng = random.Random(int(os.environ.get("TORTURE_SEED", "0")))
    for trial, kind in enumerate(TRIALS):
        run_dir = copy_run(stopped, tmp_path / f"t{trial}-{kind}")
        expect = _trial(kind, run_dir, rng, tmp_path)
        logged = eval_steps(run_dir)
        if expect.get("refused"):
            with pytest.raises(ConfigError):
                resume(run_dir)
            assert eval_steps(run_dir) == logged, kind
            continue
        summary = json.loads((run_dir / "summary.json").read_text()) if expect.get("finished_by_session") \
            else resume(run_dir)
        assert eval_steps(run_dir) == [100, 200, 300, 400], (kind, eval_steps(run_dir))  # each evaluation once
        history = summary["eval_history"]
        assert [h["env_steps"] for h in history] == [100, 200, 300, 400], kind
        equal = [h["env_steps"] for h in straight["eval_history"] if h["env_steps"] <= expect["equal_up_to"]]
        same = [h for h in history if h["env_steps"] in equal]
        assert same == straight["eval_history"][: len(equal)], (kind, same, straight["eval_history"][: len(equal)])
        if expect["equal_up_to"] == 400:
            assert summary["updates"] == straight["updates"], kind
        if "second" in expect:
            assert expect["second"][0] == 2 and "being written by" in expect["second"][1], expect["second"]
        if "set_aside" in expect:
            assert (run_dir / "checkpoints" / f"unreadable-{expect['set_aside']}").is_dir(), kind
        assert not list((run_dir / "checkpoints").glob(".*")), kind  # no stage directory left
