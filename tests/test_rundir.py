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
from omegaconf import OmegaConf
from test_config import make_cfg

from ssrs_torchrl import rundir
from ssrs_torchrl.cli import _Unbreakable, refusal
from ssrs_torchrl.config import ConfigError, prepare_run
from ssrs_torchrl.trainer import train

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}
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
    from ssrs_torchrl.shaping.ssrs import SSRSShaping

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
    import ssrs_torchrl.trainer as trainer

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
    from ssrs_torchrl import evaluate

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


# --- the torture test: damage at random, resume, and every trial ends finished or refused -----------------------

def _damage(run_dir: Path, rng: random.Random) -> str:
    """Damage one run-directory file at random (or nothing: a plain kill-and-resume); say what."""
    kind = rng.choice(["none", "tensor", "manifest", "config", "csv_tail", "summary", "integrity"])
    checkpoints = sorted((run_dir / "checkpoints").glob("checkpoint-*"))
    if kind in ("tensor", "manifest", "integrity") and checkpoints:
        target = rng.choice(checkpoints)
        files = {"tensor": [p for p in target.rglob("*") if p.is_file() and p.suffix not in (".json",)],
                 "manifest": [target / "manifest.json"], "integrity": [target / "integrity.json"]}[kind]
        path = rng.choice(files)
        data = bytearray(path.read_bytes())
        if data and rng.random() < 0.5:
            data = data[: rng.randrange(len(data))]  # truncated
        elif data:
            data[rng.randrange(len(data))] ^= 0xFF  # one flipped byte
        path.write_bytes(bytes(data))
        return f"{kind}:{path.relative_to(run_dir)}"
    if kind == "config":
        path = run_dir / "config.yaml"
        lines = path.read_text().splitlines()
        path.write_text("\n".join(lines[: rng.randrange(1, len(lines))]) + "\n")
        return kind
    if kind == "csv_tail":
        path = run_dir / "metrics" / "scalars" / "eval" / "return.csv"
        data = path.read_bytes()
        path.write_bytes(data[: len(data) - rng.randrange(1, 6)])  # a row cut short, as by a kill mid-write
        return kind
    if kind == "summary":
        (run_dir / "summary.json").write_text('{"env_steps": 40')
        return kind
    return "none"


def _kill_at_random(run_dir: Path, rng: random.Random, cwd: Path) -> None:
    """Continue the run in a subprocess and SIGKILL it after a random time (or let it end)."""
    proc = subprocess.Popen([sys.executable, str(ROOT / "train.py"), f"resume={run_dir}"], cwd=cwd, env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(rng.uniform(2.0, 9.0))
    proc.kill()
    proc.wait()


@pytest.mark.slow
def test_torture_kill_and_damage_then_resume(reference, tmp_path):
    straight, stopped = reference
    rng = random.Random(0)
    outcomes = {"finished": 0, "refused": 0}
    trials = 60
    for trial in range(trials):
        run_dir = copy_run(stopped, tmp_path / f"t{trial}")
        killed = trial % 6 == 0  # every sixth trial is first killed at a random point of its continuation
        if killed:
            _kill_at_random(run_dir, rng, tmp_path)
        what = _damage(run_dir, rng)
        logged = eval_steps(run_dir)
        try:
            summary = resume(run_dir)
        except ConfigError as err:  # refused: said why, and touched nothing it had written
            outcomes["refused"] += 1
            assert str(err) and eval_steps(run_dir) == logged, (trial, what)
            continue
        outcomes["finished"] += 1
        steps = eval_steps(run_dir)
        assert steps == [100, 200, 300, 400], (trial, what, killed, steps)  # each evaluation exactly once
        assert summary["env_steps"] == 400 and summary["updates"] == straight["updates"], (trial, what)
        assert [h["env_steps"] for h in summary["eval_history"]] == [100, 200, 300, 400]
        json.loads((run_dir / "summary.json").read_text())  # a whole summary
    print(f"torture: {trials} trials, {outcomes}")
    assert sum(outcomes.values()) == trials and outcomes["finished"] > trials // 2
