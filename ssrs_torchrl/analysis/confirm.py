"""The confirmatory experiment's analysis, as ``docs/confirmatory.md`` fixed it before the first run.

    python -m ssrs_torchrl.analysis.confirm results/confirm_pointmaze_medium [multirun/confirm_pointmaze_medium ...]

**One look.** Until every planned cell has every planned seed finished (the plan: the seeds of
``conf/experiment/confirm_pointmaze_medium.yaml``, the arms of :data:`ARMS`), this prints what is missing and exits
1, computing nothing; it never reads a score early. Then it computes, once, for the primary comparison and the
secondaries (each against the floor, and three between arms):

* G = mean(d) / mean(gap) on AUC, d_i = AUC(a)_i − AUC(b)_i and gap_i = AUC(oracle)_i − AUC(floor)_i at seed i;
* its BCa bootstrap 95 % interval (:data:`REPS` resamples of seeds, all cells of a seed together: scipy's
  ``bootstrap(paired=True, method="BCa")``), which decides; the percentile bootstrap (the v2 grid's method) and a
  t-based interval (mean(d) ± t·SE over mean(gap)) beside it;
* the exact one-sided sign-flip p of mean(d) > 0, counted over integers: every AUC is a multiple of 1/300 (30
  evaluations of 10 episodes), so Σ ±d_i takes integer steps and its 2^n-vector distribution is a convolution
  (exact at any n, where enumerating the sign vectors stops at about 20);
* Holm-adjusted p over the :data:`SECONDARY` family (statsmodels' ``multipletests``);
* the verdicts: primary **confirmed** (BCa above 0 and p < α), **refuted** (not confirmed and BCa's upper end below
  :data:`REFUTE_BELOW`, the v2 estimate), **undecided** otherwise; a secondary **helps** (between arms: **differs**)
  when its Holm p < α and its BCa interval lies above 0, **does not help** when the interval lies below
  :data:`NO_HELP_BELOW`, undecided otherwise;
* beside each: the largest single seed's share of Σd and the verdict without that seed (a reading; the rule decides).
"""
from __future__ import annotations

import argparse
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: the plan, in a checkout's conf/ (an installed package has the same file under ssrs_torchrl/conf/)
_CHECKOUT, _INSTALLED = (Path(__file__).resolve().parents[k] / "conf" / "experiment" / "confirm_pointmaze_medium.yaml"
                         for k in (2, 1))
PLAN = _INSTALLED if _INSTALLED.is_file() and not _CHECKOUT.is_file() else _CHECKOUT
FLOOR, ORACLE, PRIMARY_ARM = "floor", "oracle", "ssrs_target_0.02"
#: the secondary family, Holm-adjusted together: five arms against the floor, then three between arms
SECONDARY = (("ssrs", FLOOR), ("supervised_target_0.02", FLOOR), ("placebo_0.02", FLOOR),
             ("ssrs_target_0.005", FLOOR), ("ssrs_target_0.05", FLOOR),
             (PRIMARY_ARM, "ssrs"), (PRIMARY_ARM, "supervised_target_0.02"), (PRIMARY_ARM, "placebo_0.02"))
ARMS = (FLOOR, ORACLE, PRIMARY_ARM) + tuple(a for a, b in SECONDARY if b == FLOOR)
ALPHA, REFUTE_BELOW, NO_HELP_BELOW = 0.05, 0.22, 0.25
#: an AUC's step: the mean of 30 evaluations of 10 episodes each
UNIT = 1 / 300
REPS = 100_000


def n_for(delta: float, sd: float = 0.10, alpha: float = ALPHA, power: float = 0.8) -> int:
    """Seeds for ``power`` in the one-sided paired t-test at ``alpha`` of an effect ``delta`` with SD(d) = ``sd``
    (docs/confirmatory.md's calculation, by the noncentral t).

    Examples:
        >>> n_for(0.22 * 0.25), n_for(0.22 * 0.20)
        (22, 34)
    """
    from scipy import stats

    n = 2
    while 1 - stats.nct.cdf(stats.t.ppf(1 - alpha, n - 1), n - 1, delta / sd * n ** 0.5) < power:
        n += 1
    return n


def planned_n(gap: float, population: int = 8) -> int:
    """The plan's rule: the smallest multiple of ``population`` at or above ``n_for(0.22 × gap)``.

    Examples:
        >>> planned_n(0.25), planned_n(0.20), planned_n(0.30)
        (24, 40, 16)
    """
    return -(-n_for(REFUTE_BELOW * gap) // population) * population


def integer_sign_flip_p(d, unit: float = UNIT, alternative: str = "greater") -> float:
    """Exact one-sided sign-flip p of mean(d) when every d_i is a multiple of ``unit``: the share of the 2^n sign
    vectors whose Σ ±|d_i| is at least (``greater``) or at most (``less``) the observed Σ d_i, counted by
    convolving the n two-point distributions over integers.

    Examples:
        >>> integer_sign_flip_p([0.1, 0.3, 0.2, 0.4, 0.5], unit=0.1)  # all five positive: only the observed signs
        0.03125
        >>> integer_sign_flip_p([0.1, -0.3, 0.2], unit=0.1)  # sum 0: 5 of the 8 sign vectors reach it
        0.625
    """
    steps = np.asarray(d, dtype=float) / unit
    k = np.rint(steps).astype(np.int64)
    if k.size == 0 or np.abs(steps - k).max() > 1e-6:
        raise ValueError(f"an integer sign-flip test needs at least one difference, each a multiple of {unit:g}")
    k = np.abs(k)
    counts = np.zeros(2 * k.sum() + 1)  # counts[j]: sign vectors with Σ ±k_i = j − Σk
    counts[k.sum()] = 1.0  # float64 holds every count exactly up to 2^53 (n ≤ 53)
    for step in k[k > 0]:
        counts = np.roll(counts, step) + np.roll(counts, -step)  # the ends stay zero: |Σ| never exceeds Σk
    counts *= 2.0 ** (k == 0).sum()  # a zero flips to itself: both of its signs give the same sum
    observed = int(np.rint(np.asarray(d, dtype=float).sum() / unit)) + k.sum()
    hits = counts[observed:] if alternative == "greater" else counts[:observed + 1]
    return float(hits.sum() / 2.0 ** k.size)


def _g(d, gap, axis=-1):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.mean(d, axis=axis) / np.mean(gap, axis=axis)


def intervals(d, gap, reps: int = REPS, seed: int = 0, size: float = 0.95) -> dict[str, tuple[float, float]]:
    """G's 95 % intervals: ``bca`` (decides), ``percentile`` and ``t``, each ``(lo, hi)``; seeds resampled jointly.

    Examples:
        >>> iv = intervals([0.02, 0.05, 0.03, 0.06, 0.04], [0.2, 0.25, 0.3, 0.2, 0.25], reps=2000)
        >>> all(lo < 0.16 < hi for lo, hi in iv.values())  # G = 0.04 / 0.24
        True
    """
    from scipy import stats

    from ssrs_torchrl.analysis.paired import paired_bootstrap

    d, gap = np.asarray(d, dtype=float), np.asarray(gap, dtype=float)
    if d.size < 2 or abs(gap.mean()) < 1e-12:  # no interval from one seed, no G without a gap
        return {name: (float("nan"), float("nan")) for name in ("bca", "percentile", "t")}
    g = float(_g(d, gap))
    if np.allclose(d, g * gap, rtol=0, atol=1e-12):  # every resample gives G itself: BCa's bias term is undefined
        bca = (g, g)
    else:
        ci = stats.bootstrap((d, gap), _g, paired=True, vectorized=True, n_resamples=reps, confidence_level=size,
                             method="BCa", rng=np.random.default_rng(seed)).confidence_interval  # _g: no 0/0 warnings
        bca = (float(ci.low), float(ci.high))
    _, (_, p_lo, p_hi) = paired_bootstrap(d, gap, reps=reps, seed=seed, size=size)
    half = stats.t.ppf((1 + size) / 2, d.size - 1) * d.std(ddof=1) / np.sqrt(d.size)
    t_ends = sorted(((d.mean() - half) / gap.mean(), (d.mean() + half) / gap.mean()))  # ordered under a gap < 0 too
    return {"bca": bca, "percentile": (p_lo, p_hi), "t": (t_ends[0], t_ends[1])}


def holm(pvalues) -> list[float]:
    """Holm's step-down adjustment of one family of p-values (statsmodels).

    Examples:
        >>> [round(p, 3) for p in holm([0.01, 0.04, 0.03])]
        [0.03, 0.06, 0.06]
    """
    from statsmodels.stats.multitest import multipletests

    return [float(p) for p in multipletests(list(pvalues), method="holm")[1]]


def primary_verdict(bca: tuple[float, float], p: float) -> str:
    """``confirmed`` / ``refuted`` / ``undecided`` by the written rule.

    Examples:
        >>> primary_verdict((0.03, 0.4), 0.01), primary_verdict((-0.1, 0.15), 0.3), primary_verdict((-0.1, 0.3), 0.2)
        ('confirmed', 'refuted', 'undecided')
    """
    if bca[0] > 0 and p < ALPHA:
        return "confirmed"
    return "refuted" if bca[1] < REFUTE_BELOW else "undecided"


def secondary_verdict(bca: tuple[float, float], p_holm: float, between: bool = False) -> str:
    """``helps`` (``differs`` between arms) / ``does not help`` / ``undecided`` by the written rule.

    Examples:
        >>> secondary_verdict((0.01, 0.5), 0.02), secondary_verdict((-0.2, 0.2), 0.6), secondary_verdict((0.1, 0.6), 0.2)
        ('helps', 'does not help', 'undecided')
    """
    if bca[0] > 0 and p_holm < ALPHA:
        return "differs" if between else "helps"
    return "does not help" if bca[1] < NO_HELP_BELOW else "undecided"


@dataclass
class Comparison:
    """Arm ``a`` against ``b`` (the floor, or another arm) on AUC over the planned seeds."""

    a: str
    b: str
    seeds: list[int]
    d: np.ndarray
    gap: np.ndarray
    reps: int = REPS

    def __post_init__(self):
        self.g = float(_g(self.d, self.gap))
        self.intervals = intervals(self.d, self.gap, self.reps)
        self.p = integer_sign_flip_p(self.d)
        self.p_holm = float("nan")  # set by analyse() for a secondary
        positive = np.clip(self.d, 0, None)  # the seed that gives the most of the summed gain, and its share
        self.top = int(np.argmax(self.d))
        self.top_positive = float(positive.max() / positive.sum()) if positive.sum() > 0 else float("nan")

    @property
    def primary(self) -> bool:
        return (self.a, self.b) == (PRIMARY_ARM, FLOOR)

    @property
    def verdict(self) -> str:
        if self.primary:
            return primary_verdict(self.intervals["bca"], self.p)
        return secondary_verdict(self.intervals["bca"], self.p_holm, between=self.b != FLOOR)

    def without_top(self) -> Comparison:
        keep = np.arange(self.d.size) != self.top
        out = Comparison(self.a, self.b, [s for s, k in zip(self.seeds, keep) if k], self.d[keep], self.gap[keep],
                         self.reps)
        out.p_holm = self.p_holm  # a reading: the family's adjustment is not redone
        return out


def planned_seeds(plan: Path = PLAN) -> list[int]:
    """Every seed the plan's sweep runs: the integers of its ``hydra.sweeper.params.seeds`` lists."""
    import yaml

    if not plan.is_file():
        raise SystemExit(f"error: no plan at {plan}: pass the committed plan with --plan <conf/experiment/....yaml>")
    params = ((yaml.safe_load(plan.read_text()) or {}).get("hydra") or {}).get("sweeper", {}).get("params", {})
    if "seeds" not in params:
        raise SystemExit(f"error: {plan} names no hydra.sweeper.params.seeds: it is not the confirmatory plan")
    return sorted(int(s) for s in re.findall(r"\d+", str(params["seeds"])))


def scores(runs, seeds: list[int]) -> tuple[dict[str, dict[int, float]], list[str]]:
    """AUC by arm and seed of the planned cells, and what keeps the look from happening: planned runs missing,
    or runs of more than one code version, protocol or backbone."""
    from ssrs_torchrl.analysis.paired import find_blocks, run_scores

    blocks = find_blocks(runs)
    problems = []
    if len(blocks) > 1:
        problems.append("runs of more than one block (code version, protocol, backbone): "
                        + "; ".join(f"code {b.code} protocol {b.protocol} backbone {b.backbone or 'default'}" for b in blocks))
    auc: dict[str, dict[int, float]] = {arm: {} for arm in ARMS}
    for b in blocks[:1]:
        for arm, by_seed in b.arms.items():
            if arm in auc:
                auc[arm] = {s: run_scores(r)["auc"] for s, r in by_seed.items() if s in seeds}
    for arm in ARMS:
        missing = [s for s in seeds if s not in auc[arm]]
        if missing:
            problems.append(f"{arm}: {len(missing)} of {len(seeds)} planned seeds not finished "
                            f"({', '.join(map(str, missing[:8]))}{', ...' if len(missing) > 8 else ''})")
    return auc, problems


def analyse(auc: dict[str, dict[int, float]], seeds: list[int], reps: int = REPS) -> list[Comparison]:
    """The primary comparison, then the secondary family with its Holm-adjusted p."""
    gap = np.array([auc[ORACLE][s] - auc[FLOOR][s] for s in seeds])

    def compare(a: str, b: str) -> Comparison:
        return Comparison(a, b, seeds, np.array([auc[a][s] - auc[b][s] for s in seeds]), gap, reps)

    primary, secondary = compare(PRIMARY_ARM, FLOOR), [compare(a, b) for a, b in SECONDARY]
    for c, p in zip(secondary, holm(c.p for c in secondary)):
        c.p_holm = p
    return [primary, *secondary]


def table(comparisons: list[Comparison], auc: dict[str, dict[int, float]]) -> str:
    """RESULTS.md's confirmatory table: every comparison with G, its three intervals, exact p, Holm p, verdict,
    and beside it the largest seed's share of Σd and the verdict without that seed."""
    from ssrs_torchrl.analysis.render import fmt
    from ssrs_torchrl.analysis.render import table as _table

    def iv(t):
        return f"[{fmt(t[0])}, {fmt(t[1])}]"

    rows = []
    for c in comparisons:
        rest = c.without_top()
        rows.append([f"{c.a} vs {c.b}" + (" (primary)" if c.primary else ""), str(len(c.seeds)), fmt(c.g),
                     iv(c.intervals["bca"]), iv(c.intervals["percentile"]), iv(c.intervals["t"]), f"{c.p:.3g}",
                     "–" if c.primary else f"{c.p_holm:.3g}", f"**{c.verdict}**",
                     f"{fmt(c.top_positive)} (seed {c.seeds[c.top]})", f"{fmt(rest.g)}: {rest.verdict}"])
    n = len(comparisons[0].seeds)
    means = ", ".join(f"{arm} {fmt(np.mean(list(auc[arm].values())))}" for arm in ARMS)
    head = (f"{n} seeds per cell, one code version. Mean AUC: {means}. Gap (oracle − floor) "
            f"{fmt(comparisons[0].gap.mean())}. The BCa interval decides; percentile and t beside it.")
    header = ["comparison", "pairs", "G (AUC)", "BCa 95%", "percentile 95%", "t 95%", "p (exact, one-sided)",
              "Holm p", "verdict", "top seed's share of Σd⁺", "without that seed: G, verdict"]
    return head + "\n\n" + _table(header, rows)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="The confirmatory experiment's one look (docs/confirmatory.md).")
    parser.add_argument("roots", nargs="+", help="directories holding the confirmatory runs")
    parser.add_argument("--plan", type=Path, default=PLAN, help=f"the committed plan (default {PLAN.name})")
    parser.add_argument("--reps", type=int, default=REPS, help=f"bootstrap resamples (the plan's: {REPS})")
    args = parser.parse_args(argv)
    from ssrs_torchrl.analysis.stats import load_runs

    seeds = planned_seeds(args.plan)
    auc, problems = scores(load_runs(*args.roots), seeds)
    if problems:
        print("No look yet (the plan reads the results once, when every planned run has finished):")
        print("\n".join(f"- {p}" for p in problems))
        raise SystemExit(1)
    print(table(analyse(auc, seeds, args.reps), auc))


if __name__ == "__main__":
    main()
