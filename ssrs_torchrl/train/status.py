"""Where a sweep stands: each job finished, running, stopped (resumes when the sweep's command is rerun),
failed or not started, with its env steps, its latest evaluation and, while it runs, the time it has left;
and the whole sweep's time left at its finished jobs' pace, arm by arm.

    python -m ssrs_torchrl.status multirun/testbed_pointmaze_medium
    python -m ssrs_torchrl.status multirun/testbed_pointmaze_medium --collect results/testbed_pointmaze_medium_v2

``--collect DEST`` copies each finished job's records (``summary.json``, its config files and metric CSVs, never
checkpoints or logs) into ``DEST/<job dir name>/``: what ``results/`` commits, and all a later machine needs to
count the cell as finished when they are copied back into a sweep directory (docs/clusters.md).

Read-only and lock-free: a job is *running* when the process named in its ``.lock`` is alive on this host, so
looking never blocks a job that starts at that moment. The jobs a sweep has are those of its ``multirun.yaml``
(its sweeper's parameters and the command line's overrides, as Hydra's basic sweeper expands them); a job's
directory is found by its job number, the start of the default ``hydra.sweep.subdir``.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import yaml

from ssrs_torchrl.train import rundir
from ssrs_torchrl.train.config import POPULATION_CONFIG

STATES = ("finished", "running", "stopped", "failed", "not started")


@dataclass
class JobStatus:
    num: int
    overrides: list[str]
    path: Path | None
    state: str
    env_steps: int = 0
    total: int | None = None
    eval: str = ""
    left_s: float | None = None  # while running: (total − steps) / the latest fps
    wall_s: float | None = None  # once finished: its summary's wall time, for the pace of the jobs to come
    name: str = ""  # its directory relative to the sweep's: <job dir>, or <job dir>/seed<k> for a population's member

    def __post_init__(self):
        if not self.name and self.path is not None:
            self.name = self.path.name


def sweep_jobs(sweep_dir: Path) -> list[list[str]]:
    """Every job's overrides, in job-number order, from the sweep's ``multirun.yaml``."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    path = sweep_dir / "multirun.yaml"
    if not path.exists():
        raise SystemExit(f"error: {path} does not exist: give the directory a sweep wrote (its hydra.sweep.dir)")
    hydra = yaml.safe_load(path.read_text())["hydra"]
    params = [f"{k}={v}" for k, v in (hydra.get("sweeper", {}).get("params") or {}).items()]
    overrides = OverridesParser.create().parse_overrides(params + list(hydra["overrides"]["task"]))
    return [job for batch in BasicSweeper.split_arguments(overrides, None) for job in batch]


def _last_row(path: Path) -> tuple[float, float] | None:
    try:
        rows = [r for r in csv.reader(path.open()) if r]
    except OSError:
        return None
    return (float(rows[-1][0]), float(rows[-1][1])) if rows else None


def job_status(num: int, overrides: list[str], run_dir: Path | None) -> JobStatus:
    if run_dir is None:
        return JobStatus(num, overrides, None, "not started")
    config = yaml.safe_load((run_dir / "config.yaml").read_text()) if (run_dir / "config.yaml").exists() else {}
    total = int(config["total_frames"]) if config.get("total_frames") is not None else None
    scalars = run_dir / "metrics" / "scalars"
    steps = _last_row(scalars / "time" / "fps.csv")
    env_steps = int(steps[0]) if steps else 0
    summary = json.loads((run_dir / "summary.json").read_text()) if (run_dir / "summary.json").exists() else None
    for name in ("success_rate", "return"):
        last = _last_row(scalars / "eval" / f"{name}.csv")
        if last:
            evaluated = f"{name.replace('_rate', '')} {last[1]:.3g} at {int(last[0]):,}"
            break
    else:
        evaluated = ""
    status = JobStatus(num, overrides, run_dir, "stopped", env_steps, total, evaluated)
    if summary is not None and (total is None or int(summary.get("env_steps", 0)) >= total):
        status.state, status.env_steps = "finished", int(summary["env_steps"])
        status.wall_s = summary.get("wall_time_s")
    elif rundir.held_now(run_dir):
        status.state = "running"
        if steps and steps[1] > 0 and total:
            status.left_s = max(0.0, total - steps[0]) / steps[1]
    elif (run_dir / "train.log").exists() and "this job failed" in (run_dir / "train.log").read_text():
        status.state = "failed"
    return status


def population_status(num: int, overrides: list[str], job_dir: Path) -> list[JobStatus]:
    """A population job's members (``seeds=``), each as a job of its own: ``<job dir>/seed<k>``."""
    seeds = (yaml.safe_load((job_dir / POPULATION_CONFIG).read_text()) or {}).get("seeds") or []
    statuses = []
    for seed in seeds:
        member = job_dir / f"seed{int(seed)}"
        status = job_status(num, [*overrides, f"seed={int(seed)}"], member if member.is_dir() else None)
        status.name = f"{job_dir.name}/{member.name}"
        statuses.append(status)
    return statuses


def sweep_status(sweep_dir: str | Path) -> list[JobStatus]:
    """Every job of the sweep; a population job (``seeds=``) is one status per member."""
    sweep_dir = Path(sweep_dir)
    jobs = sweep_jobs(sweep_dir)
    dirs = {}
    for d in sweep_dir.iterdir():
        head = d.name.split("-", 1)[0]
        if d.is_dir() and head.isdigit():
            dirs[int(head)] = d
    statuses = []
    for num, overrides in enumerate(jobs):
        job_dir = dirs.get(num)
        if job_dir is not None and (job_dir / POPULATION_CONFIG).is_file():
            statuses.extend(population_status(num, overrides, job_dir))
        else:
            statuses.append(job_status(num, overrides, job_dir))
    return statuses


def _fmt_left(seconds: float | None) -> str:
    if seconds is None:
        return ""
    if seconds < 60:
        return "<1 min left"
    return f"~{seconds / 3600:.1f} h left" if seconds >= 5400 else f"~{seconds / 60:.0f} min left"


def sweep_left_s(statuses: list[JobStatus]) -> tuple[float, int] | None:
    """The sweep's time left and the jobs at a time it assumes, or None when nothing says its pace.

    Running jobs count with their own time left; each stopped or unstarted job with its steps to go at the median
    seconds per env step of the finished jobs of its arm (its overrides but the seed), else of all finished jobs
    (the running jobs' while none has finished; an unstarted job's total is the median total of the others). The
    work is spread over as many jobs at a time as are running now, at least one. A population's members train in
    lockstep in one job: the job counts once, as its first member (their steps, pace and time left are the same)."""
    statuses = list({s.num: s for s in reversed(statuses)}.values())[::-1]  # one status per job number

    def arm(s: JobStatus) -> tuple:
        return tuple(o for o in s.overrides if not o.startswith(("seed=", "seeds=")))

    def median(values: list) -> float:
        return sorted(values)[len(values) // 2]

    done = [s for s in statuses if s.state == "finished" and s.wall_s and s.env_steps]
    by_arm: dict[tuple, list] = {}
    for s in done:
        by_arm.setdefault(arm(s), []).append(s.wall_s / s.env_steps)
    paces = [s.wall_s / s.env_steps for s in done] or [
        s.left_s / (s.total - s.env_steps) for s in statuses
        if s.state == "running" and s.left_s and s.total and s.total > s.env_steps]
    totals = [s.total for s in statuses if s.total]
    queued = [s for s in statuses if s.state in ("stopped", "not started")]
    running = [s for s in statuses if s.state == "running"]
    if queued and not (paces and totals):
        return None
    total = median(totals) if totals else 0
    work = sum(s.left_s or 0.0 for s in running) + sum(
        median(by_arm.get(arm(s)) or paces) * max(0, (s.total or total) - s.env_steps) for s in queued)
    at_once = max(1, len(running))
    return (work / at_once, at_once) if running or queued else None


def format_status(statuses: list[JobStatus]) -> str:
    lines = []
    for s in statuses:
        name = s.name or " ".join(s.overrides)
        steps = f"{s.env_steps:,}/{s.total:,}" if s.total else (f"{s.env_steps:,}" if s.path else "")
        extra = ", ".join(x for x in (s.eval, _fmt_left(s.left_s)) if x)
        lines.append(f"{s.num:>4}  {s.state:<11}  {steps:>17}  {name}" + (f"  ({extra})" if extra else ""))
    counts = {state: sum(s.state == state for s in statuses) for state in STATES}
    hint = ("" if not (counts["stopped"] or counts["not started"])
            else "; the sweep runs: its jobs not started yet start as it goes on" if counts["running"]
            else "; rerun the sweep's command to continue the stopped and unstarted ones")
    lines.append(", ".join(f"{n} {state}" for state, n in counts.items() if n) + f" of {len(statuses)} jobs" + hint)
    left = sweep_left_s(statuses)
    if left is not None:
        at_once = f"{left[1]} job{'s' if left[1] > 1 else ''} at a time"
        lines.append(f"sweep: {_fmt_left(left[0])} at {at_once}")
    return "\n".join(lines)


RECORDS = ("summary.json", "config.yaml", "config_history.yaml")  # besides metrics/**/*.csv


def _records(run_dir: Path) -> list[Path]:
    """A run's small records, relative to it: regular files only, no link followed (the directory may be another's)."""
    found = [Path(name) for name in RECORDS if (run_dir / name).is_file() and not (run_dir / name).is_symlink()]
    for root, _, files in os.walk(run_dir / "metrics"):  # followlinks=False: a linked folder is not entered
        for name in sorted(files):
            path = Path(root) / name
            if name.endswith(".csv") and path.is_file() and not path.is_symlink():
                found.append(path.relative_to(run_dir))
    return found


def collect_finished(statuses: list[JobStatus], dest: str | Path) -> list[Path]:
    """Copy each finished job's :func:`_records` into ``dest/<its directory name>/``; return the cells copied.

    A cell already in ``dest`` with the same ``summary.json`` is left as it is; a folder of that name holding
    anything else (another run's summary, none) refuses the whole collection before anything is copied, so
    nothing already there is lost. Each cell is copied into a hidden folder first and renamed into place: a kill
    mid-copy leaves no half cell that would count as finished."""
    dest = Path(dest)
    finished = [s for s in statuses if s.state == "finished"]

    def same(s: JobStatus) -> bool:
        there = dest / s.name / "summary.json"
        return there.is_file() and there.read_bytes() == (s.path / "summary.json").read_bytes()

    todo = [s for s in finished if not same(s)]
    clash = [s.name for s in todo if (dest / s.name).exists()]
    if clash:
        raise SystemExit(f"error: {dest} already holds other folders named {', '.join(clash)} (not these runs): "
                         f"collect into another directory, or remove those folders from it first")
    copied = []
    for s in todo:
        target = dest / s.name
        target.parent.mkdir(parents=True, exist_ok=True)  # a member's population folder
        tmp = target.parent / f".{target.name}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        for rel in _records(s.path):
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(s.path / rel, tmp / rel)
        tmp.replace(target)
        copied.append(target)
    return copied


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m ssrs_torchrl.status", description=__doc__.split("\n\n")[0])
    parser.add_argument("sweep_dir", type=Path, help="the directory a sweep wrote (its hydra.sweep.dir)")
    parser.add_argument("--collect", type=Path, metavar="DEST",
                        help="copy each finished job's summary.json, config files and metric CSVs into DEST/<job>/")
    args = parser.parse_args(argv)
    statuses = sweep_status(args.sweep_dir)
    print(format_status(statuses))
    if args.collect is not None:
        copied = collect_finished(statuses, args.collect)
        names = "".join(f"\n  {c.relative_to(args.collect)}" for c in copied)
        print(f"collected {len(copied)} finished job(s) into {args.collect}{names}")

