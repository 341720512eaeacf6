"""Paired statistics of the oracle test bed and its verdict rule, fixed before the runs (DESIGN.md §5.1).

    python -m ssrs_torchrl.analysis.paired results/testbed_pointmaze_medium_v2 [multirun/testbed_pointmaze_medium ...]

prints the paired table of every block (task, code version, protocol) under the given directories and what the rule
asks for next: the seeds a cell still lacks, and the command that takes its undecided cells to 10 seeds.

The test bed pairs its runs by seed: at one seed every arm plays the same evaluation episodes (``provenance.py``'s
protocol) from the same agent draws. So an arm is judged by its per-seed differences from the floor at the same
seed, d_i = S_arm,i − S_floor,i, and its gain recovered G = mean(d) / mean(S_oracle − S_floor) over the seeds that
all three have. Intervals are percentile bootstraps over seeds, resampling the pairs (arm, floor and oracle of one
seed together); p-values are exact one-sided sign-flip (permutation) tests of mean(d), over all 2^n sign vectors.

The verdict rule, as written before the runs (README, ``conf/experiment/testbed_pointmaze_medium.yaml``):

* primary score: **AUC**, the mean success over all of a run's evaluations (the least window-sensitive);
  final-10 and final-3 are reported beside it and decide nothing;
* **helps**: the 95 % interval of G on AUC lies above 0 *and* the one-sided sign-flip p (arm > floor) < 0.05;
* **does not help**: the interval's upper end lies below 0.25 (it cannot recover a quarter of the dense twin's gain);
  **hurts** where, besides, it lies below 0 and the one-sided p (arm < floor) < 0.05;
* **undecided** otherwise: at :data:`MIN_PAIRS` pairs such a cell goes on to :data:`MAX_PAIRS`, where its verdict is
  final. ``her_ssrs`` is also judged against ``her`` the same way, on ΔG = mean(her_ssrs − her) / mean gap.

Read as written, the rule looks twice and only twice: at the first :data:`MIN_PAIRS` seeds (a verdict reached there
stands, whatever seeds a cell later gets, e.g. when it is the reference of another cell that goes on), and for a
cell undecided there at its first :data:`MAX_PAIRS`. Between the two it stays undecided: reading a verdict at
7 seeds and stopping there would be optional stopping, which the 5 % level does not allow for.

At 5 pairs the smallest one-sided sign-flip p is 1/32 = 0.031 (every difference positive); a two-sided test could
not go below 0.0625, which is why the rule is one-sided, in the direction each verdict claims.
"""
from __future__ import annotations

import argparse
import itertools
from dataclasses import dataclass, field

import numpy as np

from ssrs_torchrl.analysis.render import fmt
from ssrs_torchrl.analysis.render import table as _table

#: pairs per cell before a verdict, and the most an undecided cell goes on to
MIN_PAIRS, MAX_PAIRS = 5, 10
#: the rule's lines: G's interval above HELPS_ABOVE (with p < ALPHA) helps; below NO_HELP_BELOW does not help
HELPS_ABOVE, NO_HELP_BELOW, ALPHA = 0.0, 0.25, 0.05
SCORES = ("auc", "final10", "final3")
RULE = (f"primary score AUC (mean success over all evaluations); **helps** if G's 95 % interval lies above {HELPS_ABOVE:g} "
        f"and the one-sided sign-flip p (arm > ref) < {ALPHA:g}; **does not help** if the interval lies below "
        f"{NO_HELP_BELOW:g} (**hurts** if also below 0 with p (arm < ref) < {ALPHA:g}); **undecided** otherwise, "
        f"which sends a cell from {MIN_PAIRS} to {MAX_PAIRS} seeds, where its verdict is final. The rule reads each cell "
        f"at its first {MIN_PAIRS} seeds, and an undecided one again at its first {MAX_PAIRS}, never in between. "
        "Final-10 and final-3 decide nothing. A reference seed is never replaced.")
PRIMARY = "auc"


def sign_flip_p(d, alternative: str = "greater") -> float:
    """Exact one-sided sign-flip p-value of mean(d): the share of the 2^n sign vectors whose mean is at least as
    extreme as the observed one (``greater``: as large; ``less``: as small). Zeros flip to themselves.

    Examples:
        >>> sign_flip_p([0.1, 0.3, 0.2, 0.4, 0.5])  # all five positive: only the observed signs reach it
        0.03125
        >>> sign_flip_p([0.1, -0.3, 0.2])  # mean 0: 5 of the 8 sign vectors reach it
        0.625
        >>> sign_flip_p([0.1, 0.3, 0.2, 0.4, 0.5], "less")
        1.0
    """
    d = np.asarray(d, dtype=float)
    if d.size == 0 or d.size > 20:
        raise ValueError(f"an exact sign-flip test needs 1 to 20 pairs, not {d.size}")
    signs = np.array(list(itertools.product((1.0, -1.0), repeat=d.size)))
    means, observed = (signs * d).mean(1), d.mean()
    tol = 1e-12 * max(1.0, np.abs(d).max())
    hits = means >= observed - tol if alternative == "greater" else means <= observed + tol
    return float(hits.mean())


def paired_bootstrap(diff, gap, reps: int = 10_000, seed: int = 0, size: float = 0.95):
    """Percentile intervals of mean(diff) and of G = mean(diff) / mean(gap), resampling seeds (pairs) jointly.

    Returns ``(mean_diff, lo, hi), (g, lo, hi)``; G is NaN where the resampled mean gap is 0.

    Examples:
        >>> (d, lo, hi), (g, glo, ghi) = paired_bootstrap([0.1, 0.1, 0.1], [0.5, 0.5, 0.5], reps=200)
        >>> round(d, 3), round(lo, 3), round(hi, 3), round(g, 3), round(glo, 3)
        (0.1, 0.1, 0.1, 0.2, 0.2)
    """
    diff, gap = np.asarray(diff, dtype=float), np.asarray(gap, dtype=float)
    idx = np.random.default_rng(seed).integers(0, diff.size, size=(reps, diff.size))
    d_means, gap_means = diff[idx].mean(1), gap[idx].mean(1)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.where(np.abs(gap_means) > 1e-12, d_means / gap_means, np.nan)
    q = [(1 - size) / 2 * 100, (1 + size) / 2 * 100]
    point_gap = gap.mean()
    point_g = diff.mean() / point_gap if abs(point_gap) > 1e-12 else float("nan")
    g_lo, g_hi = np.nanpercentile(g, q) if np.isfinite(g).any() else (np.nan, np.nan)
    d_lo, d_hi = np.percentile(d_means, q)
    return (float(diff.mean()), float(d_lo), float(d_hi)), (float(point_g), float(g_lo), float(g_hi))


def verdict(g_lo: float, g_hi: float, p_greater: float, p_less: float, pairs: int) -> str:
    """The rule above: ``helps``, ``hurts``, ``does not help``, ``undecided: go on to 10 seeds`` (below
    :data:`MAX_PAIRS` pairs), ``undecided`` (at :data:`MAX_PAIRS`), or ``too few seeds`` (below :data:`MIN_PAIRS`).

    Examples:
        >>> verdict(0.05, 0.6, 0.03, 0.98, 5)
        'helps'
        >>> verdict(-0.4, 0.2, 0.6, 0.4, 5)
        'does not help'
        >>> verdict(-0.1, 0.5, 0.2, 0.8, 5)
        'undecided: go on to 10 seeds'
        >>> verdict(0.1, 0.9, 0.01, 0.99, 3)
        'too few seeds (3 of 5)'
    """
    if pairs < MIN_PAIRS:
        return f"too few seeds ({pairs} of {MIN_PAIRS})"
    if g_lo > HELPS_ABOVE and p_greater < ALPHA:
        return "helps"
    if g_hi < NO_HELP_BELOW:
        return "hurts" if g_hi < 0 and p_less < ALPHA else "does not help"
    return "undecided" if pairs >= MAX_PAIRS else f"undecided: go on to {MAX_PAIRS} seeds"


@dataclass
class PairedResult:
    """One arm against a reference (the floor, or ``her`` for ``her_ssrs``), on one score."""

    seeds: list[int]
    arm_mean: float
    diff: tuple[float, float, float]  # mean paired difference, 95 % interval
    g: tuple[float, float, float]  # G (or ΔG), 95 % interval
    p_greater: float
    p_less: float
    #: the same comparison on the first MIN_PAIRS (and MAX_PAIRS) seeds, where it has more: what the rule judges
    stages: dict = field(default_factory=dict)

    @property
    def verdict(self) -> str:
        """The rule's verdict, read only where the rule reads it: on the first :data:`MIN_PAIRS` seeds, and for a
        cell undecided there on its first :data:`MAX_PAIRS`; in between the cell is still undecided (no peeking)."""
        n = len(self.seeds)
        if MIN_PAIRS not in self.stages:  # MIN_PAIRS seeds or fewer
            return verdict(self.g[1], self.g[2], self.p_greater, self.p_less, n)
        early = self.stages[MIN_PAIRS].verdict
        if not early.startswith("undecided"):
            return f"{early} (at {MIN_PAIRS} pairs; later seeds decide nothing)"
        if n < MAX_PAIRS:
            return f"undecided at {MIN_PAIRS} pairs: {n} of {MAX_PAIRS} seeds so far"
        return self.stages.get(MAX_PAIRS, self).verdict_at_max

    @property
    def verdict_at_max(self) -> str:
        return verdict(self.g[1], self.g[2], self.p_greater, self.p_less, MAX_PAIRS)

    @property
    def goes_on(self) -> bool:
        """Whether the rule sends this cell on to more seeds (undecided at MIN_PAIRS, below MAX_PAIRS)."""
        return self.verdict.startswith("undecided") and MIN_PAIRS <= len(self.seeds) < MAX_PAIRS


def compare(arm: dict[int, float], reference: dict[int, float], floor: dict[int, float], oracle: dict[int, float],
            reps: int = 10_000, staged: bool = True) -> PairedResult | None:
    """``arm`` against ``reference`` on the seeds all four have (scores by seed); G's gap is oracle − floor at
    each of those seeds. ``None`` where no seed is shared."""
    seeds = sorted(set(arm) & set(reference) & set(floor) & set(oracle))
    if not seeds:
        return None
    d = np.array([arm[s] - reference[s] for s in seeds])
    gap = np.array([oracle[s] - floor[s] for s in seeds])
    diff, g = paired_bootstrap(d, gap, reps=reps)
    result = PairedResult(seeds, float(np.mean([arm[s] for s in seeds])), diff, g,
                          sign_flip_p(d, "greater"), sign_flip_p(d, "less"))
    for k in (MIN_PAIRS, MAX_PAIRS) if staged else ():
        if len(seeds) > k:  # the rule judges the first k seeds: the lowest, as the grid runs them
            first = {s: arm[s] for s in seeds[:k]}
            result.stages[k] = compare(first, reference, floor, oracle, reps, staged=False)
    return result


# ----------------------------------------------------------------------------------- the test bed's table

SUCCESS = "eval/success_rate"
PROBE_RHO = ("ssrs/probe_rank_corr", "ssrs/probe_rank_corr_maze")


def arm_name(run) -> str:
    """The test bed's name of a run's arm (``conf/arm/``), read off its config."""
    shaping = run.shaping
    if shaping == "none":
        return "oracle" if run.get("env.sparse_twin") else "floor"
    if shaping == "ssrs":
        supervised = float(run.get("shaping.beta", 0.5)) == 0.0 and not run.get("shaping.monotonicity", True)
        name = "supervised" if supervised else "ssrs"
        if run.get("shaping.target_shaped_fraction") is not None:
            return f"{name}_target_{float(run.get('shaping.target_shaped_fraction')):g}"
        return name
    if shaping == "placebo":
        return f"placebo_{float(run.get('shaping.fraction')):g}"
    if shaping == "ssrs_potential":
        return f"ssrs_potential (scale {float(run.get('shaping.potential_scale', 1.0)):g})"
    return shaping


def run_scores(run) -> dict[str, float]:
    """AUC (mean success over every evaluation), final-10 and final-3 of one run."""
    values = run.history(SUCCESS)[1]
    return {"auc": float(values.mean()), "final10": float(values[-10:].mean()), "final3": float(values[-3:].mean())}


def probe_rho(run, last: int = 10) -> tuple[float, float]:
    """The run's probe-set ρ (dense twin, maze path), each averaged over its last ``last`` evaluations."""
    out = []
    for key in PROBE_RHO:
        values = run.history(key)[1][-last:]
        out.append(float(values.mean()) if values.size else float("nan"))
    return tuple(out)


@dataclass
class Block:
    """The runs of one test bed at one code version and evaluation protocol: floor, oracle and arms by seed."""

    env: str
    algo: str
    budget: int
    code: str
    protocol: str
    arms: dict  # arm name -> {seed: run}
    backbone: str = ""  # the backbone's hidden sizes (``64x64``): a narrower backbone is another test bed


def find_blocks(runs) -> list[Block]:
    """Every (sparse task, algo, budget, code, protocol) with recorded provenance and both references."""
    from ssrs_torchrl.analysis.stats import provenance_items
    from ssrs_torchrl.train.provenance import UNRECORDED

    blocks: dict[tuple, dict] = {}
    for r in runs:
        prov = provenance_items(r.summary)
        if UNRECORDED in prov.values() or not r.history(SUCCESS)[1].size:
            continue
        task = r.get("env.sparse_twin") or r.env
        hidden = r.get("algo.hidden_sizes")
        key = (task, r.algo, r.budget, prov["code"], prov["protocol"], "x".join(map(str, hidden)) if hidden else "")
        blocks.setdefault(key, {}).setdefault(arm_name(r), {})[r.seed] = r
    return [Block(*key[:5], arms, backbone=key[5]) for key, arms in sorted(blocks.items())
            if {"floor", "oracle"} <= set(arms)]


def _cell(t: tuple) -> str:
    return f"{fmt(t[0])} [{fmt(t[1])}, {fmt(t[2])}]"


def block_comparisons(block: Block, reps: int = 10_000) -> list[tuple[str, str, dict[str, PairedResult]]]:
    """Every comparison the rule makes in ``block``: each arm against the floor, and ``her_ssrs`` also against
    ``her``, as ``(arm, reference, {score: PairedResult})``; comparisons without a shared seed are left out."""
    scores = {arm: {s: run_scores(r) for s, r in by_seed.items()} for arm, by_seed in block.arms.items()}

    def of(arm: str, kind: str) -> dict[int, float]:
        return {s: v[kind] for s, v in scores.get(arm, {}).items()}

    pairs = [(arm, "floor") for arm in sorted(block.arms) if arm not in ("floor", "oracle")]
    if {"her", "her_ssrs"} <= set(block.arms):
        pairs.append(("her_ssrs", "her"))
    out = []
    for arm, ref in pairs:
        results = {kind: compare(of(arm, kind), of(ref, kind), of("floor", kind), of("oracle", kind), reps)
                   for kind in SCORES}
        if results[PRIMARY] is not None:
            out.append((arm, ref, results))
    return out


def block_table(block: Block, comparisons: list) -> str:
    """The block's paired table: each arm against the floor (``her_ssrs`` also against ``her``), the verdict by
    the rule above, final-10 and final-3 beside it, and the probe-set ρ. ``comparisons``:
    :func:`block_comparisons` of the block (one bootstrap per cell, shared with :func:`next_steps`)."""

    rows = []
    for arm, ref, results in comparisons:
        primary = results[PRIMARY]
        rho = np.array([probe_rho(block.arms[arm][s]) for s in primary.seeds])
        rho_cell = "–" if np.isnan(rho).all() else f"{fmt(np.nanmean(rho[:, 0]))} / {fmt(np.nanmean(rho[:, 1]))}"
        rows.append([arm if ref == "floor" else f"{arm} vs her", str(len(primary.seeds)), fmt(primary.arm_mean),
                     _cell(primary.diff), _cell(primary.g), f"{primary.p_greater:.3g}",
                     _cell(results["final10"].g), _cell(results["final3"].g), rho_cell, f"**{primary.verdict}**"])
    header = ["arm", "pairs", "AUC (mean)", "Δ AUC vs ref [95% CI]", "G AUC [95% CI]", "p (arm > ref)",
              "G final-10 [95% CI]", "G final-3 [95% CI]", "probe ρ dense / maze", "verdict (AUC, the rule)"]
    refs = {name: np.array([run_scores(r)["auc"] for r in block.arms[name].values()]) for name in ("floor", "oracle")}
    probe = next((r.summary["probe"] for by_seed in block.arms.values() for r in by_seed.values() if "probe" in r.summary), None)
    algo = f"{block.algo} {block.backbone.replace('x', '×')}" if block.backbone else block.algo
    lines = [f"**{block.env}, {algo}, {block.budget:,} env steps; code `{block.code}`, evaluation protocol "
             f"`{block.protocol}`.** Floor (plain, sparse) AUC {fmt(refs['floor'].mean())} over {refs['floor'].size} seeds, "
             f"oracle (plain, dense twin) {fmt(refs['oracle'].mean())} over {refs['oracle'].size}; G's gap is their "
             "difference at each seed. *ref* is the floor (the her row: `her`, ΔG = G(her_ssrs) − G(her))."]
    if probe:
        lines.append(f"Probe set: {probe['transitions']} transitions (seed {probe['seed']}), {fmt(probe['at_goal_share'])} "
                     f"of them at the goal; the sparse indicator's own ρ there is {fmt(probe['sparse_rank_corr'])} "
                     f"(dense twin) / {fmt(probe['sparse_rank_corr_maze'])} (maze path): a learned reward adds "
                     f"ranking information only above it; the supervised arm's ρ is the estimator SSRS is measured against.")
    return "\n".join(lines) + "\n\n" + (_table(header, rows) if rows else "_No arm has a pair yet._")


def paired_section(blocks: list[Block], reps: int = 10_000) -> str:
    """Every block's table (``blocks`` from :func:`find_blocks`), or a line saying none has both references at
    recorded provenance yet."""
    if not blocks:
        return ("_No test-bed runs with a recorded code version and evaluation protocol have both references (floor "
                "and oracle) yet._")
    return "\n\n".join(block_table(b, block_comparisons(b, reps)) for b in blocks)


def arm_option(arm: str) -> str:
    """The ``+arm=`` option (``conf/arm/``) that runs the arm :func:`arm_name` calls ``arm``."""
    return {"floor": "plain"}.get(arm, arm.split(" (", 1)[0])


def next_steps(block: Block, comparisons: list) -> list[str]:
    """What the rule asks of this block next: the seeds each cell lacks below :data:`MIN_PAIRS`, and for the cells
    it leaves undecided at :data:`MIN_PAIRS` or more pairs (but fewer than :data:`MAX_PAIRS`), the sweep that takes
    them, with the floor and the oracle (and the reference arm of an undecided arm-vs-arm comparison), to
    :data:`MAX_PAIRS` seeds. ``comparisons`` as in :func:`block_table`."""
    lines, undecided = [], []
    floor = block.arms["floor"]
    for arm in sorted(block.arms):
        seeds = sorted(block.arms[arm])
        if len(seeds) < MIN_PAIRS:
            lines.append(f"{arm}: {len(seeds)} of {MIN_PAIRS} seeds ({', '.join(map(str, seeds))})")
    for arm, ref, results in comparisons:
        if results[PRIMARY].goes_on:
            # the reference goes too (her for her_ssrs vs her); the floor's "plain" is in the command already
            undecided += [o for o in (arm_option(arm), arm_option(ref)) if o != "plain" and o not in undecided]
    if undecided:
        experiment = started_from(next(iter(floor.values())))
        seeds = ",".join(map(str, range(MIN_PAIRS, MAX_PAIRS)))
        lines.append(f"undecided at {MIN_PAIRS} pairs, to go on to {MAX_PAIRS} seeds ({', '.join(undecided)}), from a "
                     f"checkout of code {block.code}:\n  python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 "
                     f"+experiment={experiment} hydra.sweep.dir=multirun/{experiment}_seeds{MIN_PAIRS}-{MAX_PAIRS - 1} "
                     f"seed={seeds} +arm=plain,oracle,{','.join(undecided)}")
    return lines


def started_from(run) -> str:
    """The ``+experiment=`` preset a run was started from (its ``config_history.yaml``; read as data, safely)."""
    import yaml

    path = run.path / "config_history.yaml"
    history = yaml.safe_load(path.read_text()) if path.is_file() else None
    overrides = (history or [{}])[0].get("overrides", []) if isinstance(history, list) else []
    return next((o.split("=", 1)[1] for o in overrides if str(o).startswith("+experiment=")), f"testbed_{run.env}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="The test bed's paired table, verdicts and next runs.")
    parser.add_argument("roots", nargs="+", help="directories holding finished runs (a sweep directory, results/...)")
    parser.add_argument("--reps", type=int, default=10_000, help="bootstrap replications (default 10000)")
    args = parser.parse_args(argv)
    from ssrs_torchrl.analysis.stats import load_runs

    blocks = find_blocks(load_runs(*args.roots))
    if not blocks:
        raise SystemExit(f"error: no floor and oracle runs at a recorded code version under {', '.join(args.roots)}")
    for block in blocks:
        comparisons = block_comparisons(block, args.reps)  # one bootstrap per cell, for the table and the next steps
        print(block_table(block, comparisons), "", "Next, by the rule:", sep="\n")
        steps = next_steps(block, comparisons)
        print("\n".join(f"- {line}" for line in steps) or "- nothing: every cell has its verdict")
        print()


if __name__ == "__main__":
    main()
