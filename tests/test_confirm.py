"""The confirmatory analysis (docs/confirmatory.md): its exact test, its intervals, Holm, the verdicts and the one look."""
import itertools
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("scipy")
pytest.importorskip("statsmodels")

from test_stats import make_run  # noqa: E402

from ssrs_torchrl.analysis import confirm, paired  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def test_the_integer_sign_flip_test_counts_every_sign_vector():
    rng = np.random.default_rng(0)
    for n in (1, 4, 9, 13):
        d = rng.integers(-20, 30, n) / 300
        d[0] = 0.0  # a zero flips to itself
        d[-1] = d[-2] if n > 2 else d[-1]  # ties
        for alternative in ("greater", "less"):
            # by enumeration: every one of the 2^n sign vectors, its sum against the observed one (in 1/300 steps)
            k = np.rint(d * 300).astype(int)
            sums = [np.dot(s, np.abs(k)) for s in itertools.product((1, -1), repeat=n)]
            hits = [s >= k.sum() if alternative == "greater" else s <= k.sum() for s in sums]
            assert confirm.integer_sign_flip_p(d, alternative=alternative) == pytest.approx(np.mean(hits), abs=1e-15)
            assert confirm.integer_sign_flip_p(d, alternative=alternative) == pytest.approx(
                paired.sign_flip_p(d, alternative), abs=1e-12)
    assert confirm.integer_sign_flip_p(np.full(40, 1 / 300)) == 2.0 ** -40  # beyond what enumeration can do
    with pytest.raises(ValueError, match="multiple of"):
        confirm.integer_sign_flip_p([0.001, 0.2])


def _bca_by_hand(d, gap, reps, rng, size=0.95):
    """Efron's BCa of G = mean(d) / mean(gap), resampling seeds jointly: bias from the share of resamples below
    the estimate, acceleration from the jackknife."""
    from scipy.stats import norm

    g = d.mean() / gap.mean()
    idx = rng.integers(0, d.size, (reps, d.size))
    boots = d[idx].mean(1) / gap[idx].mean(1)
    z0 = norm.ppf((boots < g).mean())
    jack = np.array([np.delete(d, i).mean() / np.delete(gap, i).mean() for i in range(d.size)])
    u = jack.mean() - jack
    a = (u ** 3).sum() / (6 * ((u ** 2).sum()) ** 1.5)
    z = norm.ppf([(1 - size) / 2, (1 + size) / 2])
    q = norm.cdf(z0 + (z0 + z) / (1 - a * (z0 + z)))
    return np.quantile(boots, q)


def test_the_intervals_match_hand_computations_and_resample_a_seed_whole():
    rng = np.random.default_rng(3)
    gap = rng.uniform(0.1, 0.5, 24)
    d = 0.3 * gap + rng.normal(0, 0.03, 24)  # d rises with the gap: resampling them apart would widen G's interval
    iv = confirm.intervals(d, gap, reps=40_000)
    assert iv["bca"] == pytest.approx(tuple(_bca_by_hand(d, gap, 40_000, np.random.default_rng(9))), abs=0.01)
    half = 2.068658 * d.std(ddof=1) / np.sqrt(24)  # t(0.975, 23)
    assert iv["t"] == pytest.approx(((d.mean() - half) / gap.mean(), (d.mean() + half) / gap.mean()))
    lo, hi = iv["bca"]
    assert lo < d.mean() / gap.mean() < hi and hi - lo < 0.12
    _, (_, p_lo, p_hi) = paired.paired_bootstrap(d, gap, reps=40_000)
    assert iv["percentile"] == pytest.approx((p_lo, p_hi), abs=0.01)


def test_holm_and_the_verdicts_follow_the_written_rule():
    assert confirm.holm([0.004, 0.03, 0.02, 0.5]) == pytest.approx([0.016, 0.06, 0.06, 0.5])
    assert confirm.primary_verdict((0.01, 0.5), 0.049) == "confirmed"
    assert confirm.primary_verdict((0.01, 0.5), 0.05) == "undecided"  # p must be below α
    assert confirm.primary_verdict((-0.01, 0.219), 0.06) == "refuted"
    assert confirm.primary_verdict((-0.01, 0.23), 0.06) == "undecided"
    assert confirm.secondary_verdict((0.01, 0.5), 0.02, between=True) == "differs"
    assert confirm.secondary_verdict((-0.3, 0.24), 0.9) == "does not help"


def _confirm_runs(root, seeds, arm_success, code="abc1234"):
    """A confirmatory grid of fake runs: 30 evaluations each, the success rates ``arm_success(arm, seed)``."""
    configs = {"floor": ("none", {}, {}), "oracle": ("none", {}, {"sparse_twin": "pointmaze_medium"}),
               "ssrs_target_0.02": ("ssrs", {"target_shaped_fraction": 0.02}, {}),
               "ssrs": ("ssrs", {}, {}),
               "supervised_target_0.02": ("ssrs", {"beta": 0.0, "monotonicity": False, "target_shaped_fraction": 0.02}, {}),
               "placebo_0.02": ("placebo", {"fraction": 0.02}, {}),
               "ssrs_target_0.005": ("ssrs", {"target_shaped_fraction": 0.005}, {}),
               "ssrs_target_0.05": ("ssrs", {"target_shaped_fraction": 0.05}, {})}
    for arm, (shaping, shaping_cfg, env_cfg) in configs.items():
        for seed in seeds:
            env = "pointmaze_medium_dense" if arm == "oracle" else "pointmaze_medium"
            run = make_run(root, f"{arm}-{seed}", env=env, algo="ddpg", shaping=shaping, seed=seed,
                           returns=(0.0,) * 30, success=arm_success(arm, seed), shaping_cfg=shaping_cfg,
                           every=10_000, top_cfg={"env": {"name": env, **env_cfg}, "algo": {"name": "ddpg",
                                                                                            "hidden_sizes": [64, 64]}})
            summary = json.loads((run / "summary.json").read_text())
            summary.update(code=code, eval_protocol={"id": "fresh-paired-v2"})
            (run / "summary.json").write_text(json.dumps(summary))


def test_one_look_only_when_every_planned_run_has_finished(tmp_path, capsys):
    plan = tmp_path / "plan.yaml"
    plan.write_text("hydra:\n  sweeper:\n    params:\n      seeds: '[1000,1001,1002,1003],[1004,1005,1006,1007]'\n")
    seeds = confirm.planned_seeds(plan)
    assert seeds == list(range(1000, 1008))
    rng = np.random.default_rng(0)
    base = {s: rng.integers(0, 4) / 10 for s in seeds}

    def success(arm, seed):  # floor low, oracle +0.3, the primary +0.1 at every seed, the others at the floor
        lift = {"floor": 0.0, "oracle": 0.3, "ssrs_target_0.02": 0.1, "ssrs_target_0.05": 0.1}.get(arm, 0.0)
        return [min(1.0, base[seed] + lift + (i % 3 == 0) * 0.1) for i in range(30)]

    _confirm_runs(tmp_path / "runs", seeds[:-1], success)
    with pytest.raises(SystemExit) as stop:
        confirm.main([str(tmp_path / "runs"), "--plan", str(plan), "--reps", "2000"])
    assert stop.value.code == 1
    out = capsys.readouterr().out
    assert "No look yet" in out and "floor: 1 of 8 planned seeds not finished (1007)" in out and "G (AUC)" not in out
    _confirm_runs(tmp_path / "runs", seeds[-1:], success)
    confirm.main([str(tmp_path / "runs"), "--plan", str(plan), "--reps", "2000"])
    out = capsys.readouterr().out
    primary = next(line for line in out.splitlines() if "(primary)" in line)
    # d = 0.1 at all 8 seeds against a gap of 0.3: G = 1/3 with every interval at it, p = 2^-8
    point = " | ".join(["[0.333, 0.333]"] * 3)
    assert primary.startswith(f"| ssrs_target_0.02 vs floor (primary) | 8 | 0.333 | {point} |")
    assert "| 0.00391 | – | **confirmed** |" in primary
    rows = {line.split(" | ")[0][2:]: line for line in out.splitlines() if " vs " in line}
    assert "**does not help**" in rows["ssrs vs floor"]  # d = 0 everywhere: G = 0 [0, 0]
    # Holm over the 8 secondaries: 0.0039 × 8 for the one arm at +0.1 (and the two between-arm rows at +0.1)
    assert "| 0.00391 | 0.0312 | **helps** |" in rows["ssrs_target_0.05 vs floor"]
    assert "| 0.00391 | 0.0312 | **differs** |" in rows["ssrs_target_0.02 vs ssrs"]


def test_runs_of_two_code_versions_are_no_look(tmp_path, capsys):
    plan = tmp_path / "plan.yaml"
    plan.write_text("hydra:\n  sweeper:\n    params:\n      seeds: '[1000,1001]'\n")
    _confirm_runs(tmp_path / "a", [1000], lambda arm, seed: [0.1] * 30)
    _confirm_runs(tmp_path / "b", [1001], lambda arm, seed: [0.1] * 30, code="def5678")
    with pytest.raises(SystemExit):
        confirm.main([str(tmp_path / "a"), str(tmp_path / "b"), "--plan", str(plan), "--reps", "200"])
    assert "more than one block" in capsys.readouterr().out


# ---- the committed plan ---------------------------------------------------------------------------------------

#: the calibration that measured each candidate backbone's floor-oracle gap (docs/confirmatory.md's rule): the
#: populations of 8 at 64² and 128² (seeds 200-207), the v2 grid's single runs at 256² (seeds 0-9)
CALIBRATIONS = {64: ["calibrate_population_pointmaze_medium"], 128: ["calibrate_population_pointmaze_medium_128"],
                256: ["testbed_pointmaze_medium_v2", "testbed_pointmaze_medium_v2_seeds5-9"]}


def calibrated_gap(width: int) -> tuple[float, int]:
    """The mean over seeds of AUC(oracle) − AUC(floor) at ``width``², from the committed runs, and the seeds."""
    from ssrs_torchrl.analysis.stats import load_runs

    runs = [r for d in CALIBRATIONS[width] for r in load_runs(ROOT / "results" / d)]
    auc = {(paired.arm_name(r), r.seed): paired.run_scores(r)["auc"] for r in runs}
    seeds = sorted({s for arm, s in auc if arm == "floor"} & {s for arm, s in auc if arm == "oracle"})
    return float(np.mean([auc["oracle", s] - auc["floor", s] for s in seeds])), len(seeds)


def test_the_committed_plan_sweeps_fresh_seeds_in_populations_of_eight_at_the_rules_n():
    """conf/experiment/confirm_pointmaze_medium.yaml: the backbone the calibration chose by the pre-fixed rule
    (the first of 64², 128² whose gap is >= 0.2 at >= 5 seeds, else 256²), seeds 1000 onwards as Hydra's sweeper
    splits them (lists of 8, one population each), n = planned_n(that backbone's committed gap), every arm at it."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from omegaconf import OmegaConf
    from test_config import make_cfg

    plan = OmegaConf.load(confirm.PLAN)
    width = plan.algo.hidden_sizes[0]
    assert list(plan.algo.hidden_sizes) == [width, width]
    passing = [w for w, (g, n) in {w: calibrated_gap(w) for w in (64, 128)}.items() if g >= 0.2 and n >= 5]
    assert width == (passing[0] if passing else 256)
    gap, n_seeds = calibrated_gap(width)
    sweep = OverridesParser.create().parse_overrides([f"seeds={plan.hydra.sweeper.params.seeds}"])[0]
    populations = list(sweep.sweep_iterator())
    assert all(len(p) == 8 for p in populations)
    seeds = [s for p in populations for s in p]
    assert seeds == confirm.planned_seeds() == list(range(1000, 1000 + len(seeds)))
    assert len(seeds) == confirm.planned_n(gap) and f"gap {gap:.3f}" in confirm.PLAN.read_text()
    for arm in ("plain", "oracle", *confirm.ARMS[2:]):
        cfg = make_cfg("+experiment=confirm_pointmaze_medium", f"+arm={arm}")
        assert list(cfg.algo.hidden_sizes) == [width, width] and cfg.total_frames == 300_000
        assert cfg.eval_episodes == 10 and cfg.eval_every == 10_000
        assert cfg.env.name == ("pointmaze_medium_dense" if arm == "oracle" else "pointmaze_medium")
