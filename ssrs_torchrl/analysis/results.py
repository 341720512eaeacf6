"""RESULTS.md, its figures and the merged results file, regenerated from run directories alone.

    python -m ssrs_torchrl.analysis.results results/ --out RESULTS.md [--k 3] [--reps 2000]

writes ``RESULTS.md`` (the main comparison, probability of improvement over the plain backbone, the Atari
human-normalised aggregate, the ST/NST, augmentation and β / λ / p_u tables, with the paper's numbers
beside ours where it prints any), ``figures/*.png`` and ``results.csv`` (see ``stats.write_merged``)
beside it. Every number comes from the runs' ``summary.json`` and ``config.yaml``; the bootstrap is
seeded, so the same runs give the same file.
"""
from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

import numpy as np

from ssrs_torchrl import schema
from ssrs_torchrl.analysis import oracle, paired, stats
from ssrs_torchrl.analysis.render import fmt, mean_std
from ssrs_torchrl.analysis.render import pyplot as _plt
from ssrs_torchrl.analysis.render import table as _table
from ssrs_torchrl.analysis.stats import ATARI_REFERENCE_SOURCE, CENTER, CENTER_RULE, Run, center_ci, variant_label
from ssrs_torchrl.train.rundir import slug

# The paper's Table "Average best score of SSRS with (SSRS-ST) and without (SSRS-NST) the monotonicity
# constraint". Its caption says "mean ± std over 3 seeds", but the ± is over the augmentation variants
# (issue 12); Venture's 262.5 ± 47.9 is, e.g., what four scores 200, 250, 300, 300 give with the sample std.
PAPER_ST_NST = {
    "seaquest": {"ST": "476.6 ± 85", "NST": "447.5 ± 18.9"},
    "hero": {"ST": "8825 ± 2317", "NST": "7596.6 ± 81.4"},
    "montezuma": {"ST": "166.6 ± 104", "NST": "100 ± 70.7"},
    "venture": {"ST": "200 ± 0", "NST": "262.5 ± 47.9"},
}
# The paper's Table "Performance of SSRS with different consistency coefficients β in the Venture environment"
# (best score, no spread given).
PAPER_BETA = {"venture": {"0.3": "226", "0.4": "230", "0.5": "223", "0.6": "233", "0.7": "236"}}
# What the paper ran each of those games with (conf/game/): its backbone, at 1M emulator frames = 250k env steps, SSRS
# without a dial. Where we have several row groups on a game, its numbers go beside the one run so.
PAPER_PROTOCOL = {"seaquest": "c51", "kangaroo": "c51", "hero": "discrete_sac", "montezuma": "discrete_sac",
                  "venture": "discrete_sac"}
PAPER_BUDGET = 250_000
PAIRED_HEADING = "Paired by seed, with the verdict rule fixed before the runs"  # the test bed's section
VERDICT_SEEDS = 3  # the fewest runs a side for which the interval of P(X > Y) is read as a verdict
VERDICT_ALPHA = 0.05  # ... and only where the exact rank test's p lies below it
GREEDY_ALGOS = ("dqn", "c51")  # Q-learners: their evaluation is the argmax whatever eval_exploration says
AUGMENT_NAMES = {"entropy": "SSRS-S", "entropy_histogram": "SSRS-S (histogram)", "cutout": "SSRS-C", "smooth": "SSRS-M"}
PAPER_NOTE_MAIN = ("The paper prints no numbers for this comparison, only best-score curves; its text "
                   "claims SSRS reaches nearly twice RCP's best score on MontezumaRevenge.")
PAPER_NOTE_AUGMENT = ("The paper prints no augmentation table; its conclusion claims entropy augmentation (SSRS-S) gains "
                      "15.8 % in best score over the other augmentations.")

SHAPING_NOTE = (
    "Means over each group's runs (the lift's is geometric: it is a ratio, and one seed's large lift would swamp "
    "an arithmetic mean). *Size of Z*: the distinct env rewards seen, r0 included (1: the agent never met "
    "a reward); the estimator steps only once it has a rewarded transition. *Shaped %*: the share of zero-reward "
    "sampled rows the relabel gave a reward, averaged over the run (`ssrs/unlabelled_shaped_fraction`). Held-out "
    "numbers are from each run's latest evaluation that reports them (recall needs a rewarded transition in the "
    "rollouts): *recall*, rewarded transitions the estimator decodes as "
    "rewarded; *specificity*, zero-reward ones it leaves at r0; *lift d ≤ 4*, P(shaped | an env reward within 4 "
    "steps) / P(shaped | no reward ahead) (1 = shaping lands anywhere; – where the rollouts had no reward, or a "
    "reward ahead of every step, as in a Fetch episode that ends in success). A group whose runs never met a "
    "reward shaped nothing: SSRS has nothing to infer from until the agent finds one. The *dial* column: the controller that "
    "holds φ* starts at the first reward, so where Z held only r0 it never engaged and a \"dialled\" run is a run in "
    "which nothing could be shaped (also marked in the main table).")


def _last_scalar(run: Run, metric: str, never: float) -> float:
    """A logged counter's last value (counters are logged once they move: ``never`` before)."""
    values = run.scalars(metric)[1]
    return float(values[-1]) if values.size else never


def dial_state(runs: list[Run]) -> str:
    """Whether a φ* group's controller ever had anything to hold: it starts at the first reward, so in a run
    whose Z held only r0 it never engaged and nothing was shaped ("" for a group without φ*)."""
    dialled = [r for r in runs if (r.config.get("shaping") or {}).get("target_shaped_fraction") not in (None, 0)]
    if not dialled:
        return ""
    idle = sum(_last_scalar(r, "ssrs/reward_set_size", 1.0) <= 1 for r in dialled)
    if idle == len(dialled):
        return "dial never engaged: Z held only r0"
    return f"dial never engaged in {idle} of {len(dialled)} runs" if idle else "dial engaged"


def _steps(runs: list[Run]) -> str:
    steps = sorted({r.env_steps for r in runs})
    return f"{steps[0]:,}" if len(steps) == 1 else f"{steps[0]:,}–{steps[-1]:,}"


def _wall(runs: list[Run]) -> str:
    walls = [r.summary["wall_time_s"] for r in runs if r.summary.get("wall_time_s")]
    return f"{np.mean(walls) / 3600:.2f}" if walls else "–"


def eval_protocol(run: Run) -> str:
    """How the run's evaluations played: sampled actions (``eval_exploration=random`` on a stochastic policy) or
    the policy's mode (argmax, mean; a Q-learner is greedy either way), and the cap on an episode's env steps."""
    sampled = run.get("eval_exploration", "deterministic") == "random" and run.algo not in GREEDY_ALGOS
    cap = run.get("env.eval_max_steps")
    return ("sampled" if sampled else "mode") + (f", ≤ {int(cap):,} steps" if cap else "")


def run_ale_label(run: Run) -> str:
    """The ALE semantics a run played, ``v5 (sticky 0.25, skip 4)`` or ``v4 (sticky 0, skip 2–4)`` (from its summary,
    or from its config where the summary predates ``env_semantics``); "" for a run of another family."""
    semantics = run.summary.get("env_semantics") or schema.ale_semantics(run.config.get("env"))
    return schema.ale_label(semantics) if semantics else ""


def _metric_name(metric: str) -> str:
    return metric.removeprefix("eval/").replace("_", " ")


def main_table(scores: dict, k: int, reps: int) -> str:
    if not scores:
        return "_No finished runs._"
    rows = []
    for key, g in scores.items():
        hns = g.hns_final
        dial = dial_state(g.runs)
        variant = f"{key[3]} ({dial})" if dial and dial != "dial engaged" else key[3]
        rows.append([key[0], key[1], key[2], variant or "–", str(len(g.runs)), _steps(g.runs), _metric_name(g.metric),
                     mean_std(g.best), center_ci(g.final, reps), center_ci(hns, reps) if hns is not None else "–",
                     _wall(g.runs)])
    header = ["env", "algo", "shaping", "variant", "seeds", "env steps", "metric", "best (mean ± std)",
              f"final-{k} {CENTER} [95% CI]", f"final-{k} human-norm. {CENTER} [95% CI]", "wall h / run"]
    return _table(header, rows)


def improvement_table(scores: dict, reps: int, blocks=()) -> str:
    """P(X > Y) on final-k scores of each group against the plain backbone (``shaping=none``, same env, algo and
    budget), against RCP (``algo=rcp``) on the same env and budget, and SSRS against SORS on its backbone (the
    paper's comparison: two learned shapings).

    ``blocks``: the test-bed blocks (``paired.find_blocks``).
    A row whose two sides both lie in one of them is an unpaired reading of runs the test bed judges paired by seed,
    on other scores (final-k, not AUC) and on every seed either side has: it says so beside its verdict, which is
    not the test bed's."""
    paired_blocks = {(b.env, b.algo, b.budget, b.code, b.protocol) for b in blocks}
    rows = []
    for (env, algo, shaping, variant, budget), g in scores.items():
        if shaping == "none":
            continue
        for (e2, a2, s2, v2, b2), base in scores.items():
            plain = (a2 == algo or a2 == "rcp") and s2 == "none"  # RCP: the paper's baseline on any backbone
            sors = shaping == "ssrs" and a2 == algo and s2 == "sors"
            if e2 == env and (plain or sors) and b2 == budget:
                p, lo, hi = stats.probability_of_improvement(g.final, base.final, reps=reps)
                exact = stats.rank_test_p(g.final, base.final)
                verdict = _verdict(lo, hi, exact, len(g.runs), len(base.runs))
                if oracle.provenance(g) != oracle.provenance(base):  # the labels name both; the verdict says so too
                    verdict += " (across code versions or protocols)"
                elif (env, algo, budget, *oracle.provenance(g)) in paired_blocks:
                    verdict += " (unpaired; the test bed's rule decides: *Paired by seed*)"
                rows.append([env, algo, f"{shaping} ({variant})" if variant else shaping,
                             f"{a2}/{s2} ({v2})" if v2 else f"{a2}/{s2}", f"{len(g.runs)} vs {len(base.runs)}",
                             f"{p:.2f} [{lo:.2f}, {hi:.2f}]", f"{exact:.3g}", verdict])
    if not rows:
        return "_No group has a plain-backbone (`shaping=none`) baseline with the same env, algo and budget._"
    return (_table(["env", "algo", "X", "Y", "seeds", "P(X > Y) [95% CI]", "p (exact)", "X ≠ Y?"], rows)
            + f"\n\n*p (exact)*: the two-sided permutation p-value of P(X > Y) over every split of the runs' scores. "
              f"*X ≠ Y?*: whether the interval excludes 0.5 and p < {VERDICT_ALPHA}, given {VERDICT_SEEDS} seeds a "
              "side; a row whose X and Y ran different code versions or evaluation protocols says so beside its "
              "verdict (each side's label names them). At a few seeds the bootstrap interval is narrower than the "
              "seeds support: two groups of 3 that never overlap give [1, 1] (or [0, 0]), but p = 0.1, so 3 against "
              "3 can show no difference; 4 against 4 (p ≥ 0.029) or 3 against 5 (p ≥ 0.036) can. A row marked "
              "*unpaired* compares two arms of an oracle test bed without its pairing by seed, on final-k rather "
              "than its AUC and over every seed either side ran: the test bed's own verdicts, by its rule fixed "
              f"before the runs, are under *{PAIRED_HEADING}*, and where the two disagree that rule decides.")


def _verdict(lo: float, hi: float, p: float, n_x: int, n_y: int) -> str:
    if min(n_x, n_y) < VERDICT_SEEDS:
        return f"– (fewer than {VERDICT_SEEDS} seeds a side)"
    if p >= VERDICT_ALPHA:
        return "no"
    return "X better" if lo > 0.5 else "Y better" if hi < 0.5 else "no"


def _aggregate_rows(matrices: dict, reps: int) -> str:
    rows = []
    for method, x in matrices.items():
        center = stats.interval_estimate(x, reps=reps)
        mean = stats.interval_estimate(x, func=lambda s: np.array([np.mean(s)]), reps=reps)
        rows.append([method, str(x.shape[0]), *(f"{fmt(p)} [{fmt(lo)}, {fmt(hi)}]" for p, lo, hi in (center, mean))])
    return _table(["method", "runs per game", f"{CENTER} [95% CI]", "mean [95% CI]"], rows)


def atari_aggregate(scores: dict, reps: int) -> tuple[str, dict, list]:
    """The human-normalised aggregate over every Atari game, of the methods that have runs on all of them; then,
    for each method that misses a game, the same over the games it has, beside every method that has them too
    (so a method run on fewer games is compared on those, not left out)."""
    matrices, games, backbone = stats.atari_matrices(scores)
    per_method, _ = stats.atari_methods(scores)
    subsets = sorted({tuple(sorted(v)) for m, v in per_method.items() if m not in matrices and len(v) >= 2},
                     key=lambda g: (-len(g), g))
    if not matrices and not subsets:
        return ("_Fewer than two Atari games have runs of the same method; no aggregate._", {}, games)
    chosen, _ = stats.atari_groups(scores)
    shown = {m for m, v in per_method.items() if len(v) >= 2}  # the methods that enter a table below
    entering = {g: [r for (m, game), key in chosen.items() if game == g and m in shown for r in scores[key].runs]
                for g in games}
    protocols = {g: sorted({eval_protocol(r) for r in entering[g]}) for g in games}
    semantics = {g: sorted({run_ale_label(r) for r in entering[g]} - {""}) for g in games}
    games_text = ", ".join(f"{g} ({backbone.get(g, '?')}; {' / '.join(protocols[g])}"
                           + (f"; ALE {' / '.join(semantics[g])}" if semantics[g] else "") + ")" for g in games)
    mixed = len({tuple(p) for p in protocols.values()}) > 1
    text = (f"Games (backbone; evaluation: sampled actions or the policy's mode, and the cap on an episode's env "
            f"steps; ALE semantics: sticky-action probability, frame skip): {games_text}. "
            + ("**The games were evaluated under different protocols**: a game's scores compare its methods, but the "
               "aggregate adds scores played in different ways. " if mixed else "")
            + "".join(f"**{g}'s methods were evaluated under different protocols.** " for g in games
                      if len(protocols[g]) > 1)
            + "".join(f"**{g}'s methods ran under different ALE semantics**: each method's label names its own, so no "
                      "method adds scores of both. "
                      for g in games if len(semantics[g]) > 1)
            + f"Final-k scores human-normalised, (score − random) / (human − random), "
            f"with the reference scores of {ATARI_REFERENCE_SOURCE}; {CENTER} and mean over all runs × games, "
            "stratified bootstrap over runs within each game.\n\n"
            + (_aggregate_rows(matrices, reps) if matrices else "_No method has runs on every one of these games._"))
    for subset in subsets:
        sub, _, _ = stats.atari_matrices(scores, list(subset))
        missing = sorted(m for m, v in per_method.items() if tuple(sorted(v)) == subset)
        text += (f"\n\n{', '.join(f'`{m}`' for m in missing)} {'has' if len(missing) == 1 else 'have'} runs on "
                 f"{', '.join(subset)} only; every method on those games:\n\n" + _aggregate_rows(sub, reps))
    return text, matrices, games


def shaping_table(scores: dict) -> str:
    """What SSRS had to learn from and what it shaped, per SSRS group (mean over its runs): the size of Z and
    the estimator steps at the end, the shaped share of unlabelled sampled rows over the run, and the held-out
    recall, specificity and lift of each run's latest evaluation that reports them (see ``ssrs_torchrl.ssrs.diagnostics``),
    the lift averaged geometrically."""
    def mean(values):
        v = np.asarray([x for x in values if np.isfinite(x)], dtype=float)
        return float(v.mean()) if v.size else float("nan")

    def geometric_mean(values):  # for a ratio: lifts of 4 and 1/4 average to 1, not to 2.1
        v = np.asarray([x for x in values if np.isfinite(x) and x > 0], dtype=float)
        return float(np.exp(np.log(v).mean())) if v.size else float("nan")

    last = _last_scalar

    def last_eval(run: Run, metric: str) -> float:
        values = run.history(metric)[1]
        return float(values[-1]) if values.size else float("nan")

    rows = []
    for (env, algo, shaping, variant, budget), g in scores.items():
        if shaping != "ssrs":
            continue
        shaped = [mean(r.scalars("ssrs/unlabelled_shaped_fraction")[1]) for r in g.runs]
        rows.append([env, algo, variant or "–", f"{budget:,}", str(len(g.runs)), dial_state(g.runs) or "–",
                     fmt(mean(last(r, "ssrs/reward_set_size", 1.0) for r in g.runs)),
                     fmt(mean(last(r, "ssrs/estimator_updates", 0.0) for r in g.runs)),
                     fmt(100 * mean(shaped)),
                     *(fmt(mean(last_eval(r, f"ssrs/{m}") for r in g.runs))
                       for m in ("heldout_recall", "heldout_specificity")),
                     fmt(geometric_mean(last_eval(r, "ssrs/lift_d4") for r in g.runs))])
    if not rows:
        return "_No SSRS runs._"
    return _table(["env", "algo", "variant", "budget", "seeds", "dial", "size of Z at end",
                   "estimator steps", "shaped % of unlabelled sampled rows", "held-out recall",
                   "held-out specificity", "lift d ≤ 4 (geometric mean)"], rows)


def _sort_key(value: str):
    try:
        return (0, float(value), value)
    except ValueError:
        return (1, 0.0, value)


def ablation_table(runs: list[Run], key: str, name: str, value_of, k: int, reps: int, paper: dict | None = None,
                   paper_header: str = "paper") -> str:
    """One row per (env, algo, budget, other variant keys, value of ``key``) over the SSRS runs.

    A row group (env, algo, budget, other keys) appears where ``key`` takes two or more values. On an env the paper has
    numbers for, its main row group (among those, or among all if none varies: the one run as the paper ran it,
    ``PAPER_PROTOCOL``, else the one with most runs) appears anyway, with the paper's numbers beside ours and a row
    for each value only the paper has.
    """
    paper = paper or {}
    metric = {env: stats.primary_metric([r for r in runs if r.env == env]) for env in {r.env for r in runs}}
    rowgroups = defaultdict(lambda: defaultdict(list))
    for r in runs:
        if r.shaping == "ssrs":
            rowgroups[(r.env, r.algo, r.budget, variant_label(r.variant_items, without=key))][value_of(r)].append(r)
    shown = {g for g, by_value in rowgroups.items() if len(by_value) >= 2}
    with_paper = {}
    for env in paper:
        candidates = [g for g in rowgroups if g[0] == env and (g in shown or not any(s[0] == env for s in shown))]
        if candidates:
            with_paper[env] = max(candidates, key=lambda g: (_as_the_paper_ran(g, rowgroups[g]),
                                                             sum(map(len, rowgroups[g].values())), g))
    rows = []
    for group in sorted(shown | set(with_paper.values())):
        env, algo, budget, rest = group
        numbers = paper.get(env, {}) if with_paper.get(env) == group else {}
        for v in sorted(set(rowgroups[group]) | set(numbers), key=_sort_key):
            members = sorted(rowgroups[group].get(v, []), key=lambda r: r.seed)
            m = metric[env]
            best = [stats.best_score(r, m) for r in members]
            final = [stats.final_k_score(r, m, k) for r in members]
            rows.append([env, algo, f"{budget:,}", rest or "–", v, str(len(members)), _metric_name(m) if members else "–",
                         mean_std(best), center_ci(final, reps), numbers.get(v, "–")])
    if not rows:
        return f"_No SSRS runs with more than one value of `{key}`._"
    return _table(["env", "algo", "budget", "other settings", name, "seeds", "metric", "best (mean ± std)",
                   f"final-{k} {CENTER} [95% CI]", paper_header], rows)


def _as_the_paper_ran(group: tuple, by_value: dict) -> bool:
    env, algo, budget, _ = group
    undialled = all(r.get("shaping.target_shaped_fraction") is None for runs in by_value.values() for r in runs)
    return algo == PAPER_PROTOCOL.get(env) and budget == PAPER_BUDGET and undialled


def _value(dotted: str):
    return lambda r: stats._text(r.get(dotted))


def _monotonicity(r: Run) -> str:
    return "ST" if r.get("shaping.monotonicity", True) else "NST"


def _augment(r: Run) -> str:
    label = stats.augment_label(r.config)
    return AUGMENT_NAMES.get(label, label)


# --------------------------------------------------------------------------------------------- figures


def env_figure(env: str, scores: dict, k: int, reps: int, path: Path) -> bool:
    """Three panels for one env: mean/IQM learning curves with 95 % CI bands (dashed: mean best-so-far, the paper's
    curve), final-k mean/IQM with its CI per group, and the performance profile of the final-k scores."""
    plt = _plt()
    groups = {key: g for key, g in scores.items() if key[0] == env and np.isfinite(g.final).all()}
    if not groups:  # runs never evaluated: nothing to draw
        return False
    fig, (ax_c, ax_i, ax_p) = plt.subplots(1, 3, figsize=(15, 4.2 + 0.25 * len(groups)))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    all_final = np.concatenate([g.final for g in groups.values()])
    lo, hi = all_final.min(), all_final.max()
    pad = 0.05 * (hi - lo) or max(0.5 * abs(hi), 1e-2)  # equal scores (e.g. all 0): a profile still shows the step
    taus = np.linspace(lo - pad, hi + pad, 60)
    for i, (key, g) in enumerate(groups.items()):
        label = "/".join(p for p in key[1:4] if p) + f" @ {key[4]:,} steps (n={len(g.runs)})"
        color = colors[i % len(colors)]
        steps, point, lo, hi = stats.center_curve(g.runs, g.metric, reps=min(reps, 500))
        if steps.size:
            ax_c.plot(steps, point, color=color, label=label)
            ax_c.fill_between(steps, lo, hi, color=color, alpha=0.2)
            best = np.mean([np.maximum.accumulate([dict(zip(*r.history(g.metric)))[s] for s in steps]) for r in g.runs], 0)
            ax_c.plot(steps, best, color=color, ls="--", lw=1)
        p, lo, hi = stats.interval_estimate(g.final, reps=reps)
        ax_i.errorbar([p], [i], xerr=[[p - lo], [hi - p]], fmt="o", color=color, capsize=4)
        prof, plo, phi = stats.performance_profile(g.final, taus, reps=min(reps, 500))
        ax_p.plot(taus, prof, color=color)
        ax_p.fill_between(taus, plo, phi, color=color, alpha=0.15)
    name = _metric_name(next(iter(groups.values())).metric)
    ax_c.set(xlabel="env steps", ylabel=f"eval {name}", title=f"{env}: {CENTER} over seeds, 95% CI")
    ax_i.set(yticks=[], ylim=(-0.5, len(groups) - 0.5), xlabel=f"final-{k} {name}", title=f"final-{k} {CENTER} [95% CI]")
    ax_i.invert_yaxis()
    ax_p.set(xlabel=f"final-{k} {name} τ", ylabel="fraction of runs > τ", title="performance profile")
    ax_p.locator_params(axis="x", nbins=5)
    handles, labels = ax_c.get_legend_handles_labels()
    handles.append(plt.Line2D([], [], color="grey", ls="--", lw=1))
    labels.append("mean best so far (the paper's curve)")
    fig.legend(handles, labels, loc="lower center", ncol=min(3, len(labels)), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.06 * ((len(labels) + 2) // 3), 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def atari_figure(matrices: dict, reps: int, path: Path) -> None:
    plt = _plt()
    fig, (ax_i, ax_p) = plt.subplots(1, 2, figsize=(10, 3.8 + 0.25 * len(matrices)))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    taus = np.linspace(min(0.0, min(x.min() for x in matrices.values())), max(1.0, max(x.max() for x in matrices.values())), 60)
    for i, (method, x) in enumerate(matrices.items()):
        p, lo, hi = stats.interval_estimate(x, reps=reps)
        color = colors[i % len(colors)]
        ax_i.errorbar([p], [i], xerr=[[p - lo], [hi - p]], fmt="o", color=color, capsize=4)
        prof, plo, phi = stats.performance_profile(x, taus, reps=min(reps, 500))
        ax_p.plot(taus, prof, color=color, label=f"{method} (n={x.shape[0]} × {x.shape[1]} games)")
        ax_p.fill_between(taus, plo, phi, color=color, alpha=0.15)
    ax_i.set(yticks=[], ylim=(-0.5, len(matrices) - 0.5), xlabel="human-normalised score", title=f"Atari: {CENTER} [95% CI]")
    ax_i.invert_yaxis()
    ax_p.set(xlabel="human-normalised score τ", ylabel="fraction of runs > τ", title="performance profile")
    fig.legend(*ax_p.get_legend_handles_labels(), loc="lower center", ncol=min(3, len(matrices)), fontsize=8,
               frameon=False)
    fig.tight_layout(rect=(0, 0.07 * ((len(matrices) + 2) // 3), 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------------------ report


def build(roots: list[str], out: str | Path, k: int = stats.DEFAULT_K, reps: int = stats.DEFAULT_REPS,
          figures: str | Path | None = None, merged: str | Path | None = None, plots: bool = True) -> str:
    """Write RESULTS.md (and figures, merged CSV) from the runs under ``roots``; returns the markdown."""
    out = Path(out)
    figures = Path(figures) if figures else out.parent / "figures"
    merged = Path(merged) if merged else out.parent / "results.csv"
    runs = stats.load_runs(*roots)
    unfinished = stats.unfinished_runs(*roots)
    no_cfg = [r for r in runs if not r.config]
    scores = stats.group_scores(runs, k)
    blocks = paired.find_blocks(runs)  # the test bed's paired blocks: their table and the unpaired rows' pointer
    where = ", ".join(f"`{r}`" for r in roots)
    md = [
        "# Results",
        "",
        f"_Generated by `python -m ssrs_torchrl.analysis.results {' '.join(roots)} --out {out.name}` from "
        f"{len(runs)} finished runs under {where}"
        + (f" ({len(unfinished)} unfinished run directories without `summary.json` left out)" if unfinished else "")
        + ". Do not edit by hand: rerun the command._",
        *(["", f"**{len(no_cfg)} runs have no `config.yaml`**: their variant and ablation settings are unknown "
           "(read as the defaults)."] if no_cfg else []),
        "",
        f"**How to read the numbers.** *best* is the best evaluation over a run (the paper's \"best score\"), "
        "shown as mean ± sample std (ddof = 1) over seeds as the paper prints it. Best-so-far is biased upwards "
        f"and noisy, so beside it is *final-{k}*: each run's mean over its last {k} evaluations, summarised over "
        f"seeds by the *{CENTER}*: {CENTER_RULE} (a 25 % trim of 4 would keep 2 of them), with a "
        f"95 % stratified-bootstrap percentile interval (rliable, {reps} replications, seeded). With 3 seeds the "
        "interval spans little more than the seeds' range: read it as a lower bound on the uncertainty. "
        "Fetch is scored by success rate, Atari by return; human-normalised Atari scores use the random / human "
        f"reference scores of {ATARI_REFERENCE_SOURCE}. *variant* names the config keys that differ between runs "
        "of the same env / algo / shaping (φ* is `shaping.target_shaped_fraction`). Runs of different budgets "
        "(env steps) are separate rows; the schedule a preset sets with its budget (evaluation interval, warm-up, "
        "buffer size, update intervals) is named in *variant* only where it differs between runs of one budget. "
        "An Atari run's ALE semantics (`ALE v5 (sticky 0.25, skip 4)`, the default; `ALE v4 (sticky 0, skip 2–4)`, "
        "the paper's code's, `+experiment=paper_protocol_<game>`) are named in every Atari run's *variant* as soon as "
        "two runs differ in them, and beside each game in the Atari aggregate. The code version and evaluation "
        "protocol a run's `summary.json` names (`code=`, `protocol=`; `unrecorded` in runs from before it named "
        "them) are named where runs of one env (on Atari, of any game) differ in them: such runs never pool.",
        "",
        "## Main comparison",
        "",
        main_table(scores, k, reps),
        "",
        PAPER_NOTE_MAIN,
        "",
        "### Probability of improvement over the plain backbone, RCP and SORS",
        "",
        f"P(X > Y): the probability that a random run of X has a higher final-{k} score than a random run of Y "
        "(rliable; 0.5 = no difference), 95 % bootstrap CI.",
        "",
        improvement_table(scores, reps, blocks),
        "",
        "### Atari, human-normalised",
        "",
    ]
    text, matrices, _ = atari_aggregate(scores, reps)
    tasks = oracle.find_tasks(scores)
    md += [text, "", "## What SSRS learned from and what it shaped", "",
           SHAPING_NOTE,
           "", shaping_table(scores), "",
           "## The oracle test bed: when does SSRS help?", "", oracle.NOTE, "", "### Calibration", "",
           oracle.calibration_table(tasks, k, reps), "", "### Gain recovered", "", oracle.GAIN_NOTE, "",
           oracle.gain_table(tasks, scores, k, reps), "",
           f"### {PAIRED_HEADING}", "", paired.__doc__.split("\n\n", 2)[1]
           .replace("\n", " "), "", "The rule: " + paired.RULE, "", paired.paired_section(blocks), "",
           "## Monotonicity constraint: SSRS-ST vs SSRS-NST (`shaping.monotonicity`)", "",
           ablation_table(runs, "shaping.monotonicity", "L_QV", _monotonicity, k, reps, PAPER_ST_NST,
                          "paper (best, mean ± std)"),
           "",
           "The paper's ± is over its augmentation variants (SSRS-S/C/M), not over seeds (issue 12), although its "
           "caption says \"over 3 seeds\"; Venture's 262.5 ± 47.9 is, e.g., what four scores 200, 250, 300, 300 give "
           "with the sample std. It is not comparable with our ± over seeds. The paper trains for \"1000k frames\" with "
           "its own backbones: 1M emulator frames (250k env steps, `paper_<game>`), or, as its code counts them, 1M "
           "agent steps on v4's semantics (`paper_protocol_<game>`).",
           "", "## Augmentation: SSRS-S / SSRS-C / SSRS-M (`augment=entropy / cutout / smooth`)", "",
           ablation_table(runs, "augment", "augmentation", _augment, k, reps),
           "", PAPER_NOTE_AUGMENT, "",
           "## Sensitivity", "",
           "### Consistency coefficient β (`shaping.beta`)", "",
           ablation_table(runs, "shaping.beta", "β", _value("shaping.beta"), k, reps, PAPER_BETA,
                          "paper (best score)"),
           "",
           "The paper's β table is on Venture, one number per β with no spread or seed count given.",
           "", "### Confidence threshold λ (`shaping.threshold`)", "",
           ablation_table(runs, "shaping.threshold", "λ", _value("shaping.threshold"), k, reps),
           "", "### Update probability p_u (`shaping.p_u`)", "",
           ablation_table(runs, "shaping.p_u", "p_u", _value("shaping.p_u"), k, reps),
           "",
           "The paper shows λ and p_u only as a figure (Venture): performance peaks at λ between 0.8 and 0.9 and "
           "is flat in p_u unless p_u approaches 0.",
           ""]
    if runs:
        n = stats.write_merged(runs, merged, k, root=out.parent)
        md += ["## Files", "", f"- `{_rel(merged, out)}`: {n} rows, long format (`{','.join(stats.MERGED_COLUMNS)}`): "
               f"every evaluation of every run and its scores (`score/best_*`, `score/final{k}_*`, `*_hns`); "
               "`pandas.read_csv` reads it. `python -m ssrs_torchrl.analysis.stats <dir> --merged FILE --all-metrics` "
               "adds every logged scalar."]
        if plots:
            figures.mkdir(parents=True, exist_ok=True)
            for env in sorted({key[0] for key in scores}):
                path = figures / f"{slug(env)}.png"  # names from the runs' records: one file inside figures/
                if env_figure(env, scores, k, reps, path):
                    md.append(f"- `{_rel(path, out)}`: {env}: {CENTER} learning curves with 95 % CIs, "
                              f"final-{k} {CENTER} [CI] "
                              "per group, performance profile.")
            for task in (t for t in tasks if t.floor is not None):
                tag = "" if task.name == task.env else f"_{task.provenance[0]}"
                path = figures / f"{slug(f'testbed_{task.env}_{task.algo}_{task.budget}{tag}')}.png"
                oracle.testbed_figure(task, scores, reps, path)
                md.append(f"- `{_rel(path, out)}`: {task.env} ({task.algo}, {task.budget:,} steps): success curves of "
                          "every arm with the floor (plain, sparse) and the oracle (plain, dense twin) as grey bands.")
            if matrices:
                path = figures / "atari_human_normalised.png"
                atari_figure(matrices, reps, path)
                md.append(f"- `{_rel(path, out)}`: Atari human-normalised {CENTER} [CI] and performance profile.")
        md.append("")
    text = "\n".join(md)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return text


def _rel(path: Path, out: Path) -> str:
    try:
        return path.resolve().relative_to(out.parent.resolve()).as_posix()
    except ValueError:
        return str(path)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("roots", nargs="+", help="directories searched recursively for summary.json (e.g. results/)")
    parser.add_argument("--out", default="RESULTS.md", help="the markdown file to write")
    parser.add_argument("--k", type=int, default=stats.DEFAULT_K, help="final-k: evaluations averaged at the end of each run")
    parser.add_argument("--reps", type=int, default=stats.DEFAULT_REPS, help="bootstrap replications")
    parser.add_argument("--figures", help="figure directory (default: figures/ beside --out)")
    parser.add_argument("--merged", help="merged long-format CSV (default: results.csv beside --out)")
    parser.add_argument("--no-plots", action="store_true", help="tables only")
    args = parser.parse_args(argv)
    missing = [r for r in args.roots if not Path(r).is_dir()]
    if missing:
        parser.error(f"no such directory: {', '.join(missing)}")
    build(args.roots, args.out, args.k, args.reps, args.figures, args.merged, plots=not args.no_plots)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
