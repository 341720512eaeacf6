"""Sweeps through the launcher presets, pre-emption and requeue, sweep-safe errors, extending a run,
auto-resume and the W&B logger's settings."""
import csv
import json
import os
import shlex
import signal
import subprocess
import sys
import time
import types
from pathlib import Path

import pytest
from conftest import IMPORT_LOG, child_env, imported_torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from torchrl.checkpoint import CheckpointRotation

from ssrs_torchrl.train.checkpointing import RunState, save_checkpoint, verify_integrity
from ssrs_torchrl.train.config import ConfigError, prepare_run
from ssrs_torchrl.train.status import collect_finished, format_status, sweep_left_s, sweep_status
from ssrs_torchrl.train.stopping import LocalSweep, StopRequested, local_sweep_job

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
ENV = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}
TINY = ["total_frames=400", "init_random_frames=100", "frames_per_batch=50", "eval_every=200",
        "eval_episodes=1", "batch_size=32", "progress=false", "shaping=none"]


def train_cmd(*overrides, python_flags=()):
    return [sys.executable, *python_flags, str(ROOT / "train.py"), *overrides]


def run(cwd, *overrides, timeout=600, python_flags=()):
    return subprocess.run(train_cmd(*overrides, python_flags=python_flags), cwd=cwd, capture_output=True, text=True,
                          env=ENV, timeout=timeout)


def make_cfg(*overrides):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def csv_steps(path: Path) -> list[int]:
    return [int(float(r[0])) for r in csv.reader(path.open()) if r]


def assert_every_step_once(run_dir: Path, expected_updates: list[int]) -> None:
    files = list((run_dir / "metrics").rglob("*.csv"))
    assert files
    for path in files:
        steps = csv_steps(path)
        assert steps == sorted(set(steps)), f"{path.name}: a step logged twice or out of order: {steps}"
    assert csv_steps(run_dir / "metrics" / "scalars" / "train" / "updates.csv") == expected_updates


def summaries(sweep_dir: Path) -> dict[str, dict]:
    return {p.parent.name: json.loads(p.read_text()) for p in sweep_dir.glob("*/summary.json")}


@pytest.mark.slow
def test_joblib_sweep_runs_its_cells_and_a_bad_cell_fails_alone(tmp_path):
    # algo=c51 needs discrete actions: those two cells are refused (a ConfigError, no longer a SystemExit that
    # ended the whole sweep); the two ddpg cells run, two at a time
    sweep = tmp_path / "sweep"
    proc = run(tmp_path, "-m", "hydra/launcher=local", "hydra.launcher.n_jobs=2", "seed=0,1", "algo=ddpg,c51", *TINY,
               f"hydra.sweep.dir={sweep}")
    assert proc.returncode != 0  # Hydra reports the failed cells once the sweep has ended
    assert "algo=c51 needs discrete actions" in proc.stderr
    found = summaries(sweep)
    # short, readable, unique job directories: <job num>-<env>-<algo>-<shaping>-seed<k>
    assert sorted(found) == ["0-fetch_reach-ddpg-none-seed0", "2-fetch_reach-ddpg-none-seed1"], sorted(found)
    for name, summary in found.items():
        assert summary["env_steps"] == 400 and summary["seed"] == int(name[-1])
        assert [h["env_steps"] for h in summary["eval_history"]] == [200, 400]


@pytest.mark.slow
def test_submitit_local_sweep_of_two_cells(tmp_path):
    sweep = tmp_path / "sweep"
    proc = run(tmp_path, "-m", "hydra/launcher=local_submitit", "seed=0,1", *TINY, f"hydra.sweep.dir={sweep}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    found = summaries(sweep)
    assert sorted(found) == ["0-fetch_reach-ddpg-none-seed0", "1-fetch_reach-ddpg-none-seed1"], sorted(found)
    assert all(s["env_steps"] == 400 and len(s["eval_history"]) == 2 for s in found.values())


def test_the_readme_slurm_sweep_composes_to_a_requeueing_slurm_launcher():
    # no SLURM cluster in the tests: the documented command (docs/clusters.md), composed as Hydra would launch it
    readme = (ROOT / "docs" / "clusters.md").read_text()
    line = next(x for x in readme.splitlines() if x.startswith("python train.py -m hydra/launcher=slurm "))
    overrides = [a.split(",")[0] for a in shlex.split(line)[3:] if not a.startswith("hydra.sweep")]  # one cell of it
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=overrides, return_hydra_config=True)
    launcher = cfg.hydra.launcher
    assert launcher._target_ == "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"
    assert (launcher.partition, launcher.max_num_timeout, launcher.signal_delay_s) == ("cpu", 5, 120)
    assert cfg.checkpoint.auto_resume in (None, True)  # a requeued job resumes (null: on in a sweep)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f"/proc/{pid}").exists() and "Z" not in Path(f"/proc/{pid}/stat").read_text().split()[2]


@pytest.mark.slow
@pytest.mark.parametrize("how", ["ctrl_c", "kill_sweep_process", "ctrl_c_one_job_at_a_time"])
def test_a_signal_stops_a_local_sweep_as_a_whole(tmp_path, how):
    # Ctrl-C reaches every process of the sweep; `kill <pid>` only the sweep's own, which must pass it on. Either
    # way every running job saves and returns (before, the first to exit made joblib kill the others mid-save, and
    # a kill of the sweep's process left its workers training on), no job starts after it, and the command exits
    # 128 + signum; rerunning it continues the stopped jobs from the checkpoints the signal wrote.
    sweep, total = tmp_path / "sweep", 3000
    n_jobs = 1 if how == "ctrl_c_one_job_at_a_time" else 2
    args = ["-m", "hydra/launcher=local", f"hydra.launcher.n_jobs={n_jobs}", "seed=0,1,2", *TINY,
            f"total_frames={total}", "eval_every=1000", "checkpoint.every=500", f"hydra.sweep.dir={sweep}"]
    proc = subprocess.Popen(train_cmd(*args), cwd=tmp_path, env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True)  # its own group, as a terminal gives it
    running = [sweep / f"{k}-fetch_reach-ddpg-none-seed{k}" for k in range(n_jobs)]
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None and not all(
            (d / "checkpoints").is_dir() and any((d / "checkpoints").iterdir()) for d in running):
        time.sleep(0.1)
    assert proc.poll() is None, "the sweep ended before it was signalled"
    pids = [json.loads((d / ".lock").read_text())["pid"] for d in running]
    signum = signal.SIGTERM if how == "kill_sweep_process" else signal.SIGINT
    if how == "kill_sweep_process":
        os.kill(proc.pid, signum)
    else:
        os.killpg(proc.pid, signum)
    out = proc.communicate(timeout=300)[0].decode()
    assert proc.returncode == 128 + signum, out[-3000:]
    time.sleep(1)
    assert not any(_alive(pid) for pid in pids), "a job of the stopped sweep is still running"
    for d in running:
        assert f"signal {signum}: checkpoint saved at env step" in (d / "train.log").read_text()
        assert not (d / "summary.json").exists()
    assert not (sweep / "2-fetch_reach-ddpg-none-seed2").exists()  # not started, and nothing left behind
    assert "not started: the sweep was stopped" in out and "Traceback" not in out
    states = [s.state for s in sweep_status(sweep)]
    assert states == ["stopped"] * n_jobs + ["not started"] * (3 - n_jobs), states
    if how != "kill_sweep_process":
        return
    proc = run(tmp_path, *args)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert all(s["env_steps"] == total for s in summaries(sweep).values()) and len(summaries(sweep)) == 3
    assert [(s.state, s.env_steps) for s in sweep_status(sweep)] == [("finished", total)] * 3
    for d in running:
        history = OmegaConf.to_container(OmegaConf.load(d / "config_history.yaml"))
        assert [h["session"] for h in history] == ["start", "auto-resume"] and history[1]["env_steps"] >= 500


def test_the_status_of_a_sweep_names_each_jobs_state(tmp_path):
    # a sweep of four jobs as multirun.yaml records it: one finished, one running (its .lock names this live
    # process), one failed, one never started
    (tmp_path / "multirun.yaml").write_text(
        "hydra:\n  sweeper:\n    params:\n      seed: 0,1\n  overrides:\n    task:\n    - shaping=none,ssrs\n")
    def job(name, total=1000, steps=None, summary=False, lock=None, log=""):
        d = tmp_path / name
        (d / "metrics" / "scalars" / "time").mkdir(parents=True)
        (d / "config.yaml").write_text(f"total_frames: {total}\n")
        if steps:
            (d / "metrics" / "scalars" / "time" / "fps.csv").write_text(f"{steps},100.0\n")
        if summary:
            (d / "summary.json").write_text(json.dumps({"env_steps": total, "wall_time_s": 600.0}))
        if lock:
            (d / ".lock").write_text(json.dumps(lock))
        (d / "train.log").write_text(log)

    import socket

    job("0-x-ddpg-none-seed0", steps=1000, summary=True)
    job("1-x-ddpg-ssrs-seed0", steps=400, lock={"pid": os.getpid(), "host": socket.gethostname(), "since": "now"})
    job("2-x-ddpg-none-seed1", steps=200, log="... this job failed; the sweep's other jobs go on\n")
    statuses = sweep_status(tmp_path)
    assert [s.overrides for s in statuses] == [["seed=0", "shaping=none"], ["seed=0", "shaping=ssrs"],
                                               ["seed=1", "shaping=none"], ["seed=1", "shaping=ssrs"]]
    assert [s.state for s in statuses] == ["finished", "running", "failed", "not started"]
    assert statuses[1].env_steps == 400 and statuses[1].left_s == pytest.approx(6.0)  # 600 steps at 100 fps
    text = format_status(statuses)
    assert "1 finished, 1 running, 1 failed, 1 not started of 4 jobs" in text and "<1 min left" in text
    # the sweep: the running job's 6 s, and the unstarted one's 1000 steps at the finished one's 0.6 s per step
    assert sweep_left_s(statuses) == (pytest.approx(606.0), 1) and "sweep: ~10 min left at 1 job at a time" in text
    gone = {"pid": 2 ** 22 + 7, "host": socket.gethostname(), "since": "then"}  # above Linux's pid_max default
    (tmp_path / "1-x-ddpg-ssrs-seed0" / ".lock").write_text(json.dumps(gone))
    assert sweep_status(tmp_path)[1].state == "stopped"  # its process has gone: the rerun resumes it


def test_the_sweeps_time_left_falls_back_on_the_running_jobs_pace():
    from ssrs_torchrl.train.status import JobStatus

    running = JobStatus(0, [], Path("0"), "running", env_steps=200, total=1000, left_s=80.0)  # 0.1 s per step
    queued = [JobStatus(1, [], Path("1"), "stopped", env_steps=500, total=1000), JobStatus(2, [], None, "not started")]
    assert sweep_left_s([running, *queued]) == (pytest.approx(80.0 + 0.1 * (500 + 1000)), 1)
    assert sweep_left_s(queued) is None  # nothing has run long enough to say its pace
    # a finished job of the stopped one's arm sets its pace; the other arm's unstarted job takes the median of all
    fast = JobStatus(3, ["seed=0", "+arm=fast"], Path("3"), "finished", env_steps=1000, total=1000, wall_s=100.0)
    slow = [JobStatus(i, [f"seed={i}", "+arm=slow"], Path(str(i)), "finished", env_steps=1000, total=1000, wall_s=w)
            for i, w in ((4, 900.0), (5, 1100.0))]
    stopped = JobStatus(6, ["seed=1", "+arm=fast"], Path("6"), "stopped", env_steps=500, total=1000)
    other = JobStatus(7, ["seed=1", "+arm=new"], None, "not started")
    assert sweep_left_s([fast, *slow, stopped, other]) == (pytest.approx(0.1 * 500 + 0.9 * 1000), 1)


def test_collecting_a_sweep_copies_the_finished_jobs_records_only(tmp_path):
    sweep, dest = tmp_path / "sweep", tmp_path / "results"
    sweep.mkdir()
    (sweep / "multirun.yaml").write_text("hydra:\n  overrides:\n    task:\n    - seed=0,1,2\n")
    for num, done in enumerate((True, True, False)):
        d = sweep / f"{num}-x-ddpg-none-seed{num}"
        (d / "metrics" / "scalars" / "eval").mkdir(parents=True)
        (d / "checkpoints").mkdir()
        (d / "config.yaml").write_text("total_frames: 1000\n")
        (d / "metrics" / "scalars" / "eval" / "return.csv").write_text(f"1000,{num}.5\n")
        (d / "metrics" / "scalars" / "eval" / "notes.txt").write_text("not a metric")
        (d / "checkpoints" / "step_1000.pt").write_bytes(b"weights")
        (d / "train.log").write_text("log")
        if done:
            (d / "summary.json").write_text(json.dumps({"env_steps": 1000, "seed": num}))
    secret = tmp_path / "secret.csv"
    secret.write_text("someone else's file")
    (sweep / "0-x-ddpg-none-seed0" / "metrics" / "scalars" / "linked.csv").symlink_to(secret)

    copied = collect_finished(sweep_status(sweep), dest)
    assert [c.name for c in copied] == ["0-x-ddpg-none-seed0", "1-x-ddpg-none-seed1"]  # the unfinished job stays
    files = sorted(str(f.relative_to(dest)) for f in dest.rglob("*") if f.is_file())
    assert files == [f"{n}-x-ddpg-none-seed{n}/{f}" for n in (0, 1)
                     for f in ("config.yaml", "metrics/scalars/eval/return.csv", "summary.json")]
    assert (dest / "1-x-ddpg-none-seed1" / "metrics" / "scalars" / "eval" / "return.csv").read_text() == "1000,1.5\n"
    assert [s.state for s in sweep_status(sweep)] == ["finished", "finished", "stopped"]  # the sweep is untouched

    (sweep / "2-x-ddpg-none-seed2" / "summary.json").write_text(json.dumps({"env_steps": 1000, "seed": 2}))
    assert [c.name for c in collect_finished(sweep_status(sweep), dest)] == ["2-x-ddpg-none-seed2"]  # only the new

    (dest / "0-x-ddpg-none-seed0" / "summary.json").write_text(json.dumps({"env_steps": 1000, "seed": 7}))
    (sweep / "3-x").mkdir()  # not a job of multirun.yaml: ignored
    with pytest.raises(SystemExit, match="already holds other folders named 0-x-ddpg-none-seed0"):
        collect_finished(sweep_status(sweep), dest)
    assert json.loads((dest / "0-x-ddpg-none-seed0" / "summary.json").read_text())["seed"] == 7  # nothing replaced


def test_a_stop_caught_while_a_sweep_job_starts_up_reaches_the_training_loop(tmp_path):
    sweep = LocalSweep(tmp_path)
    with local_sweep_job(sweep) as outer:
        assert sweep.running_jobs() == [os.getpid()]
        os.kill(os.getpid(), signal.SIGTERM)  # before the trainer's own StopRequested is installed
        time.sleep(0.05)
        with StopRequested() as inner:
            assert inner.signum == signal.SIGTERM  # the loop saves at its first check
            inner.hand_over()  # to the job's handler, then SystemExit(143): the job returns instead
        raise AssertionError("hand_over must exit")  # pragma: no cover
    assert outer.signum == signal.SIGTERM and sweep.signum == signal.SIGTERM and sweep.running_jobs() == []
    (tmp_path / "other").mkdir()
    with pytest.raises(SystemExit) as exit_info, local_sweep_job(LocalSweep(tmp_path / "other")):
        raise SystemExit(2)  # a refusal's exit is not a stop: it goes through
    assert exit_info.value.code == 2


def test_a_stop_whose_save_fails_still_stops_the_sweep(tmp_path):
    # The trainer's StopRequested catches the signal; its save raises (a full disk, a deleted run directory)
    # before hand_over: the job fails, and the sweep must still start no other job.
    sweep = LocalSweep(tmp_path)
    with pytest.raises(OSError), local_sweep_job(sweep) as outer, StopRequested() as inner:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        assert inner.signum == signal.SIGINT and outer.signum is None
        raise OSError(28, "No space left on device")
    assert outer.signum == signal.SIGINT and sweep.signum == signal.SIGINT


def _task_pids(sweep: Path) -> list[int]:
    """The submitit task processes (``python -m submitit.core._submit <sweep>/.submitit/...``) of this sweep."""
    pids = []
    for proc in Path("/proc").iterdir():
        try:
            cmdline = (proc / "cmdline").read_bytes()
        except (OSError, ValueError):
            continue
        if b"submitit.core._submit" in cmdline and str(sweep).encode() in cmdline:
            pids.append(int(proc.name))
    return pids


@pytest.mark.slow
def test_preempted_submitit_job_is_requeued_and_resumes(tmp_path):
    # submitit's own pre-emption path: SIGUSR2 to the task (what the local controller sends signal_delay_s before
    # the time-out, and SLURM before its limit); the run saves, submitit requeues, the new attempt auto-resumes
    sweep, total = tmp_path / "sweep", 1200
    args = ["-m", "hydra/launcher=local_submitit", "seed=0", *TINY, f"total_frames={total}", "eval_every=100",
            "checkpoint.every=300", "utd=0.25", f"hydra.sweep.dir={sweep}"]
    proc = subprocess.Popen(train_cmd(*args), cwd=tmp_path, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    run_dir = sweep / "0-fetch_reach-ddpg-none-seed0"
    updates = run_dir / "metrics" / "scalars" / "train" / "updates.csv"
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None and not (updates.exists() and csv_steps(updates)[-1:] >= [450]):
        time.sleep(0.1)
    pids = _task_pids(sweep)
    assert proc.poll() is None and len(pids) == 1, "the job should still be running"
    os.kill(pids[0], signal.SIGUSR2)
    out = proc.communicate(timeout=400)[0].decode()
    assert proc.returncode == 0, out[-3000:]

    logs = "".join(p.read_text() for p in (sweep / ".submitit").rglob("*_log.*"))
    assert "Requeued job" in logs, logs[-3000:]
    history = OmegaConf.to_container(OmegaConf.load(run_dir / "config_history.yaml"))
    assert [h["session"] for h in history] == ["start", "auto-resume"]
    assert 450 <= history[1]["env_steps"] < total  # resumed from the checkpoint the signal wrote, not step 0
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["env_steps"] == total
    assert [h["env_steps"] for h in summary["eval_history"]] == list(range(100, total + 1, 100))
    assert_every_step_once(run_dir, list(range(50, total + 1, 50)))


@pytest.mark.slow
def test_extend_a_run_with_total_frames(tmp_path):
    run_dir = tmp_path / "run"
    first = run(tmp_path, *TINY, f"hydra.run.dir={run_dir}")
    assert first.returncode == 0, first.stderr[-3000:]
    proc = run(tmp_path, f"resume={run_dir}", "total_frames=600", "checkpoint.keep_last=3")
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["env_steps"] == 600
    assert [h["env_steps"] for h in summary["eval_history"]] == [200, 400, 600]
    saved = OmegaConf.load(run_dir / "config.yaml")
    assert (saved.total_frames, saved.checkpoint.keep_last, saved.shaping.name) == (600, 3, "none")
    history = OmegaConf.to_container(OmegaConf.load(run_dir / "config_history.yaml"))
    assert [h["session"] for h in history] == ["start", "resume"]
    assert history[1]["changed"] == {"total_frames": {"from": 400, "to": 600},
                                     "checkpoint.keep_last": {"from": 2, "to": 3}}
    assert history[1]["env_steps"] == 400
    assert_every_step_once(run_dir, list(range(50, 601, 50)))


def test_a_finished_run_is_left_as_it_is(tmp_path):
    # a sweep rerun over its cells (e.g. to finish the pre-empted ones) meets the finished ones: no reload, no
    # new evaluation, no rewrite of summary.json, config.yaml, the history or the checkpoints
    run_dir = tmp_path / "run"
    first = run(tmp_path, *TINY, f"hydra.run.dir={run_dir}")
    assert first.returncode == 0, first.stderr[-3000:]

    def files():  # each session's own records (train.log, .hydra/<time>/, the lock's holder) aside
        return {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in run_dir.rglob("*")
                if p.is_file() and p.name not in ("train.log", ".lock") and ".hydra" not in p.relative_to(run_dir).parts}

    before = files()
    assert run_dir / "summary.json" in before and any("checkpoint-" in str(p) for p in before)
    again = run(tmp_path, f"resume={run_dir}")
    assert again.returncode == 0, again.stderr[-3000:]
    assert "already finished (400 env steps" in again.stderr + again.stdout
    assert files() == before


def _saved_run(run_dir: Path, *overrides) -> Path:
    run_dir.mkdir(parents=True)
    OmegaConf.save(make_cfg(*overrides), run_dir / "config.yaml", resolve=True)
    return run_dir


def test_resume_refuses_overrides_that_change_the_run(tmp_path):
    run_dir = _saved_run(tmp_path / "run", *TINY)
    before = (run_dir / "config.yaml").read_text()
    proc = run(tmp_path, f"resume={run_dir}", "algo=sac", "seed=3", "total_frames=800", python_flags=IMPORT_LOG)
    assert proc.returncode == 2
    assert "algo=sac, seed=3 cannot change when a run is continued" in proc.stderr
    assert "total_frames, eval_every, eval_episodes, eval_envs, checkpoint.*, logger.*, progress" in proc.stderr
    assert (run_dir / "config.yaml").read_text() == before
    assert not imported_torch(proc.stderr)  # refused before torch loads


def test_prepare_run_applies_only_the_keys_that_may_change(tmp_path):
    run_dir = _saved_run(tmp_path / "run", *TINY)
    overrides = [f"resume={run_dir}", "total_frames=900", "logger=none", "checkpoint.every=50"]
    cfg, out, entry = prepare_run(make_cfg(*overrides), "unused", overrides=overrides)
    assert out == run_dir and cfg.resume == str(run_dir)
    assert (cfg.total_frames, cfg.logger.backend, cfg.checkpoint.every, cfg.eval_every) == (900, "", 50, 200)
    assert set(entry["changed"]) == {"total_frames", "logger", "checkpoint.every"}
    with pytest.raises(ConfigError, match=r"\+experiment=ablation_nst cannot change"):
        prepare_run(make_cfg(f"resume={run_dir}", "+experiment=ablation_nst"), "unused",
                    overrides=[f"resume={run_dir}", "+experiment=ablation_nst"])


def test_auto_resume_continues_only_the_same_run(tmp_path):
    run_dir = _saved_run(tmp_path / "run", *TINY, "seed=0")
    # a requeued sweep job composes the same config: resumed, with a larger budget applied
    cfg, out, entry = prepare_run(make_cfg(*TINY, "seed=0", "total_frames=800"), str(run_dir), multirun=True)
    assert (cfg.resume, cfg.total_frames, entry["session"]) == (str(run_dir), 800, "auto-resume")
    # another cell landing in the same directory is refused, naming the difference
    with pytest.raises(ConfigError, match=r"already holds a different run.*seed \(0 -> 1\)"):
        prepare_run(make_cfg(*TINY, "seed=1"), str(run_dir), multirun=True)
    # a single run does not auto-resume by default: it refuses the directory and names both ways out
    with pytest.raises(ConfigError, match=r"already holds a run.*resume=.*checkpoint.auto_resume=true"):
        prepare_run(make_cfg(*TINY, "seed=0"), str(run_dir))
    cfg, _, _ = prepare_run(make_cfg(*TINY, "checkpoint.auto_resume=true"), str(run_dir))
    assert cfg.resume == str(run_dir)
    # a run saved when its builder lived elsewhere (the same class, re-exported) is the same run
    saved = OmegaConf.load(run_dir / "config.yaml")
    saved.shaping._registry_.builder = "ssrs_torchrl.train.shaping:NoShaping"
    OmegaConf.save(saved, run_dir / "config.yaml")
    cfg, _, entry = prepare_run(make_cfg(*TINY, "seed=0"), str(run_dir), multirun=True)
    assert entry["session"] == "auto-resume"
    # another builder is another run: compared as any key (a run directory cannot choose the code that runs)
    saved.shaping._registry_.builder = "ssrs_torchrl.train.shaping:SSRSShaping"
    OmegaConf.save(saved, run_dir / "config.yaml")
    with pytest.raises(ConfigError, match=r"shaping._registry_.builder \(ssrs_torchrl.train.shaping:SSRSShaping -> "):
        prepare_run(make_cfg(*TINY, "seed=0"), str(run_dir), multirun=True)
    # a new directory just starts
    cfg, out, entry = prepare_run(make_cfg(*TINY), str(tmp_path / "new"), multirun=True)
    assert (cfg.resume, entry["session"]) == (None, "start")


def test_rotation_never_prunes_the_newest_save(tmp_path):
    # checkpoints ahead of the restored state (an earlier, longer attempt) used to make keep_last delete the
    # checkpoint just written (FileNotFoundError on its .integrity.json.tmp)
    rotation = CheckpointRotation(tmp_path / "checkpoints", keep_last=2, keep_best=("best_eval_return", "max"))
    state = RunState()
    from torchrl.checkpoint import Checkpoint

    checkpoint = Checkpoint(run=state)
    for step in (800, 900):
        save_checkpoint(rotation, checkpoint, step=step, metadata={"best_eval_return": 1.0})
    path = save_checkpoint(rotation, checkpoint, step=500, metadata={"best_eval_return": -float("inf")})
    verify_integrity(path)
    assert rotation.checkpoints() == (path,)
    assert sorted(p.name for p in rotation.directory.iterdir()) == [
        "checkpoint-000000000500", "superseded-checkpoint-000000000800", "superseded-checkpoint-000000000900"]


def test_a_signal_is_handed_over_to_the_previous_handler():
    received = []
    previous = signal.signal(signal.SIGUSR2, lambda signum, frame: received.append(signum))
    try:
        with StopRequested() as stop:
            os.kill(os.getpid(), signal.SIGUSR2)
            time.sleep(0.05)
            assert stop.signum == signal.SIGUSR2 and not received  # only flagged: the loop saves first
            with pytest.raises(SystemExit) as exit_info:
                stop.hand_over()
        assert received == [signal.SIGUSR2] and exit_info.value.code == 128 + signal.SIGUSR2
    finally:
        signal.signal(signal.SIGUSR2, previous)


def test_wandb_logger_receives_its_settings(tmp_path, monkeypatch):
    import torchrl.record.loggers.wandb as torchrl_wandb

    from ssrs_torchrl.train.loop import make_logger

    calls = []

    def init(**kwargs):
        calls.append(kwargs)
        return types.SimpleNamespace(id=kwargs.get("id"), config=types.SimpleNamespace(update=lambda *a, **k: None))

    monkeypatch.setitem(sys.modules, "wandb", types.SimpleNamespace(init=init))
    monkeypatch.setattr(torchrl_wandb, "_has_wandb", True)
    make_logger(make_cfg("logger=wandb", "seed=2"), tmp_path)
    make_logger(make_cfg("logger=wandb", "logger.options.project=mine", "+logger.options.group=g",
                         "+logger.options.name=n"), tmp_path)
    first, second = calls
    assert (first["project"], first["mode"], first["group"], first["name"]) == (
        "ssrs_torchrl", "offline", "fetch_reach-ddpg-ssrs", "fetch_reach-ddpg-ssrs-seed2")
    assert first["dir"] == str(tmp_path) and first["config"]["seed"] == 2
    assert (second["project"], second["group"], second["name"]) == ("mine", "g", "n")
    assert first["id"] == second["id"]  # the run directory's id: a resumed run continues the same W&B run


def test_a_run_saved_before_eval_exploration_existed_keeps_evaluating_deterministically(tmp_path):
    """A run saved before the key resumes with what it did then (deterministic evaluation), even where this
    session's composition says random (an experiment that sets it now), and its history records the fill."""
    run_dir = _saved_run(tmp_path / "run", *TINY)
    saved = OmegaConf.load(run_dir / "config.yaml")
    del saved["eval_exploration"]
    OmegaConf.save(saved, run_dir / "config.yaml")
    cfg, _, entry = prepare_run(make_cfg(*TINY, "eval_exploration=random"), str(run_dir), multirun=True)
    assert cfg.eval_exploration == "deterministic" and entry["added"] == {"eval_exploration": "deterministic"}


@pytest.mark.parametrize("how", ["resume", "auto-resume"])
def test_a_run_saved_before_a_config_group_existed_continues(tmp_path, how):
    """A run started before the model/ group existed (its config.yaml has no `model`) resumes with the
    group's default, recorded in its history; the sections it saved are left as they were."""
    run_dir = _saved_run(tmp_path / "run", *TINY, "env=venture", "algo=c51")
    saved = OmegaConf.load(run_dir / "config.yaml")
    del saved["model"]
    saved.algo._registry_.pop("schema")  # algo yamls named no schema then either
    OmegaConf.save(saved, run_dir / "config.yaml")
    if how == "resume":  # this session composes the default algo (ddpg): none of it may leak into the c51 run
        overrides = [f"resume={run_dir}", "total_frames=900"]
        cfg, _, entry = prepare_run(make_cfg(*overrides), "unused", overrides=overrides)
    else:
        cfg, _, entry = prepare_run(make_cfg(*TINY, "env=venture", "algo=c51"), str(run_dir), multirun=True)
    assert cfg.model.activation == "relu" and cfg.model._registry_.builder == "ssrs_torchrl.models:make_mlp"
    assert entry["added"]["model"]["name"] == "mlp" and set(entry["added"]) == {"model"}
    assert cfg.algo.name == "c51" and "schema" not in cfg.algo._registry_ and "lr_actor" not in cfg.algo


def test_a_late_ctrl_c_in_a_stopped_sweeps_worker_is_no_keyboardinterrupt(tmp_path):
    """The window of a Ctrl-C'd local sweep: the terminal's SIGINT stops a job, and the copy the sweep's process
    passes on arrives after the job returned. In a worker (Python's default SIGINT handler outside the job) it is
    ignored from then on; in the sweep's own process (n_jobs=1: its handler, here a stand-in) the handler stays."""
    script = f"""
import os, signal
from ssrs_torchrl.train.stopping import LocalSweep, local_sweep_job
sweep = LocalSweep({str(tmp_path)!r})
with local_sweep_job(sweep) as stop:
    os.kill(os.getpid(), signal.SIGINT)  # the terminal's Ctrl-C, during the job
    assert stop.signum == signal.SIGINT
    raise SystemExit(128 + signal.SIGINT)  # the trainer saved and handed over
os.kill(os.getpid(), signal.SIGINT)  # the sweep process's copy, late: no KeyboardInterrupt
assert sweep.signum == signal.SIGINT
seen = []
signal.signal(signal.SIGINT, lambda s, f: seen.append(s))  # the sweep's own process: its handler
with local_sweep_job(sweep) as stop:
    os.kill(os.getpid(), signal.SIGINT)
os.kill(os.getpid(), signal.SIGINT)
assert seen == [signal.SIGINT], seen
print("ok")
"""
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                          env=child_env(ROOT))
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr[-2000:]
