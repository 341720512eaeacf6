"""Statistics over run directories: final-k scores, mean/IQM with stratified-bootstrap CIs, probability of
improvement, performance profiles, Atari human-normalised scores, and one merged long-format file.

    python -m ssrs_torchrl.analysis.stats results/ [--k 3] [--reps 2000] [--merged results.csv [--all-metrics]]

prints one row per group of runs (env, algo, shaping, variant, budget) and optionally writes every run's
evaluations (and, with ``--all-metrics``, every logged scalar) as ``env,algo,shaping,variant,budget,seed,
env_steps,metric,value,run`` rows that pandas (``pd.read_csv``), rliable or marl-eval can read.

Scores. Each run gives two numbers per evaluation metric: ``best`` (the best evaluation so far at the
end, the paper's "best score") and ``final-k`` (the mean of its last ``k`` evaluations, fewer where the
run has fewer; Agarwal et al. 2021 recommend final rather than best scores). Across seeds we report
the *mean/IQM* (:func:`center`): the plain mean below ``MIN_IQM_RUNS`` = 5 runs, where a 25 % trim would drop a
quarter of 4 seeds on either side and call the mean of 2 values an "IQM", and from 5 runs on the interquartile
mean (rliable's ``aggregate_iqm``), with a 95 % percentile stratified-bootstrap interval (rliable's
``StratifiedBootstrap``; it resamples with NumPy's global generator, which each call seeds and then restores,
so every regeneration prints the same numbers).

Groups. Runs are grouped by env, algo, shaping, variant and budget (``total_frames``). Runs of one
env/algo/shaping that differ in some config key (besides the seed and the bookkeeping keys in
``IGNORED_KEYS``) are told apart by a ``variant`` label of those keys, e.g. ``β=0.3`` or ``aug=cutout``.
An Atari run's ALE semantics (``env.sticky_actions`` and ``env.frame_skip``: v5's 0.25 and 4, v4's 0 and 2–4)
are one key, ``env.ale``, in every Atari run's label as soon as two runs differ in it, so that runs of
different semantics never share a group, on a game or in the Atari aggregate, unnamed. The code version and
evaluation protocol a ``summary.json`` names are compared like config keys (runs of two versions never pool) and
named where runs of one env (on Atari, of any game) differ in them.
The budget is not part of the label: a preset sets its schedule (``SCHEDULE_KEYS``: evaluation interval,
warm-up, buffer size, ...) with its budget, so a schedule key joins the label only where it differs between
runs of the same budget. A key absent from some runs' ``config.yaml`` (an older run, before the key
existed) is read as "same as the others" when every run that has it agrees.

Needs the ``analysis`` extra (``pip install -e ".[analysis]"``: rliable, ``pandas<3``).
"""
from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
from collections import defaultdict
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ssrs_torchrl.analysis.render import fmt, mean_std  # noqa: F401 (the names these tables used before render.py)
from ssrs_torchrl.schema import ale_label, ale_semantics

# Random-agent and professional-human scores on Atari-57 (undiscounted returns, no-op starts), as (random, human),
# from DeepMind's DQN Zoo `dqn_zoo/atari_data.py`: the table DQN Zoo, rliable (Agarwal et al. 2021) and most later
# work normalise with. The Nature DQN paper (Mnih et al. 2015) prints other human scores for some of these games;
# do not mix the two tables. Keyed by our `env.name`.
ATARI_REFERENCE_SOURCE = "DeepMind dqn_zoo atari_data.py (Atari-57 random / human), as used by rliable"
ATARI_REFERENCE_SCORES: dict[str, tuple[float, float]] = {
    "venture": (0.0, 1187.5),
    "montezuma": (0.0, 4753.3),
    "kangaroo": (52.0, 3035.0),
    "seaquest": (68.4, 42054.7),
    "hero": (1027.0, 30826.4),
}

# Config keys that never make two runs different experiments (the seed is the replicate, the rest is bookkeeping).
IGNORED_KEYS = ("seed", "resume", "device", "threads", "progress", "logger", "checkpoint", "hydra", "augment")
# Keys a preset sets together with its budget. Between runs of different budgets they differ by design (the budget
# column tells those runs apart), so they are a variant only where they differ between runs of the same budget.
SCHEDULE_KEYS = frozenset({
    "total_frames", "init_random_frames", "frames_per_batch", "utd", "batch_size", "buffer_size", "eval_every",
    "eval_episodes", "env.eval_max_steps", "algo.eps_steps", "shaping.update_every", "shaping.relabel_every",
    "shaping.labelled_capacity"})
SHORT_NAMES = {"shaping.beta": "β", "shaping.threshold": "λ", "shaping.monotonicity": "L_QV", "shaping.p_u": "p_u",
               "shaping.target_shaped_fraction": "φ*"}
# Values a key had before it existed, for runs whose config.yaml predates it (by shaping name).
KNOWN_DEFAULTS = {"ssrs": {"shaping.base_weight": 1.0, "shaping.target_shaped_fraction": None, "shaping.controller_rate": 0.05}}
#: the variant key of an Atari run's ALE semantics (env.sticky_actions and env.frame_skip, see comparable_config)
ALE_KEY = "env.ale"
DEFAULT_K = 3
DEFAULT_REPS = 2000
#: below this many scores :func:`center` is the plain mean, from it on the IQM
MIN_IQM_RUNS = 5
#: what a table's header calls :func:`center`, and what it is, for the tables' notes
CENTER = "mean/IQM"
CENTER_RULE = f"the mean below {MIN_IQM_RUNS} seeds, the interquartile mean (25 %-trimmed) from {MIN_IQM_RUNS} on"


def _require_rliable():
    try:
        from rliable import library, metrics
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError('ssrs_torchrl.analysis.stats needs rliable: pip install -e ".[analysis]"') from e
    return library, metrics


# ---------------------------------------------------------------------------------------------- runs


@dataclass
class Run:
    """One finished run directory: its ``summary.json``, its resolved ``config.yaml`` and its variant label."""

    path: Path
    summary: dict
    config: dict
    variant_items: dict[str, str] = field(default_factory=dict)

    env = property(lambda self: self.summary["env"])
    algo = property(lambda self: self.summary["algo"])
    shaping = property(lambda self: self.summary["shaping"])
    seed = property(lambda self: int(self.summary["seed"]))
    env_steps = property(lambda self: int(self.summary.get("env_steps", 0)))

    @property
    def variant(self) -> str:
        return variant_label(self.variant_items)

    @property
    def budget(self) -> int:
        """The env steps the run was configured for (``total_frames``; the steps it ran where a config lacks it)."""
        return int(float(self.config.get("total_frames") or self.env_steps))

    @property
    def group(self) -> tuple[str, str, str, str, int]:
        return self.env, self.algo, self.shaping, self.variant, self.budget

    def get(self, dotted: str, default=None):
        """A config value by dotted key, ``default`` where an older run's config lacks it."""
        node: Any = self.config
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                return default
            node = node[part]
        return node

    def history(self, metric: str) -> tuple[np.ndarray, np.ndarray]:
        """Evaluation steps and values of ``metric`` (e.g. ``eval/return``) from ``summary.json``'s history."""
        rows = [(h["env_steps"], h[metric]) for h in self.summary.get("eval_history", []) if metric in h]
        steps, values = zip(*rows) if rows else ((), ())
        return np.asarray(steps, dtype=np.int64), np.asarray(values, dtype=float)

    def scalars(self, metric: str) -> tuple[np.ndarray, np.ndarray]:
        """Steps and values of a logged scalar (e.g. ``ssrs/n_labelled``) from its CSV; empty where never logged."""
        path = self.path / "metrics" / "scalars" / f"{metric}.csv"
        rows = [r for r in csv.reader(path.open(newline="")) if len(r) >= 2] if path.is_file() else []
        return (np.array([int(float(r[0])) for r in rows], dtype=np.int64),
                np.array([float(r[1]) for r in rows], dtype=float))


def load_runs(*roots: str | Path) -> list[Run]:
    """Every directory under ``roots`` holding a ``summary.json`` (unfinished runs have none), variants labelled."""
    runs = []
    for root in roots:
        for path in sorted(Path(root).rglob("summary.json")):
            summary = json.loads(path.read_text())
            cfg_path = path.parent / "config.yaml"
            runs.append(Run(path.parent, summary, _load_yaml(cfg_path) if cfg_path.is_file() else {}))
    label_variants(runs)
    return runs


def unfinished_runs(*roots: str | Path) -> list[Path]:
    """Run directories (a ``config.yaml``, no ``summary.json``): running, pre-empted or crashed."""
    return [p.parent for root in roots for p in sorted(Path(root).rglob("config.yaml"))
            if ".hydra" not in p.parts and not (p.parent / "summary.json").is_file()]


def _load_yaml(path: Path) -> dict:
    from omegaconf import OmegaConf

    return OmegaConf.to_container(OmegaConf.load(path), resolve=False)


def augment_label(cfg: dict) -> str:
    """The ``augment=`` option a config came from, read off its strong view (``entropy``, ``cutout``, ...)."""
    strong = (cfg.get("augment") or {}).get("strong") or {}
    name = str(strong.get("name", "?"))
    return f"{name}_{strong['mode']}" if strong.get("mode") else name


def _flat(cfg: dict, prefix: str = "") -> dict[str, str]:
    out = {}
    for k, v in cfg.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat(v, f"{key}."))
        else:
            out[key] = _text(v)
    return out


def _text(v) -> str:
    """A config value as the label prints it; 1 and 1.0 read the same."""
    if isinstance(v, bool) or v is None:
        return json.dumps(v)
    if isinstance(v, (int, float)):
        return format(float(v), ".12g")
    return v if isinstance(v, str) else json.dumps(v)


def comparable_config(cfg: dict) -> dict[str, str]:
    """The flattened config without the ``IGNORED_KEYS`` and the builders' ``_registry_`` entries, with the
    augmentation as one ``augment`` key and the ``KNOWN_DEFAULTS`` filled in where an older run's config lacks
    them."""
    flat = {k: v for k, v in _flat(cfg).items()
            if k.split(".")[0] not in IGNORED_KEYS and "_registry_" not in k.split(".")}
    if "augment" in cfg:
        flat["augment"] = augment_label(cfg)
    semantics = ale_semantics(cfg.get("env"))
    if semantics is not None:  # an Atari env's sticky actions and frame skip, as one key: "v5 (sticky 0.25, skip 4)"
        flat.pop("env.sticky_actions", None), flat.pop("env.frame_skip", None)
        flat[ALE_KEY] = ale_label(semantics)
    for k, v in KNOWN_DEFAULTS.get((cfg.get("shaping") or {}).get("name"), {}).items():
        flat.setdefault(k, _text(v))
    return flat


PROVENANCE_KEYS = ("code", "protocol")


def provenance_items(summary: dict) -> dict[str, str]:
    """The code version and evaluation protocol a run's ``summary.json`` names (``unrecorded`` in older runs)."""
    from ssrs_torchrl.train.provenance import UNRECORDED

    return {"code": summary.get("code", UNRECORDED),
            "protocol": (summary.get("eval_protocol") or {}).get("id", UNRECORDED)}


def _differs(flats: list[dict[str, str]], key: str) -> bool:
    return len({f[key] for f in flats if key in f}) > 1


def _provenance_domain(env: str) -> str:
    """Where runs' code versions and protocols must read alike: every Atari game (the aggregate matches a method's
    label across games), or one env alone (no other table pools runs across envs)."""
    return "atari" if env in ATARI_REFERENCE_SCORES else env


def label_variants(runs: list[Run]) -> None:
    """Set each run's ``variant_items``: the config keys that differ between runs of one env/algo/shaping
    (a ``SCHEDULE_KEYS`` key only where it differs between runs of the same budget).

    The config keys found for a shaping label all its runs, on every env, so that one variant reads the same on
    every game. The code version and evaluation protocol (``provenance_items``) are compared over a whole
    ``_provenance_domain`` (every shaping, algo and game in it): where any two of its runs differ, every run there
    names its own, so runs of two versions never pool (not in a cell, not in an aggregate over games) and a cell
    of one version compared with a reference of another says so on both sides. Other domains are left alone: a
    task rerun at a tagged version does not print ``code=unrecorded`` on every other env's rows. A run lacking a
    key takes the value every other run of its group has (``–`` if they disagree).
    """
    groups = defaultdict(list)
    for r in runs:
        groups[(r.env, r.algo, r.shaping)].append((r, {**comparable_config(r.config), **provenance_items(r.summary)}))
    varying = defaultdict(set)  # config keys, by shaping
    by_domain = defaultdict(list)  # every run of one domain, over its games, algos and shapings
    for (env, _, _), members in groups.items():
        by_domain[_provenance_domain(env)] += [f for _, f in members]
    # two versions anywhere in a domain: every cell there names its own, even one of a single version
    provenance = {domain: {k for k in PROVENANCE_KEYS if _differs(flats, k)} for domain, flats in by_domain.items()}
    for (_env, _, shaping), members in groups.items():
        flats = [f for _, f in members]
        by_budget = defaultdict(list)
        for r, f in members:
            by_budget[r.budget].append(f)
        for k in {k for f in flats for k in f} - set(PROVENANCE_KEYS):
            if k in SCHEDULE_KEYS:
                if any(_differs(same_budget, k) for same_budget in by_budget.values()):
                    varying[shaping].add(k)
            elif _differs(flats, k):
                varying[shaping].add(k)
    if _differs([f for members in groups.values() for _, f in members], ALE_KEY):  # never pool v5 and v4 unnamed:
        for (_, _, shaping) in groups:  # where any two runs differ in it, every Atari run's label names its semantics
            varying[shaping].add(ALE_KEY)
    for (env, _, shaping), members in groups.items():
        keys = varying[shaping] | provenance[_provenance_domain(env)]
        for r, f in members:
            items = {}
            for k in sorted(keys):
                present = {g[k] for _, g in members if k in g}
                if present:  # a key no run of this group has stays out of its label
                    items[k] = f[k] if k in f else present.pop() if len(present) == 1 else "–"
            r.variant_items = items


# Variants with a name of their own (conf/variant/): where a label holds all of one's values, it is named, so the
# reader sees the arm, not only its keys ("supervised (β=0, NST)").
NAMED_VARIANTS = {"supervised": {"shaping.beta": 0.0, "shaping.monotonicity": False}}


def _same_value(label_value: str, value) -> bool:
    if isinstance(value, bool):
        return label_value == str(value).lower()
    try:
        return float(label_value) == float(value)
    except ValueError:
        return False


def variant_label(items: dict[str, str], without: str | None = None) -> str:
    items = {k: v for k, v in items.items() if k != without}
    for name, values in NAMED_VARIANTS.items():
        if all(k in items and _same_value(items[k], v) for k, v in values.items()):
            named = {k: items[k] for k in values}
            rest = {k: v for k, v in items.items() if k not in values}
            return ", ".join(p for p in (f"{name} ({_plain_label(named)})", _plain_label(rest)) if p)
    return _plain_label(items)


def _plain_label(items: dict[str, str]) -> str:
    parts = []
    for k, v in items.items():
        if k == "shaping.monotonicity":
            parts.append({"true": "ST", "false": "NST"}.get(v, f"L_QV={v}"))
        elif k == "augment":
            parts.append(f"aug={v}")
        elif k == ALE_KEY:
            parts.append(f"ALE {v}")
        else:
            name = SHORT_NAMES.get(k, k.removeprefix("shaping."))
            parts.append(f"{name}={v}")
    return ", ".join(parts)


def group_runs(runs: list[Run]) -> dict[tuple, list[Run]]:
    """Runs by (env, algo, shaping, variant, budget), sorted by env, algo, shaping, budget and variant, each group's
    runs by seed."""
    groups = defaultdict(list)
    for r in runs:
        groups[r.group].append(r)
    return {k: sorted(groups[k], key=lambda r: (r.seed, str(r.path))) for k in sorted(groups, key=lambda k: (*k[:3], k[4], k[3]))}


def primary_metric(runs: list[Run]) -> str:
    """The success rate where every run's evaluations report one (Fetch), else the return (Atari)."""
    ok = runs and all("eval/success_rate" in h for r in runs for h in r.summary.get("eval_history", []))
    return "eval/success_rate" if ok else "eval/return"


# -------------------------------------------------------------------------------------------- scores


def final_k_score(run: Run, metric: str = "eval/return", k: int = DEFAULT_K) -> float:
    """Mean of the run's last ``k`` evaluations of ``metric`` (all of them where it has fewer)."""
    _, values = run.history(metric)
    return float(values[-k:].mean()) if values.size else float("nan")


def best_score(run: Run, metric: str = "eval/return") -> float:
    """The best evaluation of ``metric`` over the run (the paper's "best score")."""
    _, values = run.history(metric)
    return float(values.max()) if values.size else float("nan")


def human_normalized(env: str, score):
    """(score − random) / (human − random) with ``ATARI_REFERENCE_SCORES``; ``KeyError`` for a non-Atari env."""
    random_score, human_score = ATARI_REFERENCE_SCORES[env]
    return (np.asarray(score, dtype=float) - random_score) / (human_score - random_score)


def iqm(scores) -> float:
    """Interquartile mean over all entries: rliable's ``aggregate_iqm`` (scipy's 25 % ``trim_mean``)."""
    return float(_iqm(np.asarray(scores, dtype=float)))


def _iqm(scores: np.ndarray, axis_last: bool = False):
    """``scipy.stats.trim_mean(x, 0.25, axis=None)`` (what rliable's ``aggregate_iqm`` calls) by sorting, ~50× faster
    inside the bootstrap; with ``axis_last`` one IQM per index of the last axis."""
    x = scores.reshape(-1, scores.shape[-1]) if axis_last else scores.reshape(-1)
    n = x.shape[0]
    cut = int(0.25 * n)
    return np.sort(x, axis=0)[cut:n - cut].mean(axis=0)


def center(scores) -> float:
    """The mean/IQM over all entries: the mean below ``MIN_IQM_RUNS`` entries, the IQM from there on."""
    return float(_center(np.asarray(scores, dtype=float)))


def _center(scores: np.ndarray, axis_last: bool = False):
    """:func:`center` on an array (with ``axis_last``, one value per index of the last axis, over the runs of the
    first). A bootstrap resample keeps its sample's size, so a group's resamples and its point share one rule."""
    x = scores.reshape(-1, scores.shape[-1]) if axis_last else scores.reshape(-1)
    return _iqm(x, axis_last) if x.shape[0] >= MIN_IQM_RUNS else x.mean(axis=0)


def _probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """rliable's ``probability_of_improvement`` (Mann–Whitney U / (n_x·n_y) per task, averaged over tasks) by
    counting pairs: P(x > y) + ½ P(x = y). scipy's test is ~100× slower inside the bootstrap."""
    diff = x[:, None, :] - y[None, :, :]  # runs_x × runs_y × tasks
    return float(((diff > 0) + 0.5 * (diff == 0)).mean(axis=(0, 1)).mean())


def _score_distribution(scores: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """rliable's ``score_distributions(scores, taus)`` (the share of all entries above each τ) in one comparison."""
    return (scores.reshape(-1, 1) > taus.reshape(1, -1)).mean(axis=0)


class _bootstrap:
    """An rliable bootstrap whose ``conf_int`` runs under ``np.random.seed(seed)``: rliable draws its resampling
    indices from NumPy's global generator (``np.random.choice``) and ignores arch's ``seed`` / ``random_state``.
    The caller's global state is restored afterwards."""

    def __init__(self, bs, seed: int):
        self.bs, self.seed = bs, seed

    def conf_int(self, *args, **kwargs):
        state = np.random.get_state()
        np.random.seed(self.seed)
        try:
            return self.bs.conf_int(*args, **kwargs)
        finally:
            np.random.set_state(state)


def _matrix(scores) -> np.ndarray:
    """Scores as rliable's (runs × tasks) matrix; a 1-D array is one task."""
    x = np.asarray(scores, dtype=float)
    return x.reshape(-1, 1) if x.ndim == 1 else x


def interval_estimate(scores, func=None, reps: int = DEFAULT_REPS, seed: int = 0, size: float = 0.95):
    """Point estimate and 95 % stratified-bootstrap percentile CI of ``func`` (default: :func:`center`) on
    (runs × tasks) scores.

    Returns ``(point, lower, upper)`` as floats (or arrays where ``func`` returns several values).
    """
    library, _ = _require_rliable()
    x = _matrix(scores)
    func = func or (lambda s: np.array([_center(s)]))
    point = func(x)
    lo, hi = _bootstrap(library.StratifiedBootstrap(x), seed).conf_int(
        func, reps=reps, size=size, method="percentile")
    return (float(point[0]), float(lo[0]), float(hi[0])) if len(point) == 1 else (point, lo, hi)


def probability_of_improvement(scores_x, scores_y, reps: int = DEFAULT_REPS, seed: int = 0, size: float = 0.95):
    """P(X > Y) (rliable: the Mann–Whitney statistic per task, averaged over tasks) with its bootstrap CI."""
    library, _ = _require_rliable()
    x, y = _matrix(scores_x), _matrix(scores_y)

    def func(a, b):
        return np.array([_probability_of_improvement(a, b)])

    point = func(x, y)
    lo, hi = _bootstrap(library.StratifiedIndependentBootstrap(x, y), seed).conf_int(
        func, reps=reps, size=size, method="percentile")
    return float(point[0]), float(lo[0]), float(hi[0])


def rank_test_p(scores_x, scores_y, max_splits: int = 200_000, seed: int = 0) -> float:
    """Two-sided exact permutation p-value of P(X > Y) (the Mann–Whitney statistic, ties counted ½): the share of
    all splits of the pooled scores into groups of these sizes whose P is at least as far from ½ as the observed.
    Where there are more than ``max_splits`` splits, that many seeded random ones. It says what a bootstrap
    interval of P cannot at a few seeds: two groups of 3 that never overlap give P = 1.00 [1.00, 1.00], but a
    complete split of 3 against 3 happens by chance in 2 of the 20 splits, p = 0.1.

    Examples:
        >>> rank_test_p([5.0, 6.0, 7.0], [0.0, 1.0, 2.0])
        0.1
        >>> round(rank_test_p([5.0, 6.0, 7.0, 8.0], [0.0, 1.0, 2.0, 3.0]), 4)  # 2 of the 70 splits
        0.0286
    """
    x, y = np.asarray(scores_x, dtype=float).ravel(), np.asarray(scores_y, dtype=float).ravel()
    n, m = x.size, y.size
    if n == 0 or m == 0:
        raise ValueError("a rank test needs at least one score on each side")
    pooled = np.concatenate([x, y])
    ranks = (pooled[:, None] > pooled[None, :]).sum(1) + ((pooled[:, None] == pooled[None, :]).sum(1) + 1) / 2
    exact = math.comb(n + m, n) <= max_splits
    if exact:
        members = np.array(list(itertools.combinations(range(n + m), n)))
    else:
        members = np.argsort(np.random.default_rng(seed).random((max_splits, n + m)), axis=1)[:, :n]
    p_split = (ranks[members].sum(1) - n * (n + 1) / 2) / (n * m)
    observed = (ranks[:n].sum() - n * (n + 1) / 2) / (n * m)
    hits = int((np.abs(p_split - 0.5) >= abs(observed - 0.5) - 1e-12).sum())
    # sampled splits: the observed one counts too, so p is never 0 (Phipson and Smyth 2010)
    return hits / len(members) if exact else (hits + 1) / (len(members) + 1)


def performance_profile(scores, taus, reps: int = DEFAULT_REPS, seed: int = 0, size: float = 0.95):
    """Fraction of runs scoring above each τ (rliable's score distribution) with pointwise bootstrap CIs."""
    library, _ = _require_rliable()
    x, taus = _matrix(scores), np.asarray(taus, dtype=float)

    def func(s):  # rliable's score_distributions, broadcast over τ instead of np.vectorize's Python loop
        return _score_distribution(s, taus)

    lo, hi = _bootstrap(library.StratifiedBootstrap(x), seed).conf_int(
        func, reps=reps, size=size, method="percentile")
    return func(x), lo, hi


def center_curve(runs: list[Run], metric: str, reps: int = DEFAULT_REPS, seed: int = 0):
    """The mean/IQM over runs of ``metric`` at each evaluation step they all share, with its bootstrap CI band."""
    library, _ = _require_rliable()
    histories = [dict(zip(*map(np.ndarray.tolist, r.history(metric)))) for r in runs]
    steps = sorted(set.intersection(*(set(h) for h in histories))) if histories else []
    if not steps:
        return np.array([]), np.array([]), np.array([]), np.array([])
    x = np.array([[h[s] for s in steps] for h in histories])[:, None, :]  # runs × 1 task × steps

    def func(s):
        return _center(s, axis_last=True)

    lo, hi = _bootstrap(library.StratifiedBootstrap(x), seed).conf_int(
        func, reps=reps, size=0.95, method="percentile")
    return np.array(steps), func(x), lo, hi


@dataclass
class GroupScores:
    """One group's per-run scores on its env's primary metric, in seed order."""

    key: tuple
    runs: list[Run]
    metric: str
    best: np.ndarray
    final: np.ndarray

    @property
    def hns_final(self) -> np.ndarray | None:
        env = self.key[0]
        return human_normalized(env, self.final) if env in ATARI_REFERENCE_SCORES else None


def group_scores(runs: list[Run], k: int = DEFAULT_K, metric: str | None = None) -> dict[tuple, GroupScores]:
    """Best and final-k scores per group, each env on its primary metric (or ``metric``)."""
    by_env = defaultdict(list)
    for r in runs:
        by_env[r.env].append(r)
    env_metric = {env: metric or primary_metric(rs) for env, rs in by_env.items()}
    out = {}
    for key, members in group_runs(runs).items():
        m = env_metric[key[0]]
        out[key] = GroupScores(key, members, m, np.array([best_score(r, m) for r in members]),
                               np.array([final_k_score(r, m, k) for r in members]))
    return out


def atari_groups(scores: dict[tuple, GroupScores]) -> tuple[dict[tuple[str, str], tuple], dict[str, str]]:
    """The group behind each Atari method and game, ``{(method, game): group key}``, and each game's backbone.

    A method is ``shaping`` (+ variant) on each game's backbone (the algo run there at the largest budget, then with
    most runs: a short pilot on another backbone does not displace the full-budget grid; RCP, a policy learner
    rather than a backbone, is its own method), at the largest budget it has on that game.
    """
    atari = {k: g for k, g in scores.items() if k[0] in ATARI_REFERENCE_SCORES}
    reach = defaultdict(lambda: defaultdict(lambda: [0, 0]))  # env -> algo -> [largest budget, runs]
    for (env, algo, _, _, steps), g in atari.items():
        if algo != "rcp":
            reach[env][algo][0] = max(reach[env][algo][0], steps)
            reach[env][algo][1] += len(g.runs)
    backbone = {env: max(algos, key=lambda a: (*algos[a], a)) for env, algos in reach.items()}
    chosen = {}
    for key in atari:
        env, algo, shaping, variant, steps = key
        if algo == "rcp" or algo == backbone.get(env):
            method = "rcp" if algo == "rcp" else shaping
            method = f"{method} ({variant})" if variant else method
            if steps >= chosen.get((method, env), (0,) * 5)[4]:
                chosen[(method, env)] = key
    return chosen, backbone


def atari_methods(scores: dict[tuple, GroupScores]) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, str]]:
    """Final-k human-normalised scores per Atari method and game, ``{method: {game: scores over runs}}``, of the
    groups :func:`atari_groups` picks; and each game's backbone."""
    chosen, backbone = atari_groups(scores)
    per_method = defaultdict(dict)
    for (method, env), key in chosen.items():
        per_method[method][env] = scores[key].hns_final
    return dict(per_method), backbone


def atari_matrices(scores: dict[tuple, GroupScores], games: list[str] | None = None
                   ) -> tuple[dict[str, np.ndarray], list[str], dict[str, str]]:
    """Final-k human-normalised scores as rliable's {method: runs × games} across the Atari games
    (:func:`atari_methods`), for the methods that cover every one of ``games`` (default: every Atari game with
    runs); empty below 2 games.
    A method with unequal seed counts on its games keeps its smallest count on each (lowest seeds first).
    Returns the matrices, the games (columns) and each game's backbone.
    """
    per_method, backbone = atari_methods(scores)
    games = sorted(games if games is not None else {env for v in per_method.values() for env in v})
    per_method = {m: v for m, v in per_method.items() if set(games) <= set(v)}
    if len(games) < 2 or not per_method:
        return {}, games, backbone
    n = {m: min(len(v[g]) for g in games) for m, v in per_method.items()}  # rliable wants runs × games, rectangular
    return {m: np.stack([v[g][: n[m]] for g in games], axis=1) for m, v in per_method.items()}, games, backbone


# -------------------------------------------------------------------------------------- merged file

MERGED_COLUMNS = ("env", "algo", "shaping", "variant", "budget", "seed", "env_steps", "metric", "value", "run")


def merged_rows(runs: list[Run], k: int = DEFAULT_K, all_metrics: bool = False, root: str | Path | None = None):
    """Long-format rows: every evaluation (from the CSVs, or ``summary.json`` where a run logged no CSV), every
    other scalar CSV with ``all_metrics``, and per-run scores ``score/best_<m>``, ``score/final<k>_<m>``
    (``_hns`` on Atari) at the run's last step."""
    for r in runs:
        base = {"env": r.env, "algo": r.algo, "shaping": r.shaping, "variant": r.variant, "budget": r.budget, "seed": r.seed,
                "run": _relative(r.path, root)}
        seen = set()
        scalars = r.path / "metrics" / "scalars"
        for path in sorted(scalars.rglob("*.csv")) if scalars.is_dir() else []:
            metric = path.relative_to(scalars).with_suffix("").as_posix()
            if not (all_metrics or metric.startswith("eval/")):
                continue
            seen.add(metric)
            for step, value in zip(*r.scalars(metric)):
                yield {**base, "env_steps": int(step), "metric": metric, "value": float(value)}
        for h in r.summary.get("eval_history", []):
            for metric, value in h.items():
                if metric != "env_steps" and metric not in seen and isinstance(value, (int, float)):
                    yield {**base, "env_steps": h["env_steps"], "metric": metric, "value": float(value)}
        for m in ("eval/return", "eval/success_rate"):
            if not r.history(m)[1].size:
                continue
            name = m.removeprefix("eval/")
            scores = {f"score/best_{name}": best_score(r, m), f"score/final{k}_{name}": final_k_score(r, m, k)}
            if m == "eval/return" and r.env in ATARI_REFERENCE_SCORES:
                scores.update({f"score/best_{name}_hns": float(human_normalized(r.env, scores[f"score/best_{name}"])),
                               f"score/final{k}_{name}_hns": float(human_normalized(r.env, scores[f"score/final{k}_{name}"]))})
            for metric, value in scores.items():
                yield {**base, "env_steps": r.env_steps, "metric": metric, "value": value}


def _relative(path: Path, root: str | Path | None) -> str:
    try:
        return path.resolve().relative_to(Path(root).resolve()).as_posix() if root else str(path)
    except ValueError:  # not under root
        return str(path)


def write_merged(runs: list[Run], path: str | Path, k: int = DEFAULT_K, all_metrics: bool = False,
                 root: str | Path | None = None) -> int:
    """Write :func:`merged_rows` as CSV with a header (``.csv.gz`` also works with pandas); returns the row count."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = 0
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=MERGED_COLUMNS)
        writer.writeheader()
        for row in merged_rows(runs, k, all_metrics, root):
            writer.writerow(row)
            n += 1
    return n


# ---------------------------------------------------------------------------------------- formatting


def center_ci(values, reps: int = DEFAULT_REPS, seed: int = 0) -> str:
    """``mean/IQM [lower, upper]`` over seeds."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return "–"
    return _center_ci_text(tuple(v.tolist()), reps, seed)


@lru_cache(maxsize=4096)
def _center_ci_text(values: tuple, reps: int, seed: int) -> str:  # one bootstrap per distinct cell
    point, lo, hi = interval_estimate(np.array(values), reps=reps, seed=seed)
    return f"{fmt(point)} [{fmt(lo)}, {fmt(hi)}]"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("roots", nargs="+", help="directories searched recursively for summary.json")
    parser.add_argument("--k", type=int, default=DEFAULT_K, help="final-k: evaluations averaged at the end of each run")
    parser.add_argument("--reps", type=int, default=DEFAULT_REPS, help="bootstrap replications")
    parser.add_argument("--metric", help="eval/return or eval/success_rate (default: success rate where reported)")
    parser.add_argument("--merged", help="write the merged long-format CSV here")
    parser.add_argument("--all-metrics", action="store_true", help="merged file: every scalar CSV, not only eval/*")
    args = parser.parse_args(argv)
    runs = load_runs(*args.roots)
    if not runs:
        raise SystemExit(f"no summary.json under {args.roots}")
    header = ["env", "algo", "shaping", "variant", "budget", "seeds", "metric", "best (mean ± std)",
              f"final-{args.k} {CENTER} [95% CI]", f"final-{args.k} HNS {CENTER} [95% CI]"]
    rows = [header]
    for key, g in group_scores(runs, args.k, args.metric).items():
        hns = g.hns_final
        rows.append([*map(str, key[:3]), key[3] or "–", f"{key[4]:,}", str(len(g.runs)), g.metric, mean_std(g.best),
                     center_ci(g.final, args.reps), center_ci(hns, args.reps) if hns is not None else "–"])
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    print("\n".join(" | ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows))
    if args.merged:
        n = write_merged(runs, args.merged, args.k, args.all_metrics)
        print(f"{n} rows written to {args.merged}")


if __name__ == "__main__":
    main()
