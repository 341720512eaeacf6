"""The oracle test bed (DESIGN.md §5): sparse tasks whose dense twin says what good shaping would give.

For each sparse task with a dense twin (``env.dense_twin``), the plain backbone (``shaping=none``) on the sparse
task is the *floor* and on the dense twin the *oracle*. :func:`calibration_table` says at which budget the two
separate; :func:`gain_table` gives each arm's share of the dense-reward gain it recovers,
G = (S − S_sparse) / (S_dense − S_sparse), on final-k success and on the area under the success curve (AUC, the
mean success over a run's evaluations), as a mean/IQM over seeds (:func:`stats.center`) with a 95 %
stratified-bootstrap interval that
resamples the arm's seeds and both references' (rliable's ``StratifiedIndependentBootstrap``).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ssrs_torchrl.analysis import stats
from ssrs_torchrl.analysis.render import fmt, pyplot
from ssrs_torchrl.analysis.render import table as _table
from ssrs_torchrl.analysis.stats import CENTER, CENTER_RULE, GroupScores, Run

SUCCESS = "eval/success_rate"
#: a task separates when the oracle reaches this final success while the floor stays at or below FLOOR_MAX
ORACLE_MIN, FLOOR_MAX = 0.8, 0.3
MIN_SEEDS = 3  # per reference, as the calibration runs them
ORACLE_CORR = ("ssrs/oracle_rank_corr", "sors/oracle_rank_corr")

NOTE = (
    "Each sparse task with a dense twin (`env.dense_twin`): the plain backbone (`shaping=none`) on the sparse task "
    "is the *floor*, on the dense twin (`env=<task>_dense`, same maze or arm, episodes and success rule) the "
    "*oracle*. Both are scored by the same success rate (the goal reached on the episode's last step). A task "
    f"*separates* when the oracle's final-k success {CENTER} is ≥ {ORACLE_MIN} and the floor's ≤ {FLOOR_MAX}. One that "
    "misses those lines but whose two 95 % intervals do not overlap is *borderline*: the gain table uses it, "
    "marked, since G still has a gap to measure against, but its G is noisier. One whose intervals overlap cannot "
    "judge a shaping, whatever it does. *first separated* is the first evaluation at which the "
    "seed-mean success curves (each a running mean over k evaluations) meet both conditions. *AUC*: the mean "
    "success over a run's evaluations (the normalised area under its success curve).")
GAIN_NOTE = (
    "*G* = (S − S_floor) / (S_oracle − S_floor): 0 = no help over the plain sparse run, 1 = as good as the designer's "
    f"dense reward, above 1 possible. The {CENTER} over seeds ({CENTER_RULE}) with a 95 % "
    "stratified-bootstrap interval that resamples the "
    "arm's seeds and both references' (so the references' own spread widens it). Rows only for tasks that "
    "separate or are borderline (marked), at the references' budget. *oracle ρ*: Spearman rank correlation, on "
    "held-out evaluation "
    "transitions of the sparse task, between what the shaping learned (SSRS: P(rewarded) = 1 − q_0; SORS: its "
    "learned reward) and the dense twin's reward for the same transitions (`*/oracle_rank_corr`, each run's last "
    "evaluation, mean over seeds): it says whether the learned reward ranks states as a designer's does, "
    "independently of whether the agent then learns from it.")


def auc_score(run: Run, metric: str = SUCCESS) -> float:
    """The mean of ``metric`` over a run's evaluations: the area under its curve over the evaluated span."""
    values = run.history(metric)[1]
    return float(values.mean()) if values.size else float("nan")


@dataclass
class Task:
    """A sparse task's references at one (algo, budget): the floor and oracle groups (no floor where only the
    oracle has run at this budget: a calibration that runs the oracle first)."""

    env: str
    algo: str
    budget: int
    floor: GroupScores | None
    oracle: GroupScores
    provenance: tuple = ()  # (code, protocol) of both references: arms of other code or protocol are not set against them

    @property
    def name(self) -> str:
        """The task, with the code and protocol where they are recorded (runs before provenance read ``unrecorded``)."""
        code, protocol = self.provenance or ("unrecorded", "unrecorded")
        return self.env if code == "unrecorded" and protocol == "unrecorded" else f"{self.env} [{code}, {protocol}]"

    def scores(self, group: GroupScores, kind: str) -> np.ndarray:
        return group.final if kind == "final" else np.array([auc_score(r) for r in group.runs])

    @property
    def separates(self) -> bool:
        return (self.floor is not None and stats.center(self.oracle.final) >= ORACLE_MIN
                and stats.center(self.floor.final) <= FLOOR_MAX)

    @property
    def oracle_best_case(self) -> float:
        """The oracle's final-k mean/IQM if each of its missing seeds (up to :data:`MIN_SEEDS`) scored 1: below
        :data:`ORACLE_MIN`, no seed still to come can make the task separate."""
        final = self.oracle.final
        return stats.center(np.concatenate([final, np.ones(max(0, MIN_SEEDS - len(final)))]))

    def verdict(self, reps: int) -> str:
        """``separates``, ``borderline`` (the lines missed, the two final-k intervals disjoint), ``no``, or, while
        a reference has fewer than :data:`MIN_SEEDS` runs (one seed's interval is a point: "disjoint" would say
        nothing), ``unreachable`` when even perfect missing oracle seeds stay below :data:`ORACLE_MIN`, else
        ``few_seeds``."""
        if self.floor is None or min(len(self.floor.runs), len(self.oracle.runs)) < MIN_SEEDS:
            return "unreachable" if self.oracle_best_case < ORACLE_MIN else "few_seeds"
        if self.separates:
            return "separates"
        floor_hi = stats.interval_estimate(self.floor.final, reps=reps)[2]
        oracle_lo = stats.interval_estimate(self.oracle.final, reps=reps)[1]
        return "borderline" if oracle_lo > floor_hi else "no"


def find_tasks(scores: dict[tuple, GroupScores]) -> list[Task]:
    """Every (sparse env, algo, budget) with plain runs on its dense twin, and on the sparse task where it has them."""
    plain = {(k[0], k[1], k[4], provenance(g)): g for k, g in scores.items() if k[2] == "none" and g.metric == SUCCESS}
    tasks = []
    for (_dense, algo, budget, prov), oracle in plain.items():
        sparse = oracle.runs[0].get("env.sparse_twin")
        if sparse:
            tasks.append(Task(sparse, algo, budget, plain.get((sparse, algo, budget, prov)), oracle, prov))
    return sorted(tasks, key=lambda t: (t.env, t.algo, t.budget, t.provenance))


def provenance(group: GroupScores) -> tuple:
    """(code, protocol) of a group's runs (one value each: they are variant keys, ``stats.provenance_items``)."""
    return tuple(stats.provenance_items(group.runs[0].summary).values())


def first_separated(task: Task, k: int = stats.DEFAULT_K) -> int | None:
    """The first evaluation step at which the seed-mean running-mean (k evaluations) curves separate."""
    def curve(group):
        histories = [dict(zip(*map(np.ndarray.tolist, r.history(SUCCESS)))) for r in group.runs]
        steps = sorted(set.intersection(*(set(h) for h in histories)))
        mean = np.array([[h[s] for s in steps] for h in histories]).mean(0)
        return {s: float(mean[max(0, i - k + 1): i + 1].mean()) for i, s in enumerate(steps)}

    floor, oracle = curve(task.floor), curve(task.oracle)
    hits = [s for s in sorted(set(floor) & set(oracle)) if oracle[s] >= ORACLE_MIN and floor[s] <= FLOOR_MAX]
    return hits[0] if hits else None


VERDICTS = {"separates": "separates",
            "borderline": f"borderline: misses {ORACLE_MIN} / {FLOOR_MAX}, intervals disjoint; used, marked",
            "no": "does not separate: cannot judge shaping",
            "few_seeds": f"not judged: fewer than {MIN_SEEDS} seeds per reference",
            "unreachable": f"does not separate: the oracle's final-k {CENTER} stays below {ORACLE_MIN} even if its "
                           f"missing seeds (of {MIN_SEEDS}) all scored 1"}


def calibration_table(tasks: list[Task], k: int, reps: int) -> str:
    if not tasks:
        return "_No sparse task has plain runs on both it and its dense twin yet._"
    rows = []
    for t in tasks:
        oracle_auc = fmt(float(np.mean(t.scores(t.oracle, "auc"))))
        if t.floor is None:  # the oracle ran first: its columns only
            floor_cells = ["0", "– (not run)", "–", "–"]
        else:
            first = first_separated(t, k)
            floor_cells = [str(len(t.floor.runs)), stats.center_ci(t.floor.final, reps),
                           fmt(float(np.mean(t.scores(t.floor, "auc")))), f"{first:,}" if first is not None else "never"]
        n_floor, floor_final, floor_auc, first_cell = floor_cells
        rows.append([t.name, t.algo, f"{t.budget:,}", f"{n_floor} / {len(t.oracle.runs)}", floor_final,
                     stats.center_ci(t.oracle.final, reps), floor_auc, oracle_auc, first_cell, VERDICTS[t.verdict(reps)]])
    return _table(["task", "algo", "budget", "seeds floor / oracle", f"floor final-{k} {CENTER} [95% CI]",
                   f"oracle final-{k} {CENTER} [95% CI]", "floor AUC", "oracle AUC", "first separated", "verdict"], rows)


def gain_recovered(scores: np.ndarray, floor: np.ndarray, oracle: np.ndarray, reps: int, seed: int = 0):
    """G of the arm's mean/IQM between the floor's and the oracle's, with a bootstrap CI over all three's seeds."""
    library, _ = stats._require_rliable()
    x, f, o = (stats._matrix(s) for s in (scores, floor, oracle))

    def func(a, b, c):
        gap = stats._center(c) - stats._center(b)
        return np.array([(stats._center(a) - stats._center(b)) / gap if abs(gap) > 1e-9 else np.nan])

    point = func(x, f, o)
    lo, hi = stats._bootstrap(library.StratifiedIndependentBootstrap(x, f, o), seed).conf_int(
        func, reps=reps, size=0.95, method="percentile")
    return float(point[0]), float(lo[0]), float(hi[0])


def oracle_rank_corr(runs: list[Run]) -> float:
    """The mean over runs of the last evaluation's oracle rank correlation (SSRS's or SORS's), NaN if none."""
    values = []
    for r in runs:
        for metric in ORACLE_CORR:
            v = r.history(metric)[1]
            if v.size:
                values.append(float(v[-1]))
    return float(np.mean(values)) if values else float("nan")


def gain_table(tasks: list[Task], scores: dict[tuple, GroupScores], k: int, reps: int) -> str:
    rows = []
    for t in (t for t in tasks if t.verdict(reps) in ("separates", "borderline")):
        task = t.name if t.separates else f"{t.name} (borderline)"
        for key, g in scores.items():
            if (key[0] != t.env or key[1] != t.algo or key[4] != t.budget or g.metric != SUCCESS or g is t.floor
                    or provenance(g) != t.provenance):
                continue
            gains = [gain_recovered(t.scores(g, kind), t.scores(t.floor, kind), t.scores(t.oracle, kind), reps)
                     for kind in ("final", "auc")]
            arm = f"{key[2]} ({key[3]})" if key[3] else key[2]
            rows.append([task, t.algo, f"{t.budget:,}", arm, str(len(g.runs)), stats.center_ci(g.final, reps),
                         *(f"{fmt(p)} [{fmt(lo)}, {fmt(hi)}]" for p, lo, hi in gains), fmt(oracle_rank_corr(g.runs))])
    if not rows:
        return "_No task separates yet: no gain can be measured._"
    return _table(["task", "algo", "budget", "arm", "seeds", f"final-{k} success {CENTER} [95% CI]",
                   f"G final-{k} {CENTER} [95% CI]", f"G AUC {CENTER} [95% CI]", "oracle ρ"], rows)


def testbed_figure(task: Task, scores: dict[tuple, GroupScores], reps: int, path: Path) -> None:
    """Success curves (mean/IQM, 95 % CI) of every arm on a task, with the floor and the oracle as grey bands."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for ref, name, shade in ((task.floor, "floor: plain, sparse", "0.55"), (task.oracle, "oracle: plain, dense twin", "0.2")):
        steps, point, lo, hi = stats.center_curve(ref.runs, SUCCESS, reps=min(reps, 500))
        ax.fill_between(steps, lo, hi, color=shade, alpha=0.3, label=f"{name} (n={len(ref.runs)})")
        ax.plot(steps, point, color=shade, lw=1, ls="--")
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    arms = [(key, g) for key, g in scores.items() if key[0] == task.env and key[1] == task.algo
            and key[4] == task.budget and key[2] != "none" and provenance(g) == task.provenance]
    for i, (key, g) in enumerate(arms):
        steps, point, lo, hi = stats.center_curve(g.runs, SUCCESS, reps=min(reps, 500))
        label = f"{key[2]} ({key[3]})" if key[3] else key[2]
        ax.plot(steps, point, color=colors[i % len(colors)], label=f"{label} (n={len(g.runs)})")
        ax.fill_between(steps, lo, hi, color=colors[i % len(colors)], alpha=0.15)
    ax.set(xlabel="env steps", ylabel="eval success rate", ylim=(-0.02, 1.02),
           title=f"{task.env} ({task.algo}): {CENTER} over seeds, 95% CI")
    ax.legend(fontsize=7, loc="upper left", frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
