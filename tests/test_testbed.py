"""The test bed's protocol: fresh paired evaluation episodes, provenance in summary.json, HER then SSRS, the
shared probe set and the paired statistics with their verdict rule."""
import math
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import set_constant_logits
from test_config import make_cfg

from ssrs_torchrl.analysis.paired import compare, sign_flip_p, verdict
from ssrs_torchrl.envs import describe_env, make_env, obs_norm_stats
from ssrs_torchrl.train import loop as trainer
from ssrs_torchrl.train.probe import make_probe, normalise_probe
from ssrs_torchrl.train.provenance import EVAL_PROTOCOL, code_label, code_version
from ssrs_torchrl.train.shaping import ShapingContext
from ssrs_torchrl.train.shaping.her_ssrs import HERSSRSShaping

TINY = ["total_frames=300", "init_random_frames=100", "eval_every=100", "eval_episodes=3", "batch_size=32",
        "progress=false", "env.norm_init_steps=200", "seed=4"]


@pytest.fixture(scope="module")
def two_arms(tmp_path_factory):
    """Two arms at one seed, each evaluated 3 times; the goals each evaluation's episodes started from."""
    played, real, now = {}, trainer.evaluate, {}

    def recording(env, policy, episodes, *args, evaluation=0, **kwargs):
        metrics, rollout = real(env, policy, episodes, *args, evaluation=evaluation, **kwargs)
        starts = torch.cat([torch.ones(1, dtype=torch.bool), rollout["next", "episode_end"].reshape(-1)[:-1]])
        played.setdefault(now["arm"], []).append((evaluation, rollout["desired_goal"][starts].clone()))
        return metrics, rollout

    summaries = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(trainer, "evaluate", recording)
        for arm in ("none", "ssrs"):
            now["arm"] = arm  # the arm whose run is evaluating, read by the recorder above
            summaries[arm] = trainer.train(make_cfg(f"shaping={arm}", *TINY), tmp_path_factory.mktemp(arm))
    return played, summaries


def test_each_evaluation_plays_fresh_start_states_and_every_arm_the_same_ones(two_arms):
    played, _ = two_arms
    for arm in ("none", "ssrs"):
        assert [k for k, _ in played[arm]] == [0, 1, 2]  # evaluation k of the run
        goals = [g for _, g in played[arm]]
        assert all(g.shape == (3, 3) for g in goals)
        for a, b in ((0, 1), (1, 2), (0, 2)):  # a run's evaluations: different episodes
            assert not torch.allclose(goals[a], goals[b])
    for (_, g_plain), (_, g_ssrs) in zip(played["none"], played["ssrs"]):  # one seed, one k: the same episodes
        assert torch.equal(g_plain, g_ssrs)


MAZE = ["env=pointmaze_medium", "algo=ddpg", "total_frames=300", "init_random_frames=100", "eval_every=100",
        "eval_episodes=3", "batch_size=32", "progress=false", "env.norm_init_steps=200", "seed=6"]


@pytest.mark.slow
def test_on_the_maze_every_arm_and_a_resumed_run_play_the_same_start_states(tmp_path):
    """The test bed's pairing where it is easiest to break: on the maze, arms that draw randomness differently from
    the floor (HER relabels goals from its own stream; the oracle is another env, the dense twin), and a run stopped
    and resumed: evaluation k of each plays the same start positions and goals as the floor's evaluation k, and
    different ones from its other evaluations (the episodes' seeds come from (seed, "eval/k/i"), not from a stream
    the run draws from)."""
    played, real, now = {}, trainer.evaluate, {}

    def recording(env, policy, episodes, *args, evaluation=0, **kwargs):
        metrics, rollout = real(env, policy, episodes, *args, evaluation=evaluation, **kwargs)
        starts = torch.cat([torch.ones(1, dtype=torch.bool), rollout["next", "episode_end"].reshape(-1)[:-1]])
        state = torch.cat([rollout["achieved_goal"][starts], rollout["desired_goal"][starts]], -1)  # start, goal
        played.setdefault(now["arm"], {})[evaluation] = state.clone()
        return metrics, rollout

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(trainer, "evaluate", recording)
        for arm, overrides in (("floor", []), ("her", ["shaping=her"]), ("oracle", ["env=pointmaze_medium_dense"])):
            now["arm"] = arm
            trainer.train(make_cfg(*MAZE, "shaping=none", *overrides) if arm != "her" else make_cfg(*MAZE, *overrides),
                          tmp_path / arm)
        now["arm"] = "resumed"  # the floor stopped at 200 env steps, then resumed to 300
        trainer.train(make_cfg(*MAZE, "shaping=none", "total_frames=200"), tmp_path / "resumed")
        trainer.train(make_cfg(*MAZE, "shaping=none", f"resume={tmp_path / 'resumed'}"), tmp_path / "resumed")
    floor = played["floor"]
    assert sorted(floor) == [0, 1, 2]
    for a, b in ((0, 1), (1, 2), (0, 2)):
        assert not torch.allclose(floor[a][:, :2], floor[b][:, :2])  # fresh start positions at every evaluation
    for arm in ("her", "oracle", "resumed"):
        assert sorted(played[arm]) == [0, 1, 2], arm
        for k in range(3):
            assert torch.equal(played[arm][k], floor[k]), (arm, k)  # the floor's starts and goals at evaluation k


def test_summary_names_its_code_version_and_evaluation_protocol(two_arms):
    _, summaries = two_arms
    here = code_version()
    for summary in summaries.values():
        assert summary["eval_protocol"] == EVAL_PROTOCOL
        assert summary["code"] == code_label(here)
        assert [s["env_steps"] for s in summary["code_sessions"]] == [0]
        assert summary["code_sessions"][0]["commit"] == here["commit"]
    if here["source"] == "git":  # a checkout: the commit is the one checked out
        assert len(here["commit"]) == 40


def test_her_ssrs_shapes_what_her_left_unrewarded():
    """HER relabels goals first (its success rule on the new goal), then SSRS shapes the rows still at r0."""
    cfg = make_cfg("shaping=her_ssrs", "env.norm_init_steps=200", "shaping.her_ratio=0.5", "shaping.p_u=1.0",
                   "shaping.threshold=0.5", "batch_size=256")
    env = make_env(cfg.env, seed=0)
    shaping = HERSSRSShaping(cfg.shaping, ShapingContext(describe_env(env), base_reward=-1.0, env=env, augment=cfg.augment))
    assert shaping.transforms() == []  # the relabel must not run before HER (a buffer transform would)
    rb = shaping.make_replay_buffer(cfg, [])
    torch.manual_seed(0)
    rb.extend(env.rollout(500, break_when_any_done=False))
    shaping.reward_set.update(torch.tensor([-1.0, 0.0]))
    set_constant_logits(shaping.estimator, [-5.0, 5.0])  # every transition looks rewarded (class 0.0)
    shaping.estimator.eval()
    batch = shaping.post_sample(rb.sample())

    her_reward = -((batch["next", "achieved_goal"] - batch["desired_goal"]).norm(dim=-1) > 0.05).float()
    assert torch.equal(batch["next", "reward_env"].squeeze(-1), her_reward)  # HER's reward for the relabelled goal
    assert (her_reward == 0).any() and (her_reward == -1).any()
    shaped = batch["next", "shaped"].squeeze(-1)
    assert torch.equal(shaped, her_reward == -1)  # only what HER left at r0 is shaped
    assert torch.equal(batch["next", "reward"].squeeze(-1), torch.zeros_like(her_reward))
    stats = obs_norm_stats(env)  # the state the backbone reads is HER's rebuilt one
    raw = torch.cat([batch["observation"], batch["achieved_goal"], batch["desired_goal"]], -1)
    assert torch.allclose(batch["state"], (raw - stats["loc"]) / stats["scale"], atol=1e-5)


def test_her_ssrs_refuses_buffer_mode():
    from ssrs_torchrl.train.config import ConfigError, validate_config

    with pytest.raises(ConfigError, match="shaping=her_ssrs.*shaping.mode=sample"):
        validate_config(make_cfg("shaping=her_ssrs", "shaping.mode=buffer", "env=pointmaze_umaze"))


def test_the_probe_set_is_one_per_task_whatever_the_run():
    cfg = make_cfg("env=pointmaze_umaze").env
    a, b = make_probe(cfg, episodes=20), make_probe(cfg, episodes=20)
    assert (a == b).all()  # no run seed enters it
    assert make_probe(make_cfg().env) is None  # FetchReach: no maze
    stats = {"loc": torch.full((8,), 0.5), "scale": torch.full((8,), 2.0)}
    probe = normalise_probe(a, stats)
    assert torch.allclose(probe["state"] * 2.0 + 0.5, a["raw_state"])
    at_goal = probe["next", "reward"].reshape(-1) == 1  # the sparse reward is the env's: within 0.45 of the goal
    assert torch.equal(at_goal, probe["oracle"] > math.exp(-0.45))
    assert (probe["oracle_maze"] <= probe["oracle"].log() + 1e-5).all()  # walls only lengthen the way


@pytest.mark.slow
def test_a_maze_run_scores_its_estimator_on_the_probe_set(tmp_path):
    overrides = ["env=pointmaze_umaze", "shaping=her_ssrs", "total_frames=1800", "init_random_frames=900",
                 "eval_every=900", "eval_episodes=2", "batch_size=32", "progress=false", "env.norm_init_steps=200",
                 "seed=1", "shaping.update_every=2"]
    summary = trainer.train(make_cfg(*overrides), tmp_path)
    last = summary["eval_history"][-1]
    for key in ("ssrs/probe_rank_corr", "ssrs/probe_rank_corr_maze"):
        assert -1 <= last[key] <= 1
    assert summary["probe"]["transitions"] == 2000 and 0 < summary["probe"]["at_goal_share"] < 1
    assert 0 < summary["probe"]["sparse_rank_corr"] < 1


def test_paired_comparison_by_hand():
    floor = {0: 0.2, 1: 0.1, 2: 0.3, 3: 0.2, 4: 0.2, 9: 0.0}
    oracle = {0: 0.6, 1: 0.5, 2: 0.7, 3: 0.6, 4: 0.6}
    arm = {0: 0.3, 1: 0.2, 2: 0.35, 3: 0.3, 4: 0.25, 7: 0.9}  # seeds 7 and 9 have no pair
    r = compare(arm, floor, floor, oracle, reps=2000)
    assert r.seeds == [0, 1, 2, 3, 4]
    d = np.array([0.1, 0.1, 0.05, 0.1, 0.05])
    assert r.diff[0] == pytest.approx(d.mean()) and r.g[0] == pytest.approx(d.mean() / 0.4)
    assert r.diff[1] <= r.diff[0] <= r.diff[2] and r.diff[1] >= 0.05 and r.diff[2] <= 0.1
    assert r.p_greater == pytest.approx(1 / 32) and r.p_less == 1.0  # every difference positive
    assert r.verdict == "helps"
    assert sign_flip_p([0.3, -0.1]) == 0.5  # signs (+,+) and (+,−) reach a mean ≥ 0.1
    assert verdict(-0.5, 0.1, 0.9, 0.2, 5) == "does not help"
    assert verdict(-0.5, -0.1, 0.99, 0.03, 5) == "hurts"
    assert verdict(-0.1, 0.6, 0.3, 0.7, 10) == "undecided"


def test_the_rule_reads_a_cell_at_5_seeds_and_an_undecided_one_at_10_never_in_between():
    seeds = range(12)
    floor = {s: 0.2 for s in seeds}
    oracle = {s: 0.6 for s in seeds}
    # +.1 at every seed: helps at 5; seeds 5-6 then go wrong, but the verdict reached at 5 stands
    early = {**{s: 0.3 for s in range(5)}, 5: 0.0, 6: 0.0}
    r = compare(early, floor, floor, oracle, reps=2000)
    assert r.stages[5].verdict == "helps" and r.verdict == "helps (at 5 pairs; later seeds decide nothing)"
    assert not r.goes_on
    # undecided at 5 (d = +.2 −.05 +.2 −.05 +.2), then +.2 at seeds 5-6: the 7 together pass the rule's lines
    # (p = 4/128), but at 7 seeds the rule does not look: stopping there would be optional stopping
    d = [0.2, -0.05, 0.2, -0.05, 0.2, 0.2, 0.2]
    mid = {s: 0.2 + x for s, x in enumerate(d)}
    r = compare(mid, floor, floor, oracle, reps=2000)
    assert verdict(r.g[1], r.g[2], r.p_greater, r.p_less, 7) == "helps" and r.p_greater == pytest.approx(4 / 128)
    assert r.stages[5].verdict == "undecided: go on to 10 seeds"
    assert r.verdict == "undecided at 5 pairs: 7 of 10 seeds so far" and r.goes_on
    # at 10 it reads the first 10 seeds only: an 11th and a 12th (far below the floor) change nothing
    late = {**mid, 7: 0.4, 8: 0.4, 9: 0.4}
    at_ten = compare(late, floor, floor, oracle, reps=2000)
    beyond = compare({**late, 10: -1.0, 11: -1.0}, floor, floor, oracle, reps=2000)
    assert at_ten.verdict == beyond.verdict and not at_ten.goes_on and not beyond.goes_on
    assert at_ten.verdict == verdict(at_ten.g[1], at_ten.g[2], at_ten.p_greater, at_ten.p_less, 10) == "helps"
    assert beyond.g[0] < 0 < at_ten.g[0]  # the table's figures are over every pair; the verdict is not


def test_runs_of_two_code_versions_or_protocols_are_never_pooled(tmp_path):
    import json

    from ssrs_torchrl.analysis import stats

    def run(name, seed, code, protocol, env="pointmaze_medium", shaping="none"):
        d = tmp_path / name
        d.mkdir()
        summary = {"env": env, "algo": "ddpg", "shaping": shaping, "seed": seed, "env_steps": 100,
                   "eval_history": [{"env_steps": 100, "eval/return": 1.0, "eval/success_rate": 0.5}]}
        if code:
            summary.update(code=code, eval_protocol={"id": protocol})
        (d / "summary.json").write_text(json.dumps(summary))
        (d / "config.yaml").write_text(f"total_frames: 100\nenv: {{name: {env}}}\n")

    run("old", 0, None, None)
    run("a0", 0, "aaaaaaa", "fresh-paired-v2")
    run("a1", 1, "aaaaaaa", "fresh-paired-v2")
    run("b0", 0, "bbbbbbb", "fresh-paired-v2")
    run("other_env", 0, None, None, env="fetch_reach")  # one code version on its env: nothing to tell apart
    run("hero_old", 0, None, None, env="hero")  # two versions on one Atari game: every game's label names them,
    run("hero_new", 0, "aaaaaaa", "fresh-paired-v2", env="hero")  # as the aggregate matches labels across games
    run("seaquest_old", 0, None, None, env="seaquest")
    # one version per game, two across games: each game's cell is pure, but the aggregate over games matches
    # labels, so each names its version
    run("sors_hero_new", 0, "aaaaaaa", "fresh-paired-v2", env="hero", shaping="sors")
    run("sors_venture_old", 0, None, None, env="venture", shaping="sors")
    run("sors_maze_old", 0, None, None, shaping="sors")  # its shaping's only version, but not its task's
    groups = stats.group_runs(stats.load_runs(tmp_path))
    labels = {(k[0], k[3]) if k[2] == "none" else (k[0], k[2], k[3]): len(g) for k, g in groups.items()}
    unrecorded = "code=unrecorded, protocol=unrecorded"
    assert labels == {("pointmaze_medium", "code=aaaaaaa, protocol=fresh-paired-v2"): 2,
                      ("pointmaze_medium", "code=bbbbbbb, protocol=fresh-paired-v2"): 1,
                      ("pointmaze_medium", unrecorded): 1, ("fetch_reach", ""): 1,
                      ("hero", "code=aaaaaaa, protocol=fresh-paired-v2"): 1, ("hero", unrecorded): 1,
                      ("seaquest", unrecorded): 1, ("hero", "sors", "code=aaaaaaa, protocol=fresh-paired-v2"): 1,
                      ("venture", "sors", unrecorded): 1, ("pointmaze_medium", "sors", unrecorded): 1}


def test_the_grid_composes_the_oracle_on_the_dense_twin_and_every_other_arm_on_the_sparse_task():
    """The sweep's order: the sweeper's params (seed) first, then the command line (+experiment=, then +arm=)."""
    for arm, env, shaping in (("oracle", "pointmaze_medium_dense", "none"), ("plain", "pointmaze_medium", "none"),
                              ("her_ssrs", "pointmaze_medium", "her_ssrs"),
                              ("ssrs_potential", "pointmaze_medium", "ssrs_potential")):
        cfg = make_cfg("seed=0", "+experiment=testbed_pointmaze_medium", f"+arm={arm}")
        assert (cfg.env.name, cfg.shaping.name, cfg.total_frames) == (env, shaping, 300000)
    assert make_cfg("+experiment=testbed_pointmaze_medium", "+arm=ssrs_potential").shaping.potential_scale == 50
    # an arm composed before the experiment (as a sweeper param would be) loses its env: why the arms are not listed there
    assert make_cfg("seed=0", "+arm=oracle", "+experiment=testbed_pointmaze_medium").env.name == "pointmaze_medium"


def test_the_paired_command_prints_the_verdicts_and_the_runs_the_rule_asks_for_next(tmp_path, capsys):
    import json

    from ssrs_torchrl.analysis import paired

    def run(name, seed, auc, shaping="none", dense=False):
        d = tmp_path / f"{name}-seed{seed}"
        d.mkdir()
        history = [{"env_steps": 100 * (i + 1), "eval/success_rate": auc} for i in range(3)]
        (d / "summary.json").write_text(json.dumps({
            "env": "pointmaze_medium_dense" if dense else "pointmaze_medium", "algo": "ddpg", "shaping": shaping,
            "seed": seed, "env_steps": 300, "eval_history": history, "code": "abc1234",
            "eval_protocol": {"id": "fresh-paired-v2"}}))
        twin = "  sparse_twin: pointmaze_medium\n" if dense else ""
        (d / "config.yaml").write_text(f"total_frames: 300\nenv:\n  name: {name}\n{twin}shaping:\n  name: {shaping}\n")
        (d / "config_history.yaml").write_text(f"- overrides: [seed={seed}, +experiment=testbed_pointmaze_medium]\n")

    for seed in range(5):
        run("floor", seed, 0.2)
        run("oracle", seed, 0.6, dense=True)
        run("ssrs", seed, 0.2 + (0.2 if seed % 2 == 0 else -0.1), shaping="ssrs")  # d: +.2 −.1 +.2 −.1 +.2
        run("her", seed, 0.6, shaping="her")  # G = 1 at every seed: helps
        run("her_ssrs", seed, 0.6 + {0: 0.3, 1: -0.3}.get(seed, 0.0), shaping="her_ssrs")  # vs her: undecided
    for seed in range(2):
        run("sors", seed, 0.1, shaping="sors")
    paired.main([str(tmp_path), "--reps", "2000"])
    out = capsys.readouterr().out
    ssrs_row = next(line for line in out.splitlines() if line.startswith("| ssrs |"))
    assert "| 5 |" in ssrs_row and "0.2 [" in ssrs_row and "undecided: go on to 10 seeds" in ssrs_row  # G = 0.08 / 0.4
    her_row = next(line for line in out.splitlines() if line.startswith("| her |"))
    assert "| 5 |" in her_row and "helps" in her_row
    sors_row = next(line for line in out.splitlines() if line.startswith("| sors |"))
    assert "| 2 |" in sors_row and "too few seeds (2 of 5)" in sors_row
    assert "- sors: 2 of 5 seeds (0, 1)" in out
    vs_her = next(line for line in out.splitlines() if line.startswith("| her_ssrs vs her |"))
    assert "undecided: go on to 10 seeds" in vs_her
    # her itself is decided, but her_ssrs − her at seeds 5–9 needs her's runs there: the sweep takes both
    assert ("+experiment=testbed_pointmaze_medium hydra.sweep.dir=multirun/testbed_pointmaze_medium_seeds5-9 "
            "seed=5,6,7,8,9 +arm=plain,oracle,ssrs,her_ssrs,her\n") in out
    with pytest.raises(SystemExit, match="no floor and oracle runs"):
        paired.main([str(tmp_path / "nothing")])


# ---- the README's and docs' numbers recompute from the committed runs -------------------------------------------

RESULTS = Path(__file__).resolve().parents[1] / "results"


def test_the_readmes_test_bed_verdicts_recompute_from_the_committed_runs():
    """Each verdict line of the README's answer (G [95 % CI], p) is what analysis.paired gives on results/."""
    from ssrs_torchrl.analysis import paired
    from ssrs_torchrl.analysis.stats import load_runs

    readme = " ".join((RESULTS.parent / "README.md").read_text().split())  # the claims wrap across lines
    runs = load_runs(RESULTS / "testbed_pointmaze_medium_v2", RESULTS / "testbed_pointmaze_medium_v2_seeds5-9")
    (block,) = [b for b in paired.find_blocks(runs) if b.code == "860d2a6"]
    found = {arm: results[paired.PRIMARY] for arm, ref, results in paired.block_comparisons(block) if ref == "floor"}

    def claim(g):
        return f"G {g[0]:.2f} [{g[1]:.2f}, {g[2]:.2f}]".replace("-", "−")

    assert f"{claim(found['ssrs_target_0.02'].g)}, p = {found['ssrs_target_0.02'].p_greater:.3f}" in readme
    assert f"{claim(found['supervised'].g)}, p = {found['supervised'].p_greater:.2f}" in readme
    assert f"{claim(found['ssrs_potential (scale 50)'].g)}, p = {found['ssrs_potential (scale 50)'].p_greater:.2f}" in readme
    g = found["ssrs"].g  # printed −0.00: the rounding of a small negative
    assert f"G −0.00 [{g[1]:.2f}, {g[2]:.2f}]".replace("-", "−") in readme and abs(g[0]) < 0.005


def test_the_population_calibrations_gap_in_the_docs_recomputes_from_its_runs():
    from ssrs_torchrl.analysis import confirm, paired
    from ssrs_torchrl.analysis.stats import load_runs

    runs = load_runs(RESULTS / "calibrate_population_pointmaze_medium")
    auc = {(paired.arm_name(r), r.seed): paired.run_scores(r)["auc"] for r in runs}
    seeds = sorted(s for arm, s in auc if arm == "floor")
    assert seeds == list(range(200, 208))
    floor, oracle = (np.mean([auc[arm, s] for s in seeds]) for arm in ("floor", "oracle"))
    gap = oracle - floor
    assert gap < 0.2  # the criterion, not met at 64²
    testbed = (RESULTS.parent / "docs" / "testbed.md").read_text()
    assert f"| **64²** (populations, seeds 200–207) | `a9fd4c2` | {floor:.3f}" in testbed
    assert f"| {oracle:.3f} (" in testbed and f"**{gap:.3f}**" in testbed
    assert f"at {gap:.3f} over 8 seeds" in " ".join((RESULTS.parent / "README.md").read_text().split())
    assert f"would ask for {confirm.planned_n(gap)} seeds a cell" in (RESULTS.parent / "docs" / "confirmatory.md").read_text()


def test_the_128_calibration_that_chose_the_confirmatory_backbone_recomputes_from_its_runs():
    from ssrs_torchrl.analysis import confirm, paired
    from ssrs_torchrl.analysis.stats import load_runs

    runs = load_runs(RESULTS / "calibrate_population_pointmaze_medium_128")
    assert {r.summary.get("code") for r in runs} == {"1f251d9"}
    assert all(list(r.get("algo.hidden_sizes")) == [128, 128] for r in runs)
    auc = {(paired.arm_name(r), r.seed): paired.run_scores(r)["auc"] for r in runs}
    seeds = sorted(s for arm, s in auc if arm == "floor")
    assert seeds == list(range(200, 208)) == sorted(s for arm, s in auc if arm == "oracle")
    gaps = np.array([auc["oracle", s] - auc["floor", s] for s in seeds])
    floor, oracle = (np.mean([auc[arm, s] for s in seeds]) for arm in ("floor", "oracle"))
    gap = gaps.mean()
    assert 0.2 <= gap < 0.21 and (gaps > 0).all()  # the criterion, met by a hair
    row = next(line for line in (RESULTS.parent / "docs" / "testbed.md").read_text().splitlines() if "**128²**" in line)
    assert f"| {floor:.3f} (" in row and f"| {oracle:.3f} (" in row and f"**{gap:.3f}**" in row
    assert "[" + ", ".join(f"{g:.3f}" for g in gaps) + "]" in row and "**met**" in row
    assert f"128² met it at {gap:.3f}" in " ".join((RESULTS.parent / "README.md").read_text().split())
    confirmatory = (RESULTS.parent / "docs" / "confirmatory.md").read_text()
    assert f"mean gap **{gap:.3f}**" in confirmatory and f"n = **{confirm.planned_n(gap)} seeds a cell**" in confirmatory
