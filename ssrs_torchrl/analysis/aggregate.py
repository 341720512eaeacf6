"""Aggregate ``summary.json`` files over seeds: a mean ± std table and best-score curves.

    python -m ssrs_torchrl.analysis.aggregate multirun/ [--by env algo shaping] [--plot curves.png]

Runs are grouped by the ``--by`` fields (the seed is never a grouping field: statistics are over
true seeds). Curves show the running maximum of the evaluation metric, mean ± std over seeds.
"""
from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

METRICS = ("best_eval_success_rate", "final_eval_success_rate", "best_eval_return", "final_eval_return",
           "env_steps_to_success_0.9", "fps")


def load_summaries(root: str | Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(Path(root).rglob("summary.json"))]


def group(summaries: list[dict], by: list[str]) -> dict[tuple, list[dict]]:
    groups = defaultdict(list)
    for s in summaries:
        groups[tuple(s.get(k) for k in by)].append(s)
    return dict(groups)


def describe(values: list) -> str:
    """``mean ± std`` of the numbers; a ``None`` (never reached) makes the cell report how many did."""
    reached = [v for v in values if v is not None]
    if not reached:
        return "never"
    mean, std = np.mean(reached), np.std(reached)
    text = f"{mean:.0f} ± {std:.0f}" if abs(mean) >= 100 else f"{mean:.3g} ± {std:.2g}"
    return text if len(reached) == len(values) else f"{text} ({len(reached)}/{len(values)} reached)"


def table(summaries: list[dict], by: list[str], metrics=METRICS) -> str:
    present = [m for m in metrics if any(m in s for s in summaries)]  # no success columns on Atari
    rows = [[*by, "seeds", *present]]
    for key, runs in sorted(group(summaries, by).items(), key=lambda kv: str(kv[0])):
        rows.append([*map(str, key), str(len(runs)), *(describe([r.get(m) for r in runs]) for m in present)])
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [" | ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows]
    lines.insert(1, "-+-".join("-" * w for w in widths))
    return "\n".join(lines)


def best_score_curves(summaries: list[dict], by: list[str], metric: str, path: str | Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for key, runs in sorted(group(summaries, by).items(), key=lambda kv: str(kv[0])):
        steps = np.array([h["env_steps"] for h in runs[0]["eval_history"]])
        curves = np.array([np.maximum.accumulate([h.get(metric, np.nan) for h in r["eval_history"]][: len(steps)])
                           for r in runs if len(r["eval_history"]) >= len(steps)])
        mean, std = curves.mean(0), curves.std(0)
        ax.plot(steps, mean, label=f"{'/'.join(map(str, key))} (n={len(curves)})")
        ax.fill_between(steps, mean - std, mean + std, alpha=0.2)
    ax.set_xlabel("env steps")
    ax.set_ylabel(f"best {metric.replace('eval/', '')} so far")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def default_metric(summaries: list[dict]) -> str:
    """The success rate where every run's evaluations report one (Fetch), else the return (Atari)."""
    has_success = all("eval/success_rate" in h for s in summaries for h in s["eval_history"])
    return "eval/success_rate" if has_success else "eval/return"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("roots", nargs="+", help="directories searched recursively for summary.json")
    parser.add_argument("--by", nargs="+", default=["env", "algo", "shaping"])
    parser.add_argument("--metric", help="curve metric: eval/return or eval/success_rate "
                        "(default: the success rate where every run reports one, else the return)")
    parser.add_argument("--plot", help="write best-score curves to this image")
    args = parser.parse_args(argv)
    summaries = [s for root in args.roots for s in load_summaries(root)]
    if not summaries:
        raise SystemExit(f"no summary.json under {args.roots}")
    print(table(summaries, args.by))
    if args.plot:
        metric = args.metric or default_metric(summaries)
        best_score_curves(summaries, args.by, metric, args.plot)
        print(f"curves written to {args.plot}")


if __name__ == "__main__":
    main()
