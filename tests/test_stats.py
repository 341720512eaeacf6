"""Statistics and the paper-shaped tables, on fake run directories with known scores."""
import json

import numpy as np
import pytest
import yaml

pytest.importorskip("rliable")

from ssrs_torchrl.analysis import paired, results, stats  # noqa: E402

REPS = 200  # few bootstrap replications: the tests check formulas and plumbing, not coverage


def make_run(root, name, *, env="venture", algo="discrete_sac", shaping="ssrs", seed=0, returns=(0.0, 1.0, 2.0),
             success=None, shaping_cfg=None, augment="entropy", every=1000, csv=True, wall=3600.0, top_cfg=None):
    """A run directory as train.py leaves it: config.yaml, summary.json and metrics/scalars/<group>/<name>.csv."""
    d = root / name
    (d / "metrics" / "scalars" / "eval").mkdir(parents=True)
    strong = {"entropy": {"name": "entropy", "n_chunks": 16}, "cutout": {"name": "cutout", "n_features": None},
              "smooth": {"name": "smooth", "window": 3}}[augment]
    cfg = {"seed": seed, "total_frames": every * len(returns), "env": {"name": env}, "algo": {"name": algo},
           "shaping": {"name": shaping, **({"beta": 0.5, "threshold": 0.8, "p_u": 0.1, "monotonicity": True}
                                          if shaping == "ssrs" else {}), **(shaping_cfg or {})},
           "augment": {"weak": {"name": "gaussian", "sigma": 0.1}, "strong": strong},
           "checkpoint": {"every": 5000}, "resume": None, **(top_cfg or {})}
    (d / "config.yaml").write_text(yaml.safe_dump(cfg))
    hist = []
    for i, ret in enumerate(returns):
        h = {"env_steps": every * (i + 1), "eval/return": float(ret)}
        if success is not None:
            h["eval/success_rate"] = float(success[i])
        hist.append(h)
    if csv:
        (d / "metrics" / "scalars" / "eval" / "return.csv").write_text(
            "".join(f"{h['env_steps']},{h['eval/return']}\n" for h in hist))
        (d / "metrics" / "scalars" / "train").mkdir()
        (d / "metrics" / "scalars" / "train" / "loss_actor.csv").write_text("50,0.5\n100,0.25\n")
    summary = {"env": env, "algo": algo, "shaping": shaping, "seed": seed, "env_steps": every * len(returns),
               "best_eval_return": max(returns), "final_eval_return": returns[-1], "wall_time_s": wall,
               "eval_history": hist}
    (d / "summary.json").write_text(json.dumps(summary))
    return d


def test_iqm_and_ci_match_a_hand_computation():
    x = np.arange(1, 9, dtype=float)
    assert stats.iqm(x) == pytest.approx(4.5)  # 25 % trimmed: mean(3, 4, 5, 6)
    point, lo, hi = stats.interval_estimate(x, reps=REPS)
    assert point == pytest.approx(4.5)
    # percentile bootstrap of the IQM of 8 resampled values lies inside the data's range and brackets the estimate
    assert 1.0 <= lo < point < hi <= 8.0
    assert stats.interval_estimate(x, reps=REPS) == (point, lo, hi)  # seeded: same numbers every time
    # the same bootstrap by hand: resample the 8 runs with replacement (rliable draws from NumPy's global generator,
    # which interval_estimate seeds), IQM of each resample, 2.5 / 97.5 percentiles
    np.random.seed(0)
    boots = [np.sort(x[np.random.choice(8, (8, 1))].ravel())[2:6].mean() for _ in range(REPS)]
    assert (lo, hi) == pytest.approx(tuple(np.percentile(boots, [2.5, 97.5])))
    assert stats.iqm([5.0]) == 5.0 and stats.interval_estimate([5.0], reps=REPS) == (5.0, 5.0, 5.0)
    assert stats.iqm([1.0, 2.0, 6.0]) == pytest.approx(3.0)  # below 4 runs nothing is trimmed


def test_the_center_is_the_mean_below_five_runs_and_the_iqm_from_five():
    four = np.array([0.0, 0.2, 0.4, 1.0])
    assert stats.iqm(four) == pytest.approx(0.3)  # what an "IQM of 4" is: the mean of the middle 2
    assert stats.center(four) == pytest.approx(0.4)  # the mean of all 4
    assert stats.interval_estimate(four, reps=REPS)[0] == pytest.approx(0.4)
    five = np.array([0.0, 0.2, 0.4, 1.0, 1.0])
    assert stats.center(five) == pytest.approx(stats.iqm(five)) == pytest.approx(np.mean([0.2, 0.4, 1.0]))
    # per step of a curve, over the runs (rows): 4 runs are averaged, 8 trimmed
    np.testing.assert_allclose(stats._center(np.stack([four, 2 * four], axis=1), axis_last=True), [0.4, 0.8])
    eight = np.array([0.0, 1, 2, 3, 4, 5, 6, 100])[:, None]  # mean 15.125, IQM mean(2, 3, 4, 5)
    np.testing.assert_allclose(stats._center(eight, axis_last=True), [3.5])
    assert stats._center(np.array([0.0, 1.0, 2.0, 3.0, 4.0, 100.0])) == pytest.approx(2.5)  # IQM: trims 0 and 100


def test_fast_iqm_is_rliables_iqm():
    from rliable import metrics

    rng = np.random.default_rng(1)
    for n in range(1, 12):
        a = rng.normal(size=(n, 2, 5))
        assert stats.iqm(a) == pytest.approx(metrics.aggregate_iqm(a))
        np.testing.assert_allclose(stats._iqm(a, axis_last=True), [metrics.aggregate_iqm(a[..., i]) for i in range(5)])


def test_fast_probability_of_improvement_is_rliables():
    from rliable import metrics

    rng = np.random.default_rng(2)
    for nx, ny in [(1, 1), (3, 2), (5, 5)]:
        x, y = rng.integers(0, 4, size=(nx, 3)).astype(float), rng.integers(0, 4, size=(ny, 3)).astype(float)
        assert stats._probability_of_improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y))
    x = rng.normal(size=(4, 2))
    assert stats._probability_of_improvement(x, x) == pytest.approx(metrics.probability_of_improvement(x, x))


def test_fast_score_distribution_is_rliables():
    from rliable import library

    rng = np.random.default_rng(3)
    for shape in [(1, 1), (5, 1), (4, 3)]:
        x = rng.integers(0, 4, size=shape).astype(float)  # ties with τ on purpose: "above" is strict in both
        taus = np.array([-1.0, 0.0, 1.0, 1.5, 3.0, 4.0])
        np.testing.assert_array_equal(stats._score_distribution(x, taus), library.score_distributions(x, taus))


def test_probability_of_improvement_and_profile():
    hi_scores, lo_scores = np.array([10.0, 11.0, 12.0, 13.0]), np.array([0.0, 1.0, 2.0, 3.0])
    p, lo, hi = stats.probability_of_improvement(hi_scores, lo_scores, reps=REPS)
    assert p == pytest.approx(1.0) and lo == pytest.approx(1.0)
    assert stats.probability_of_improvement(lo_scores, hi_scores, reps=REPS)[0] == pytest.approx(0.0)
    assert stats.probability_of_improvement(lo_scores, lo_scores, reps=REPS)[0] == pytest.approx(0.5)
    # pairs (x, y): (1, 1) a tie, counts ½; (1, 0), (2, 1), (2, 0) wins -> 3.5 / 4
    assert stats.probability_of_improvement([1.0, 2.0], [1.0, 0.0], reps=REPS)[0] == pytest.approx(0.875)
    prof, plo, phi = stats.performance_profile(lo_scores, [-1.0, 1.5, 5.0], reps=REPS)
    np.testing.assert_allclose(prof, [1.0, 0.5, 0.0])
    assert np.all(plo <= prof) and np.all(prof <= phi)


def test_human_normalised_score_formula():
    assert stats.human_normalized("venture", 1187.5) == pytest.approx(1.0)
    assert stats.human_normalized("hero", 1027.0) == pytest.approx(0.0)
    assert stats.human_normalized("seaquest", 476.6) == pytest.approx((476.6 - 68.4) / (42054.7 - 68.4))
    np.testing.assert_allclose(stats.human_normalized("kangaroo", [52.0, 3035.0]), [0.0, 1.0])
    assert set(stats.ATARI_REFERENCE_SCORES) == {"venture", "montezuma", "kangaroo", "seaquest", "hero"}
    with pytest.raises(KeyError):
        stats.human_normalized("fetch_push", 1.0)


def test_final_k_best_and_variants(tmp_path):
    make_run(tmp_path, "a", seed=0, returns=(0, 300, 100, 200, 600))
    make_run(tmp_path, "b", seed=1, returns=(0, 100), shaping_cfg={"beta": 0.3})
    make_run(tmp_path, "c", shaping="none", seed=0, returns=(5, 5))
    runs = {r.path.name: r for r in stats.load_runs(tmp_path)}
    assert stats.final_k_score(runs["a"], k=3) == pytest.approx(300.0)  # mean(100, 200, 600)
    assert stats.final_k_score(runs["a"], k=1) == 600.0
    assert stats.final_k_score(runs["b"], k=3) == pytest.approx(50.0)  # fewer evaluations than k: all of them
    assert stats.best_score(runs["a"]) == 600.0
    # β differs between the two ssrs runs, and so does their budget, which is its own part of the group key
    assert runs["a"].variant == "β=0.5" and runs["b"].variant == "β=0.3"
    assert (runs["a"].budget, runs["b"].budget) == (5000, 2000)
    assert runs["c"].variant == ""  # the none run has no siblings and no label


def test_the_supervised_variant_is_named_in_its_label(tmp_path):
    make_run(tmp_path, "ssrs", seed=0)
    make_run(tmp_path, "sup", seed=0, shaping_cfg={"beta": 0.0, "monotonicity": False})
    make_run(tmp_path, "nst", seed=0, shaping_cfg={"monotonicity": False})  # β = 0.5: an ablation, not supervised
    runs = {r.path.name: r for r in stats.load_runs(tmp_path)}
    assert runs["sup"].variant == "supervised (β=0, NST)"
    assert runs["ssrs"].variant == "β=0.5, ST" and runs["nst"].variant == "β=0.5, NST"
    assert stats.variant_label(runs["sup"].variant_items, without="shaping.beta") == "NST"


def test_a_schedule_key_labels_only_runs_of_one_budget(tmp_path):
    # a short preset (2 evaluations, eval_every 1000) and a long one (4, eval_every 2000): two groups told apart by
    # their budget, eval_every not in the label
    make_run(tmp_path, "short", seed=0, returns=(0, 1), top_cfg={"eval_every": 1000})
    make_run(tmp_path, "long", seed=0, returns=(0, 1, 2, 3), top_cfg={"eval_every": 2000})
    runs = {r.path.name: r for r in stats.load_runs(tmp_path)}
    assert runs["short"].variant == runs["long"].variant == ""
    assert [k[4] for k in stats.group_runs(list(runs.values()))] == [2000, 4000]
    # a run of the long budget that evaluates less often: now eval_every tells runs of one budget apart
    make_run(tmp_path, "long_sparse_eval", seed=1, returns=(0, 1, 2, 3), top_cfg={"eval_every": 4000})
    runs = {r.path.name: r for r in stats.load_runs(tmp_path)}
    assert runs["long"].variant == "eval_every=2000" and runs["long_sparse_eval"].variant == "eval_every=4000"
    assert runs["short"].variant == "eval_every=1000"


def test_an_older_config_without_a_new_key_joins_its_default_group(tmp_path):
    make_run(tmp_path, "old", seed=0)  # before shaping.base_weight existed
    make_run(tmp_path, "new", seed=1, shaping_cfg={"base_weight": 1})
    make_run(tmp_path, "dial", seed=0, shaping_cfg={"base_weight": 0.1})
    runs = {r.path.name: r for r in stats.load_runs(tmp_path)}
    assert runs["old"].variant == runs["new"].variant == "base_weight=1"
    assert runs["dial"].variant == "base_weight=0.1"
    assert len(stats.group_runs(list(runs.values()))) == 2


def test_merged_file_round_trips_with_pandas(tmp_path):
    pd = pytest.importorskip("pandas")
    make_run(tmp_path / "runs", "a", seed=0, returns=(10.0, 20.0, 30.0))
    make_run(tmp_path / "runs", "b", seed=1, returns=(0.0, 40.0), csv=False)  # logger=none: from summary.json
    runs = stats.load_runs(tmp_path / "runs")
    n = stats.write_merged(runs, tmp_path / "merged.csv", k=2, root=tmp_path / "runs")
    df = pd.read_csv(tmp_path / "merged.csv")
    assert len(df) == n and tuple(df.columns) == stats.MERGED_COLUMNS
    a = df[(df.seed == 0) & (df.metric == "eval/return")]
    assert a.env_steps.tolist() == [1000, 2000, 3000] and a.value.tolist() == [10.0, 20.0, 30.0]
    assert df[(df.seed == 1) & (df.metric == "eval/return")].value.tolist() == [0.0, 40.0]
    score = df[df.metric.str.startswith("score/")].set_index(["seed", "metric"]).value
    assert score[(0, "score/final2_return")] == 25.0 and score[(0, "score/best_return")] == 30.0
    assert score[(1, "score/final2_return_hns")] == pytest.approx(20.0 / 1187.5)
    assert set(df.run) == {"a", "b"} and (df.env == "venture").all()
    assert "train/loss_actor" not in set(df.metric)  # only with all_metrics
    stats.write_merged(runs, tmp_path / "all.csv", all_metrics=True)
    assert "train/loss_actor" in set(pd.read_csv(tmp_path / "all.csv").metric)


def _paper_grid(root):
    # Venture: none and ssrs (3 seeds each, ssrs clearly better), an NST run, a cutout run, a β sweep
    for s in range(3):
        make_run(root, f"none{s}", shaping="none", seed=s, returns=(0, 0, 0, 10 * s))
        make_run(root, f"ssrs{s}", seed=s, returns=(0, 100, 200, 300 + 100 * s))
    make_run(root, "nst0", seed=0, returns=(0, 50, 100, 150), shaping_cfg={"monotonicity": False})
    make_run(root, "cut0", seed=0, returns=(0, 50, 100, 120), augment="cutout")
    make_run(root, "beta3", seed=0, returns=(0, 10, 20, 30), shaping_cfg={"beta": 0.3})
    make_run(root, "rcp0", algo="rcp", shaping="none", seed=0, returns=(0, 0, 0, 400))
    (root / "ssrs0" / ".hydra" / "20261214-101500").mkdir(parents=True)  # Hydra's own record: not a run
    (root / "ssrs0" / ".hydra" / "20261214-101500" / "config.yaml").write_text("seed: 0\n")
    # Hero: same two methods, so an Atari aggregate over 2 games exists
    for s in range(2):
        make_run(root, f"hero_none{s}", env="hero", algo="c51", shaping="none", seed=s, returns=(1000, 1500, 2000, 2500))
        make_run(root, f"hero_ssrs{s}", env="hero", algo="c51", seed=s, returns=(1000, 4000, 6000, 8000 + s))
    # FetchPush: scored by success rate
    for s in range(2):
        make_run(root, f"push{s}", env="fetch_push", algo="ddpg", shaping="her", seed=s, returns=(-50, -40, -30),
                 success=(0.0, 0.5, 0.9))


def test_results_md_has_the_expected_rows_and_numbers(tmp_path):
    _paper_grid(tmp_path / "results")
    out = tmp_path / "RESULTS.md"
    text = results.build([str(tmp_path / "results")], out, k=2, reps=REPS)
    assert out.read_text() == text
    lines = text.splitlines()

    def row(*cells):
        return next(line for line in lines if all(f"| {c} |" in line for c in cells))

    main = row("venture", "discrete_sac", "ssrs", "aug=entropy, β=0.5, ST")
    # best: 300, 400, 500 -> 400 ± 100 (ddof 1); final-2 = 250, 300, 350 -> mean/IQM (= mean below 5 seeds) 300
    assert "| 3 | 4,000 | return | 400.0 ± 100.0 | 300.0 [" in main
    assert f"| {300 / 1187.5:.3g} [" in main and "| 1.00 |" in main  # human-normalised mean/IQM; wall time 1 h
    assert "success rate | 0.9 ± 0 | 0.7 [0.7, 0.7]" in row("fetch_push", "ddpg", "her")
    p_row = row("venture", "discrete_sac", "ssrs (aug=entropy, β=0.5, ST)", "discrete_sac/none")
    assert "| 3 vs 3 | 1.00 [" in p_row
    # against RCP (one seed, final-2 = 200): every ssrs seed (250, 300, 350) beats it
    assert "| 3 vs 1 | 1.00 [" in row("venture", "discrete_sac", "ssrs (aug=entropy, β=0.5, ST)", "rcp/none")
    assert "unfinished" not in text
    assert "hero (c51; mode), venture (discrete_sac; mode)" in text and "different protocols" not in text
    st = row("venture", "discrete_sac", "aug=entropy, β=0.5", "NST")
    assert "| 1 | return | 150.0 ± – | 125.0 [125.0, 125.0] | 262.5 ± 47.9 |" in st
    assert "| ST | 3 |" in row("venture", "discrete_sac", "aug=entropy, β=0.5", "ST")
    assert "| 8825 ± 2317 |" in row("hero", "c51", "aug=entropy, β=0.5", "ST")  # our ST next to the paper's, no NST run
    assert "| SSRS-C | 1 | return | 120.0 ± – |" in text and "| SSRS-S | 3 |" in text
    assert "| 0.3 | 1 | return | 30.0 ± – | 25.0 [25.0, 25.0] | 226 |" in text
    assert "| 0.7 | 0 | – | – | – | 236 |" in text  # the paper's β values we have no run for
    assert "No SSRS runs with more than one value of `shaping.threshold`" in text
    assert "over augmentation variants" in text or "over its augmentation variants" in text
    for name in ("venture.png", "hero.png", "fetch_push.png", "atari_human_normalised.png"):
        assert (tmp_path / "figures" / name).stat().st_size > 0
    assert (tmp_path / "results.csv").is_file()


def test_the_papers_numbers_sit_beside_the_row_group_run_as_the_paper_ran_it(tmp_path):
    # Hero three ways: C51 at a small budget (most runs), discrete SAC at the paper's 250k dialled (φ* = 2 %), and
    # discrete SAC at 250k undialled, the paper's protocol: its 8825 ± 2317 belongs beside the last one only.
    root = tmp_path / "results"
    for s in range(3):
        make_run(root, f"c51_{s}", env="hero", algo="c51", seed=s, returns=(1000, 2000, 3000, 4000))
    for s in range(2):
        make_run(root, f"dial{s}", env="hero", seed=s, returns=(0, 500, 700, 900), every=62_500,
                 shaping_cfg={"target_shaped_fraction": 0.02})
    make_run(root, "paper0", env="hero", seed=0, returns=(0, 600, 800, 1000), every=62_500)
    text = results.build([str(root)], tmp_path / "RESULTS.md", k=2, reps=REPS)
    st_nst = text.split("## Monotonicity constraint")[1].split("\n## ")[0]
    (paper_row,) = [line for line in st_nst.splitlines() if "8825 ± 2317" in line]
    assert "| hero | discrete_sac | 250,000 |" in paper_row and "φ*=0.02" not in paper_row
    assert "| 1 | return | 1000 ± – |" in paper_row  # our one undialled 250k run
    assert "| hero | c51 |" not in st_nst and "φ*=0.02" not in st_nst  # neither varies L_QV nor was run as the paper


def test_empty_and_unfinished_inputs(tmp_path, capsys):
    (tmp_path / "results" / "crashed" / "metrics").mkdir(parents=True)
    (tmp_path / "results" / "crashed" / "config.yaml").write_text("seed: 0\n")
    text = results.build([str(tmp_path / "results")], tmp_path / "RESULTS.md", reps=REPS)
    assert "from 0 finished runs" in text and "1 unfinished" in text
    assert "_No finished runs._" in text
    assert "No SSRS runs with more than one value of `shaping.monotonicity`" in text
    assert "Fewer than two Atari games" in text and "no aggregate" in text
    assert "No group has a plain-backbone" in text
    assert stats.load_runs(tmp_path / "nowhere") == []
    assert stats.mean_std([]) == "–" and stats.center_ci([]) == "–"
    with pytest.raises(SystemExit, match="no summary.json"):
        stats.main([str(tmp_path / "results")])


def test_stats_cli_prints_groups_and_writes_the_merged_file(tmp_path, capsys):
    _paper_grid(tmp_path / "runs")
    stats.main([str(tmp_path / "runs"), "--reps", str(REPS), "--merged", str(tmp_path / "m.csv")])
    out = capsys.readouterr().out
    assert "hero" in out and "fetch_push" in out and "rows written" in out
    results.main([str(tmp_path / "runs"), "--out", str(tmp_path / "R.md"), "--reps", str(REPS), "--no-plots"])
    assert (tmp_path / "R.md").is_file() and not (tmp_path / "figures").exists()


def test_atari_aggregate_takes_each_methods_largest_budget_per_game(tmp_path):
    # Venture at a short budget (final 0) and at the long one (final 1187.5, human level); Hero at one budget
    make_run(tmp_path, "v_short", seed=0, returns=(0.0, 0.0))
    make_run(tmp_path, "v_long", seed=0, returns=(0.0, 0.0, 0.0, 1187.5))
    make_run(tmp_path, "h", env="hero", algo="discrete_sac", seed=0, returns=(1027.0, 1027.0))
    for s in range(3):  # a short C51 pilot on Hero with more runs does not displace the longer backbone
        make_run(tmp_path, f"h_c51_{s}", env="hero", algo="c51", seed=s, returns=(30826.4,))
    matrices, games, backbone = stats.atari_matrices(stats.group_scores(stats.load_runs(tmp_path), k=1))
    assert games == ["hero", "venture"] and backbone == {"hero": "discrete_sac", "venture": "discrete_sac"}
    np.testing.assert_allclose(matrices["ssrs"], [[0.0, 1.0]])  # runs × games: Venture from the long budget


def test_a_method_that_misses_an_atari_game_is_aggregated_on_the_games_it_has(tmp_path):
    # none and ssrs on Venture, Hero and Seaquest; a dialled ssrs on Hero and Seaquest only; SORS on Hero alone
    hns = {"venture": (0.0, 1187.5), "hero": (1027.0, 30826.4), "seaquest": (68.4, 42054.7)}  # random, human

    def at(game, fraction):  # the return that is ``fraction`` of the way from random to human
        lo, hi = hns[game]
        return lo + fraction * (hi - lo)

    for game in hns:
        make_run(tmp_path, f"{game}_none", env=game, shaping="none", returns=(at(game, 0.0),))
        make_run(tmp_path, f"{game}_ssrs", env=game, returns=(at(game, 0.5),))
    for game in ("hero", "seaquest"):
        make_run(tmp_path, f"{game}_dial", env=game, returns=(at(game, 1.0),),
                 shaping_cfg={"target_shaped_fraction": 0.02})
    make_run(tmp_path, "hero_sors", env="hero", shaping="sors", returns=(at("hero", 2.0),))
    scores = stats.group_scores(stats.load_runs(tmp_path), k=1)
    text, matrices, games = results.atari_aggregate(scores, reps=REPS)
    assert games == ["hero", "seaquest", "venture"] and set(matrices) == {"none", "ssrs (φ*=null)"}
    main, subset = text.split("`ssrs (φ*=0.02)` has runs on hero, seaquest only; every method on those games:")
    assert "| ssrs (φ*=null) | 1 | 0.5 [0.5, 0.5] |" in main and "φ*=0.02" not in main
    assert "| ssrs (φ*=0.02) | 1 | 1 [1, 1] |" in subset  # beside the methods that have both games too
    assert "| none | 1 | 0 [0, 0] |" in subset and "| ssrs (φ*=null) | 1 | 0.5 [0.5, 0.5] |" in subset
    assert "sors" not in text  # one game: nothing to aggregate
    # no method on all three games: each game set still gets its table
    (tmp_path / "venture_ssrs" / "summary.json").unlink()
    (tmp_path / "venture_none" / "summary.json").unlink()
    make_run(tmp_path, "venture_sors", env="venture", shaping="sors", returns=(at("venture", 1.0),))
    text, matrices, _ = results.atari_aggregate(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    assert not matrices and "No method has runs on every one of these games" in text
    assert "`none`, `ssrs (φ*=0.02)`, `ssrs (φ*=null)` have runs on hero, seaquest only" in text
    assert "`sors` has runs on hero, venture only" in text


def test_shaping_table_reports_what_each_ssrs_group_learned_from_and_shaped(tmp_path):
    def add(run_dir, name, rows):
        path = run_dir / "metrics" / "scalars" / f"{name}.csv"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("".join(f"{s},{v}\n" for s, v in rows))

    for seed, (shaped, recall) in enumerate([((0.01, 0.03), 0.5), ((0.02, 0.04), 0.7)]):
        d = make_run(tmp_path, f"met{seed}", seed=seed)
        add(d, "ssrs/unlabelled_shaped_fraction", zip((1000, 2000), shaped))
        add(d, "ssrs/reward_set_size", [(1000, 2), (2000, 3)])
        add(d, "ssrs/estimator_updates", [(1000, 4), (2000, 10 + seed)])
        summary = json.loads((d / "summary.json").read_text())
        summary["eval_history"][-1].update({"ssrs/heldout_recall": recall, "ssrs/heldout_specificity": 0.9,
                                            "ssrs/lift_d4": 4.0 + seed})
        (d / "summary.json").write_text(json.dumps(summary))
    make_run(tmp_path, "never", seed=0, shaping_cfg={"beta": 0.3})  # never met a reward: no counters logged
    make_run(tmp_path, "plain", shaping="none", seed=0)
    text = results.shaping_table(stats.group_scores(stats.load_runs(tmp_path)))
    rows = [line for line in text.splitlines() if line.startswith("| venture")]
    assert len(rows) == 2  # the SSRS groups only
    # shaped: run means 2 % and 3 % -> 2.5; Z 3; steps (10 + 11) / 2; recall (0.5 + 0.7) / 2; lift √(4 · 5) = 4.47
    assert "| β=0.5 | 3,000 | 2 | – | 3 | 10.5 | 2.5 | 0.6 | 0.9 | 4.47 |" in text
    assert "| β=0.3 | 3,000 | 1 | – | 1 | 0 | – | – | – | – |" in text


def test_a_dialled_group_whose_z_held_only_r0_says_its_dial_never_engaged(tmp_path):
    def dialled(name, seed, met):
        d = make_run(tmp_path, name, seed=seed, shaping_cfg={"target_shaped_fraction": 0.02})
        if met:  # Z grew: the counter is logged
            path = d / "metrics" / "scalars" / "ssrs" / "reward_set_size.csv"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text("1000,2\n")
        return d

    dialled("idle0", 0, False), dialled("idle1", 1, False)
    groups = stats.group_runs(stats.load_runs(tmp_path))
    (runs,) = groups.values()
    assert results.dial_state(runs) == "dial never engaged: Z held only r0"
    dialled("met", 2, True)
    (runs,) = stats.group_runs(stats.load_runs(tmp_path)).values()
    assert results.dial_state(runs) == "dial never engaged in 2 of 3 runs"
    make_run(tmp_path, "undialled", seed=3, shaping_cfg={"beta": 0.3})
    for runs in stats.group_runs(stats.load_runs(tmp_path)).values():
        assert results.dial_state(runs) in ("", "dial never engaged in 2 of 3 runs")
    assert "(dial never engaged in 2 of 3 runs)" in results.main_table(stats.group_scores(stats.load_runs(tmp_path)), 3, 100)


def test_inference_heldout_table_groups_by_budget_and_skips_missing_lifts(tmp_path):
    from ssrs_torchrl.analysis import inference

    for name, n_evals, recall, lift in (("short", 2, 0.5, None), ("long_a", 4, 0.6, 10.0), ("long_b", 4, 0.8, None)):
        d = make_run(tmp_path, name, returns=tuple(range(n_evals)), seed=len(name))
        summary = json.loads((d / "summary.json").read_text())
        summary["eval_history"][-1].update({"ssrs/heldout_recall": recall, "ssrs/heldout_specificity": 1.0,
                                            **({"ssrs/lift_d4": lift} if lift else {"ssrs/lift_d1": float("nan")})})
        (d / "summary.json").write_text(json.dumps(summary))
    rows = {r["budget"]: r for r in inference.heldout_table([tmp_path])}
    assert set(rows) == {2000, 4000} and (rows[2000]["runs"], rows[4000]["runs"]) == (1, 2)
    assert rows[4000]["heldout_recall"] == pytest.approx(0.7) and rows[4000]["lift_d4"] == 10.0  # of the run with one
    assert np.isnan(rows[4000]["lift_d1"]) and np.isnan(rows[2000]["lift_d4"])


def _testbed(root, arm_success):
    """A sparse task (floor: success 0, 0.1, 0.2 by seed), its dense twin (oracle: 0.9, 1, 1) and an arm."""
    def run(name, env, shaping, seed, final, twin=None):
        curve = (0.0, final / 2, final, final, final)  # five evaluations ending in three at `final`
        return make_run(root, name, env=env, algo="ddpg", shaping=shaping, seed=seed, returns=curve, success=curve,
                        top_cfg={"env": {"name": env, **(twin or {})}})

    for seed, (floor, oracle, arm) in enumerate(zip((0.0, 0.1, 0.2), (0.9, 1.0, 1.0), arm_success)):
        run(f"floor{seed}", "maze", "none", seed, floor, {"dense_twin": "maze_dense"})
        run(f"oracle{seed}", "maze_dense", "none", seed, oracle, {"sparse_twin": "maze"})
        run(f"arm{seed}", "maze", "her", seed, arm, {"dense_twin": "maze_dense"})
    return stats.group_scores(stats.load_runs(root))


def test_the_testbed_calibrates_and_measures_the_gain_recovered(tmp_path):
    from ssrs_torchrl.analysis import oracle

    scores = _testbed(tmp_path, (0.5, 0.6, 0.7))
    (task,) = oracle.find_tasks(scores)
    assert (task.env, task.algo, task.budget) == ("maze", "ddpg", 5000) and task.separates
    assert oracle.first_separated(task) == 4000  # running means of 3 evaluations: oracle 0.967 · 5/6 ≥ 0.8 at the 4th
    assert oracle.auc_score(task.floor.runs[2]) == pytest.approx((0 + 0.1 + 0.2 * 3) / 5)
    # G on final-3: (0.6 − 0.1) / (0.9667 − 0.1) = 0.5769, the means of the 3 seeds
    g, lo, hi = oracle.gain_recovered(scores[("maze", "ddpg", "her", "", 5000)].final, task.floor.final,
                                      task.oracle.final, REPS)
    assert g == pytest.approx(0.5 / (2.9 / 3 - 0.1)) and lo < g < hi
    table = oracle.gain_table([task], scores, 3, REPS)
    assert "| maze | ddpg | 5,000 | her | 3 |" in table and "0.577 [" in table
    assert "separates" in oracle.calibration_table([task], 3, REPS)


def test_a_task_that_does_not_separate_gets_no_gain_row(tmp_path):
    from ssrs_torchrl.analysis import oracle

    scores = _testbed(tmp_path, (0.5, 0.6, 0.7))
    (task,) = oracle.find_tasks(scores)
    task.floor.final[:] = 0.9  # the plain sparse run already succeeds: nothing for a shaping to recover
    assert not task.separates
    assert "does not separate" in oracle.calibration_table([task], 3, REPS)
    assert oracle.gain_table([task], scores, 3, REPS).startswith("_No task separates")


def test_a_borderline_task_is_used_and_marked(tmp_path):
    from ssrs_torchrl.analysis import oracle

    scores = _testbed(tmp_path, (0.5, 0.6, 0.7))
    (task,) = oracle.find_tasks(scores)
    task.floor.final[:] = [0.3, 0.35, 0.4]  # above the 0.3 line, but well below the oracle's 0.9-1.0 interval
    assert not task.separates and task.verdict(REPS) == "borderline"
    assert "borderline: misses 0.8 / 0.3" in oracle.calibration_table([task], 3, REPS)
    table = oracle.gain_table([task], scores, 3, REPS)
    assert "| maze (borderline) | ddpg | 5,000 | her | 3 |" in table
    assert f"{(0.6 - 0.35) / (2.9 / 3 - 0.35):.3g} [" in table  # G against the floor that is
    task.floor.final[:] = [0.3, 0.9, 1.0]  # overlapping intervals: still no gain row
    assert task.verdict(REPS) == "no" and oracle.gain_table([task], scores, 3, REPS).startswith("_No task separates")


def test_an_oracle_that_cannot_reach_the_line_rules_the_task_out_before_its_seeds_are_in(tmp_path):
    """The calibration runs the oracle first: one oracle seed at 0.1 cannot make a 3-seed IQM of 0.8 (best case
    (0.1 + 1 + 1) / 3 = 0.7), so the task does not separate, with or without its floor."""
    from ssrs_torchrl.analysis import oracle

    scores = _testbed(tmp_path, (0.5, 0.6, 0.7))
    floorless = {k: g for k, g in scores.items() if k[0] != "maze"}  # only the oracle has run
    (task,) = oracle.find_tasks(floorless)
    assert task.env == "maze" and task.floor is None and task.verdict(REPS) == "few_seeds"  # 0.967: could still
    task.oracle.runs, task.oracle.final = task.oracle.runs[:1], task.oracle.final[:1] * 0 + 0.1
    assert task.oracle_best_case == pytest.approx(0.7) and task.verdict(REPS) == "unreachable"
    table = oracle.calibration_table([task], 3, REPS)
    assert "| maze | ddpg | 5,000 | 0 / 1 | – (not run) |" in table and "stays below 0.8" in table
    task.oracle.final[:] = 0.5  # best case (0.5 + 2) / 3 = 0.83: the missing seeds decide
    assert task.verdict(REPS) == "few_seeds"
    assert oracle.gain_table([task], floorless, 3, REPS).startswith("_No task separates")


def test_a_task_with_one_seed_per_reference_is_not_judged(tmp_path):
    """One seed's interval is a point: floor 0.93 against oracle 1.0 would read as "disjoint", so borderline."""
    from ssrs_torchrl.analysis import oracle

    scores = _testbed(tmp_path, (0.5, 0.6, 0.7))
    (task,) = oracle.find_tasks(scores)
    task.floor.runs, task.oracle.runs = task.floor.runs[:1], task.oracle.runs[:1]
    task.floor.final, task.oracle.final = task.floor.final[:1] * 0 + 0.933, task.oracle.final[:1] * 0 + 1.0
    assert task.verdict(REPS) == "few_seeds"
    assert "not judged: fewer than 3 seeds" in oracle.calibration_table([task], 3, REPS)
    assert oracle.gain_table([task], scores, 3, REPS).startswith("_No task separates")



def test_the_atari_aggregate_names_each_games_evaluation_protocol_and_flags_a_mix(tmp_path):
    grid = {"eval_exploration": "random"}  # discrete SAC samples; C51 is greedy whatever the key says
    for shaping in ("none", "ssrs"):
        make_run(tmp_path, f"hero_{shaping}", env="hero", shaping=shaping, returns=(1027.0,),
                 top_cfg={**grid, "env": {"name": "hero", "eval_max_steps": 27000}})
        make_run(tmp_path, f"seaquest_{shaping}", env="seaquest", algo="c51", shaping=shaping, returns=(68.4,),
                 top_cfg={**grid, "env": {"name": "seaquest", "eval_max_steps": 27000}})
    text, matrices, _ = results.atari_aggregate(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    assert set(matrices) == {"none", "ssrs"}
    assert "hero (discrete_sac; sampled, ≤ 27,000 steps), seaquest (c51; mode, ≤ 27,000 steps)" in text
    assert "evaluated under different protocols" in text and "hero's methods" not in text
    # a Venture pair from before the key (argmax, the preset's cap) beside a Hero pair that sampled under ALE's cap
    for shaping in ("none", "ssrs"):
        (tmp_path / f"seaquest_{shaping}" / "summary.json").unlink()
        make_run(tmp_path, f"venture_{shaping}", shaping=shaping, returns=(0.0,),
                 top_cfg={"env": {"name": "venture", "eval_max_steps": 4500}})
    text, _, _ = results.atari_aggregate(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    assert "venture (discrete_sac; mode, ≤ 4,500 steps)" in text and "different protocols" in text
    # the same protocol on every game: no flag; a game whose methods differ: flagged by name
    (tmp_path / "hero_ssrs" / "summary.json").unlink()
    (tmp_path / "hero_none" / "summary.json").unlink()
    make_run(tmp_path, "hero_plain", env="hero", shaping="none", returns=(1027.0,),
             top_cfg={"env": {"name": "hero", "eval_max_steps": 4500}})
    make_run(tmp_path, "hero_ssrs2", env="hero", returns=(1027.0,),
             top_cfg={"env": {"name": "hero", "eval_max_steps": 4500}})
    text, _, _ = results.atari_aggregate(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    assert "different protocols" not in text
    make_run(tmp_path, "hero_sors", env="hero", shaping="sors", returns=(1027.0,), top_cfg=grid)
    text, _, _ = results.atari_aggregate(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    assert "different protocols" not in text  # SORS on one game enters no table: its protocol is not counted
    make_run(tmp_path, "venture_sors", shaping="sors", returns=(0.0,),
             top_cfg={"env": {"name": "venture", "eval_max_steps": 4500}})
    text, _, _ = results.atari_aggregate(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    assert "hero (discrete_sac; mode, ≤ 4,500 steps / sampled)" in text
    assert "**hero's methods were evaluated under different protocols.**" in text and "venture's" not in text


def test_the_improvement_table_says_whether_the_interval_of_p_excludes_a_half(tmp_path):
    def table():
        return results.improvement_table(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)

    make_run(tmp_path, "plain0", shaping="none", seed=0, returns=(0.0,))
    make_run(tmp_path, "ssrs0", seed=0, returns=(5.0,))
    assert "| venture | discrete_sac | ssrs | discrete_sac/none | 1 vs 1 | 1.00 [1.00, 1.00] | 1 | – (fewer " \
           "than 3 seeds a side) |" in table()
    make_run(tmp_path, "plain1", shaping="none", seed=1, returns=(1.0,))
    make_run(tmp_path, "ssrs1", seed=1, returns=(6.0,))  # 2 vs 2, never overlapping: a point interval, no verdict
    assert "| 2 vs 2 | 1.00 [1.00, 1.00] | 0.333 | – (fewer than 3 seeds a side) |" in table()
    make_run(tmp_path, "plain2", shaping="none", seed=2, returns=(2.0,))
    make_run(tmp_path, "ssrs2", seed=2, returns=(7.0,))  # 3 vs 3, SSRS above plain on every seed: every resample
    assert "| 3 vs 3 | 1.00 [1.00, 1.00] | 0.1 | no |" in table()  # gives P = 1, but 2 of the 20 splits do too
    make_run(tmp_path, "plain3", shaping="none", seed=3, returns=(3.0,))
    make_run(tmp_path, "ssrs3", seed=3, returns=(8.0,))  # 4 vs 4: 2 of the 70 splits, p < 0.05
    assert "| 4 vs 4 | 1.00 [1.00, 1.00] | 0.0286 | X better |" in table()
    for seed in range(4):  # interleaved scores: P(X > Y) = 9/16 and its interval spans ½
        (tmp_path / f"ssrs{seed}" / "summary.json").unlink()
        make_run(tmp_path, f"ssrs_b{seed}", seed=seed, returns=(seed + 0.5 - (seed == 3) * 1.0,))
    row = next(line for line in table().splitlines() if "4 vs 4" in line)
    assert row.startswith("| venture | discrete_sac | ssrs | discrete_sac/none | 4 vs 4 | 0.56 [")
    assert row.endswith("| no |")
    for seed in range(4):  # SORS: a row of its own against plain, and SSRS's reference beside plain (the paper's)
        make_run(tmp_path, f"sors{seed}", shaping="sors", seed=seed, returns=(seed + 10.0,))
    rows = table().splitlines()
    assert any(r.startswith("| venture | discrete_sac | sors | discrete_sac/none | 4 vs 4 | 1.00 [") for r in rows)
    row = next(r for r in rows if "| ssrs | discrete_sac/sors |" in r)
    assert "| 4 vs 4 | 0.00 [0.00, 0.00] | 0.0286 | Y better |" in row
    assert not any("| sors | discrete_sac/sors |" in r for r in rows)  # SORS is no reference of itself


def test_a_verdict_across_code_versions_says_so_beside_it(tmp_path):
    for seed in range(4):  # SSRS above plain at every seed, but plain ran at a recorded code version, SSRS before it
        make_run(tmp_path, f"ssrs{seed}", seed=seed, returns=(seed + 10.0,))
        plain = make_run(tmp_path, f"plain{seed}", shaping="none", seed=seed, returns=(float(seed),))
        summary = json.loads((plain / "summary.json").read_text())
        summary.update(code="abc1234", eval_protocol={"id": "fresh-paired-v2"})
        (plain / "summary.json").write_text(json.dumps(summary))
    table = results.improvement_table(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    row = next(line for line in table.splitlines() if line.startswith("| venture | discrete_sac | ssrs ("))
    assert "code=unrecorded" in row and "code=abc1234" in row  # each side's label names its version
    assert row.endswith("| 4 vs 4 | 1.00 [1.00, 1.00] | 0.0286 | X better (across code versions or protocols) |")
    for seed in range(4):  # the same code and protocol on both sides: the plain verdict
        summary = json.loads((tmp_path / f"plain{seed}" / "summary.json").read_text())
        del summary["code"], summary["eval_protocol"]
        (tmp_path / f"plain{seed}" / "summary.json").write_text(json.dumps(summary))
    table = results.improvement_table(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    assert "| venture | discrete_sac | ssrs | discrete_sac/none | 4 vs 4 | 1.00 [1.00, 1.00] | 0.0286 | X better |" \
        in table


def test_the_rank_test_counts_every_split_and_ties_as_half():
    assert stats.rank_test_p([1.0], [0.0]) == 1.0  # 1 vs 1: both splits are as extreme
    assert stats.rank_test_p([2.0, 2.0, 2.0], [2.0, 2.0, 2.0]) == 1.0  # all tied: P = ½ in every split
    # 3 vs 3, one overlap (P = 8/9): splits with |P − ½| ≥ 7/18 are U ∈ {0, 1, 8, 9}, 4 of the 20
    assert stats.rank_test_p([1.5, 4.0, 5.0], [0.0, 1.0, 2.0]) == pytest.approx(0.2)
    assert stats.rank_test_p([0.0, 1.0, 2.0], [1.5, 4.0, 5.0]) == pytest.approx(0.2)  # two-sided: symmetric
    # more splits than max_splits: sampled, close to the exact value
    x, y = np.arange(10.0) + 3.0, np.arange(10.0)
    assert stats.rank_test_p(x, y, max_splits=20_000) == pytest.approx(stats.rank_test_p(x, y), abs=0.01)
    assert stats.rank_test_p(x + 100.0, y, max_splits=1000) == pytest.approx(1 / 1001)  # never 0 when sampled


def test_runs_of_different_ale_semantics_are_never_pooled_and_the_atari_tables_name_them(tmp_path):
    v5 = {"sticky_actions": 0.25, "frame_skip": 4}
    v4 = {"sticky_actions": 0.0, "frame_skip": [2, 5]}

    def atari(name, env, semantics, **kw):
        return make_run(tmp_path, name, env=env, returns=(1027.0, 2000.0), top_cfg={"env": {"name": env, **semantics}}, **kw)

    for shaping in ("none", "ssrs"):
        atari(f"hero_v5_{shaping}", "hero", v5, shaping=shaping)
        atari(f"seaquest_v5_{shaping}", "seaquest", v5, shaping=shaping, algo="c51")
    scores = stats.group_scores(stats.load_runs(tmp_path), k=1)
    assert {key[3] for key in scores} == {""}  # one semantics: nothing to tell apart, the labels stay as they were
    text, matrices, _ = results.atari_aggregate(scores, reps=REPS)
    assert "hero (discrete_sac; mode; ALE v5 (sticky 0.25, skip 4))" in text and "ALE semantics**" not in text
    # the same budget on v4's semantics: its own groups, and every Atari run's label says which it played
    for shaping in ("none", "ssrs"):
        atari(f"hero_v4_{shaping}", "hero", v4, shaping=shaping)
    make_run(tmp_path, "fetch", env="fetch_reach", algo="ddpg", returns=(0.5, 1.0))  # no ALE: no label
    runs = stats.load_runs(tmp_path)
    scores = stats.group_scores(runs, k=1)
    hero_none = sorted(key[3] for key in scores if key[:3] == ("hero", "discrete_sac", "none"))
    assert hero_none == ["ALE v4 (sticky 0, skip 2–4)", "ALE v5 (sticky 0.25, skip 4)"]
    assert all(len(g.runs) == 1 for g in scores.values())  # never pooled
    assert {key[3] for key in scores if key[0] == "seaquest"} == {"ALE v5 (sticky 0.25, skip 4)"}
    assert [key[3] for key in scores if key[0] == "fetch_reach"] == [""]
    assert "| hero | discrete_sac | none | ALE v4 (sticky 0, skip 2–4) |" in results.main_table(scores, 1, REPS)
    text, matrices, _ = results.atari_aggregate(scores, reps=REPS)
    v5_methods = {"none (ALE v5 (sticky 0.25, skip 4))", "ssrs (ALE v5 (sticky 0.25, skip 4))"}
    assert set(matrices) == v5_methods  # the v4 methods, on Hero only, enter no aggregate
    assert "hero (discrete_sac; mode; ALE v5 (sticky 0.25, skip 4))" in text and "ALE semantics**" not in text
    for shaping in ("none", "ssrs"):
        atari(f"seaquest_v4_{shaping}", "seaquest", v4, shaping=shaping, algo="c51")
    text, matrices, _ = results.atari_aggregate(stats.group_scores(stats.load_runs(tmp_path), k=1), reps=REPS)
    assert set(matrices) == v5_methods | {m.replace("v5 (sticky 0.25, skip 4)", "v4 (sticky 0, skip 2–4)") for m in v5_methods}
    assert "hero (discrete_sac; mode; ALE v4 (sticky 0, skip 2–4) / v5 (sticky 0.25, skip 4))" in text
    assert "**hero's methods ran under different ALE semantics**" in text
    # a summary's own record wins over the config (and is what a run's summary.json now carries)
    run = next(r for r in runs if r.path.name == "hero_v4_none")
    run.summary["env_semantics"] = {"id": "ALE/Hero-v5", "semantics": "custom", "sticky_actions": 0.1, "frame_skip": 3,
                                    "mean_frame_skip": 3, "frames_exact": True}
    assert results.run_ale_label(run) == "(sticky 0.1, skip 3)"
    assert results.run_ale_label(next(r for r in runs if r.env == "fetch_reach")) == ""


def test_an_unpaired_row_inside_a_test_bed_points_to_its_paired_verdict(tmp_path):
    """her above the floor at every seed of one code version and protocol: the unpaired row is marked as such once
    the runs form a test-bed block (both references, recorded provenance), and names no paired rule before."""
    _testbed(tmp_path, (0.5, 0.6, 0.7))
    for seed in range(4, 6):  # a fourth and fifth seed of the floor and the arm, so the unpaired row has a verdict
        for name, env, shaping, final, twin in (("floor", "maze", "none", 0.1, {"dense_twin": "maze_dense"}),
                                                ("arm", "maze", "her", 0.8, {"dense_twin": "maze_dense"})):
            curve = (0.0, final / 2, final, final, final)  # five evaluations, as _testbed's: one budget
            make_run(tmp_path, f"{name}{seed}", env=env, algo="ddpg", shaping=shaping, seed=seed, returns=curve,
                     success=curve, top_cfg={"env": {"name": env, **twin}})

    def her_row():
        runs = stats.load_runs(tmp_path)
        blocks = paired.find_blocks(runs)
        table = results.improvement_table(stats.group_scores(runs, k=1), reps=REPS, blocks=blocks)
        return blocks, next(line for line in table.splitlines() if line.startswith("| maze | ddpg | her"))

    blocks, row = her_row()
    assert not blocks and row.endswith("| 5 vs 5 | 1.00 [1.00, 1.00] | 0.00794 | X better |")  # unrecorded: no block
    for d in tmp_path.iterdir():
        summary = json.loads((d / "summary.json").read_text())
        summary.update(code="abc1234", eval_protocol={"id": "fresh-paired-v2"})
        (d / "summary.json").write_text(json.dumps(summary))
    blocks, row = her_row()
    assert [(b.env, b.algo, b.budget, b.code, b.protocol) for b in blocks] == [("maze", "ddpg", 5000, "abc1234",
                                                                                 "fresh-paired-v2")]
    assert row.endswith(
        "| 5 vs 5 | 1.00 [1.00, 1.00] | 0.00794 | X better (unpaired; the test bed's rule decides: *Paired by seed*) |")
