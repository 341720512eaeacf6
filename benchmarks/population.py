"""What a seed costs in a population (``seeds=[...]``) against a single run: core-seconds per 1,000 env steps per
seed and memory per seed, for the test bed's cell (PointMaze Medium, DDPG, +experiment=testbed_pointmaze_medium),
plain and SSRS at φ* = 2 %, at the test bed's 256² backbone and at narrower ones, interleaved in one sitting.

    python benchmarks/population.py                      # the table of docs/performance.md (~30 min on 2 cores)
    python benchmarks/population.py --smoke              # one small configuration, ~1 min: that it runs
    python benchmarks/population.py --widths 64 --ks 1 8 16 32 --arms plain

Each configuration runs ``train.py`` twice, to ``init_random_frames`` (1,000 random steps) and to that plus
``--learn`` steps of learning, and the cost per step is the difference of the two processes' CPU time (user +
system, from ``os.wait4``) over the learning steps and the members: start-up, the random steps and the final
evaluation cancel out. An evaluation's own cost (10 episodes, what the test bed plays every 10k steps) is read from
the longer run's ``time/eval`` timer; the per-seed cost of a whole 300k-step test-bed run is then 300 × the step
cost + 30 × the evaluation's. Memory: the longer run's peak RSS, and what each member adds (buffers hold only what
was collected, so a 300k run's buffers add about 300k × 0.3 kB per member on top).
"""
from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INIT = 1000  # the config's init_random_frames: no learning before it
COMMON = ["+experiment=testbed_pointmaze_medium", "eval_every=1000000", "checkpoint.every=0", "progress=false",
          f"init_random_frames={INIT}"]


def run(args: list[str], out: Path) -> tuple[float, float, float | None]:
    """``train.py args`` in ``out``: its CPU seconds, its peak RSS in MB, and its seconds per evaluation."""
    proc = subprocess.Popen([sys.executable, str(ROOT / "train.py"), *args, f"hydra.run.dir={out}"], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "RL_LOGGING_LEVEL": "WARNING"})
    _, status, usage = os.wait4(proc.pid, 0)
    err = proc.stderr.read()
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"train.py {' '.join(args)} failed:\n{err[-3000:]}")
    evals = sorted(out.rglob("time/eval.csv"))
    per_eval = None
    if evals:  # one timer per member (seconds per evaluation call): their mean
        per_eval = sum(float(list(csv.reader(p.open()))[-1][1]) for p in evals) / len(evals)
    return usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024, per_eval


def measure(arm: str, width: int, k: int | None, learn: int, scratch: Path) -> dict:
    """One configuration: a single run (``k`` None) or a population of ``k``."""
    seeds = ["seed=0"] if k is None else [f"seeds=[{','.join(map(str, range(k)))}]"]
    args = [*COMMON, f"+arm={arm}", f"algo.hidden_sizes=[{width},{width}]", *seeds]
    members = 1 if k is None else k
    short = run([*args, f"total_frames={INIT}"], scratch / f"{arm}-{width}-{k}-short")
    long = run([*args, f"total_frames={INIT + learn}"], scratch / f"{arm}-{width}-{k}-long")
    step_ms = (long[0] - short[0]) / (members * learn) * 1000  # core-ms per env step per seed
    return {"arm": arm, "width": width, "mode": "single run" if k is None else f"population K={k}", "k": members,
            "core_s_per_1k": step_ms, "eval_s": long[2], "rss_mb": long[1],
            "run_min": (300 * step_ms + 30 * (long[2] or 0.0)) / 60}


def table(rows: list[dict]) -> str:
    base = {(r["arm"]): r["core_s_per_1k"] for r in rows if r["mode"] == "single run" and r["width"] == 256}
    lines = ["| arm | backbone | mode | core-s / 1k env steps / seed | vs single 256² | s / evaluation / seed | "
             "core-min / 300k-step seed | peak RSS (MB) | RSS / seed (MB) |", "|" + "---|" * 9]
    for r in rows:
        ratio = base.get(r["arm"])
        gain = f"{ratio / r['core_s_per_1k']:.1f}×" if ratio else ""
        lines.append(f"| {r['arm']} | {r['width']}² | {r['mode']} | {r['core_s_per_1k']:.2f} | {gain} | "
                     f"{r['eval_s']:.2f} | {r['run_min']:.1f} | {r['rss_mb']:.0f} | {r['rss_mb'] / r['k']:.0f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--arms", nargs="+", default=["plain", "ssrs_target_0.02"])
    parser.add_argument("--widths", nargs="+", type=int, default=[256, 64])
    parser.add_argument("--ks", nargs="+", type=int, default=[1, 4, 8, 16])
    parser.add_argument("--learn", type=int, default=2000, help="env steps of learning measured (after the random ones)")
    parser.add_argument("--smoke", action="store_true", help="plain at 64², single and K=2, 300 learning steps")
    args = parser.parse_args(argv)
    if args.smoke:
        args.arms, args.widths, args.ks, args.learn = ["plain"], [64], [2], 300
    configs = [(arm, width, k) for width in args.widths for arm in args.arms for k in (None, *args.ks)]
    rows = []
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="ssrs-population-bench-") as scratch:
        # the observation statistics of every seed, computed once and cached before anything is measured
        os.environ["SSRS_TORCHRL_CACHE"] = str(Path(scratch) / "cache")
        run([*COMMON, f"seeds=[{','.join(map(str, range(max(args.ks))))}]", "total_frames=50", "eval_episodes=1"],
            Path(scratch) / "warm-up")
        for arm, width, k in configs:  # interleaved: every configuration of a width and arm, then the next
            rows.append(measure(arm, width, k, args.learn, Path(scratch)))
            r = rows[-1]
            print(f"{arm} {width}² {r['mode']}: {r['core_s_per_1k']:.2f} core-s / 1k steps / seed, "
                  f"{r['eval_s']:.2f} s / evaluation, peak RSS {r['rss_mb']:.0f} MB", flush=True)
    print(f"\n{table(rows)}\n\n({len(configs)} configurations, {(time.perf_counter() - start) / 60:.0f} min; "
          f"{os.cpu_count()} CPUs, torch threads 1)")


if __name__ == "__main__":
    main()
