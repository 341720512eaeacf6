"""The potential pilot's table: per ``shaping.potential_scale``, the shaping bonus against the critic's scale and
the success, from the runs of ``+experiment=pilot_potential_pointmaze_medium``.

    python -m ssrs_torchrl.analysis.pilot results/pilot_potential_pointmaze_medium

The rule that picks the scale, written before the pilot ran: the scale with the highest mean AUC over the pilot's
seeds; where another scale's mean AUC is within :data:`TIE` of it, the larger of them (the one more likely to move
the values: PBRS acts like initialising Q with Φ, so a Φ far below Q's scale can only have a small effect).
"""
from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

from ssrs_torchrl.analysis.paired import run_scores
from ssrs_torchrl.analysis.render import fmt
from ssrs_torchrl.analysis.stats import load_runs

TIE = 0.02


def _late_mean(run, metric: str, share: float = 0.5) -> float:
    """The mean of a logged scalar over the second half of the run (the early steps are the warm-up's)."""
    steps, values = run.scalars(metric)
    late = values[steps >= steps.max() * share] if values.size else values
    return float(late.mean()) if late.size else float("nan")


def pilot_rows(runs) -> dict[float, list[dict]]:
    """Per scale, one row per seed: AUC, final-3, mean |F|, Φ (where logged) and Q over the second half, |F| / Q."""
    rows = defaultdict(list)
    for r in sorted(runs, key=lambda r: (float(r.get("shaping.potential_scale", 1.0)), r.seed)):
        bonus, q = _late_mean(r, "ssrs/potential_bonus_abs"), _late_mean(r, "train/q_mean")
        rows[float(r.get("shaping.potential_scale", 1.0))].append(
            {"seed": r.seed, **run_scores(r), "bonus": bonus, "phi": _late_mean(r, "ssrs/potential_mean"), "q": q,
             "ratio": bonus / abs(q) if q else float("nan")})
    return dict(rows)


def choose_scale(rows: dict[float, list[dict]]) -> float:
    """The rule above.

    Examples:
        >>> choose_scale({1.0: [{"auc": 0.10}], 10.0: [{"auc": 0.20}], 50.0: [{"auc": 0.19}]})
        50.0
        >>> choose_scale({1.0: [{"auc": 0.10}], 10.0: [{"auc": 0.20}], 50.0: [{"auc": 0.05}]})
        10.0
    """
    auc = {scale: float(np.mean([row["auc"] for row in seeds])) for scale, seeds in rows.items()}
    best = max(auc.values())
    return max(scale for scale, value in auc.items() if value >= best - TIE)


def table(rows: dict[float, list[dict]]) -> str:
    lines = ["| potential_scale | seed | AUC | final-3 | mean abs(F) per row | mean Φ | mean Q (critic) | abs(F) / Q |",
             "|---|---|---|---|---|---|---|---|"]
    for scale, seeds in rows.items():
        for row in seeds:
            lines.append(f"| {scale:g} | {row['seed']} | {fmt(row['auc'])} | {fmt(row['final3'])} | {fmt(row['bonus'])} | "
                         f"{fmt(row['phi'])} | {fmt(row['q'])} | {fmt(row['ratio'])} |")
        mean = {k: float(np.mean([r[k] for r in seeds])) for k in ("auc", "final3", "bonus", "phi", "q", "ratio")}
        lines.append(f"| **{scale:g}** | mean | **{fmt(mean['auc'])}** | {fmt(mean['final3'])} | {fmt(mean['bonus'])} | "
                     f"{fmt(mean['phi'])} | {fmt(mean['q'])} | {fmt(mean['ratio'])} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("root", help="the pilot's sweep directory (or a copy of its runs)")
    args = parser.parse_args(argv)
    rows = pilot_rows([r for r in load_runs(args.root) if r.shaping == "ssrs_potential"])
    if not rows:
        raise SystemExit(f"error: no finished shaping=ssrs_potential run under {args.root}")
    print(table(rows))
    print(f"\nchosen by the rule: potential_scale = {choose_scale(rows):g}")


if __name__ == "__main__":
    main()
