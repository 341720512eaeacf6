"""Tiny real-env training runs on every Atari game, backbone and shaping (in-process, to save start-up).

Beyond finishing with finite numbers, a run with SSRS must train its estimator once it has a rewarded
transition: every SSRS run checks, from its own saved replay buffer, whether it stored one, and then that
``ssrs/estimator_updates`` > 0 (else that the estimator never stepped). In 200 random steps a reward is
stored in Seaquest (seed 0; required below, so these checks are never vacuous there) but not in Venture or
Montezuma (no reward in 1000 random steps), and only by chance in Hero or Kangaroo (first rewards after
~100-600 steps, seed-dependent): there the conditional check runs whichever way the run went.
"""
import csv
import math

import pytest
from test_config import make_cfg

from ssrs_torchrl.train.loop import train

GAMES = ["venture", "montezuma", "kangaroo", "seaquest", "hero"]
SCORES_IN_BUDGET = {"seaquest"}  # games where random play is rewarded within the 200 steps (seed 0)
TINY = ["total_frames=200", "init_random_frames=100", "frames_per_batch=50", "eval_every=200", "eval_episodes=1",
        "batch_size=32", "env.eval_max_steps=100", "progress=false", "logger=csv", "shaping.labelled_batch_size=8"]


def read_scalar(path):
    return [(int(step), float(value)) for step, value in csv.reader(path.open())]


def check(summary, game, algo):
    assert (summary["env"], summary["algo"]) == (game, algo)
    assert summary["env_steps"] == 200 and summary["frames"] == 800  # 4 emulator frames per env step
    assert math.isfinite(summary["best_eval_return"]) and math.isfinite(summary["fps"])
    assert "best_eval_success_rate" not in summary  # ALE reports no success
    assert summary["updates"] > 0  # the backbone took gradient steps (75 with TINY: 25 per batch from step 100 on)


def stored_a_reward(run_dir, n_stored=200) -> bool:
    """Whether the run's replay buffer (saved in its final checkpoint) holds a transition with reward ≠ r0 = 0
    among its ``n_stored`` written rows (the rest of the saved storage is unwritten memory)."""
    from tensordict import TensorDict

    storage = next(iter((run_dir / "checkpoints").glob("checkpoint-*/components/*replay_buffer/storage")), None)
    assert storage is not None, "the final checkpoint holds no replay buffer"
    return bool((TensorDict.load_memmap(storage)["next", "reward"][:n_stored] != 0).any())


def check_estimator_trained(run_dir):
    """SSRS's estimator took gradient steps (cumulative count logged by SSRSShaping.update) on finite losses."""
    scalars = run_dir / "metrics" / "scalars" / "ssrs"
    assert (scalars / "estimator_updates.csv").exists(), "the estimator never took a step"
    counts = [v for _, v in read_scalar(scalars / "estimator_updates.csv")]
    assert counts[-1] > 0 and counts == sorted(counts)
    for term in ("loss_r", "loss_s", "loss_qv", "term_r", "term_s"):
        assert all(math.isfinite(v) for _, v in read_scalar(scalars / f"{term}.csv")), term


@pytest.mark.slow
@pytest.mark.parametrize("shaping", ["ssrs", "none"])
@pytest.mark.parametrize("algo", ["c51", "discrete_sac"])
@pytest.mark.parametrize("game", GAMES)
def test_every_game_backbone_and_shaping(tmp_path, game, algo, shaping):
    overrides = [f"env={game}", f"algo={algo}", f"shaping={shaping}", *TINY]
    if shaping == "none":
        overrides.remove("shaping.labelled_batch_size=8")
    check(train(make_cfg(*overrides), tmp_path), game, algo)
    assert (tmp_path / "summary.json").exists()
    # the soft actor-critic's temperature, entropy and Q (what decides whether it stalls)
    for name in ("alpha", "entropy", "q_mean") if algo == "discrete_sac" else ():
        values = read_scalar(tmp_path / "metrics" / "scalars" / "train" / f"{name}.csv")
        assert values and all(math.isfinite(v) for _, v in values), name
    if algo == "discrete_sac":
        log_h = math.log(18)  # the entropy of a policy over Atari's 18 actions is at most log 18
        assert all(0 <= v <= log_h + 1e-5 for _, v in read_scalar(tmp_path / "metrics" / "scalars" / "train" / "entropy.csv"))
    if shaping == "ssrs":
        assert (tmp_path / "metrics" / "scalars" / "ssrs" / "heldout_specificity.csv").exists()
        scored = stored_a_reward(tmp_path)
        if game in SCORES_IN_BUDGET:
            assert scored, f"precondition: random {game} play stored no reward in 200 steps; pick a seed that scores"
        if scored:
            check_estimator_trained(tmp_path)
        else:  # no labelled transition, nothing to learn from: the estimator must not have stepped
            assert not (tmp_path / "metrics" / "scalars" / "ssrs" / "estimator_updates.csv").exists()
    else:
        assert not (tmp_path / "metrics" / "scalars" / "ssrs").exists()


@pytest.mark.slow
@pytest.mark.parametrize("augment", ["cutout", "smooth", "translate", "entropy_histogram"])
def test_every_augmentation_trains(tmp_path, augment):
    # Seaquest, so the estimator trains and the strong view really enters its loss
    check(train(make_cfg("env=seaquest", "algo=dqn", f"augment={augment}", *TINY), tmp_path), "seaquest", "dqn")
    assert stored_a_reward(tmp_path), "precondition: no reward stored; pick a seed that scores"
    check_estimator_trained(tmp_path)


@pytest.mark.slow
def test_buffer_mode_with_adaptive_p_u_trains(tmp_path):
    cfg = make_cfg("env=seaquest", "algo=c51", "+experiment=buffer_mode", "shaping.relabel_every=100", *TINY)
    assert cfg.shaping.mode == "buffer" and cfg.shaping.adaptive_p_u
    check(train(cfg, tmp_path), "seaquest", "c51")
    assert stored_a_reward(tmp_path), "precondition: no reward stored; pick a seed that scores"
    check_estimator_trained(tmp_path)
    scalars = tmp_path / "metrics" / "scalars" / "ssrs"
    passes = read_scalar(scalars / "relabel_passes.csv")
    assert passes and passes[-1][1] >= 1  # Algorithm 1's relabel pass ran over the stored transitions
    assert all(v > 0 for _, v in read_scalar(scalars / "buffer_relabelled.csv"))


@pytest.mark.slow
def test_paper_preset_composes_and_trains_with_a_tiny_budget(tmp_path):
    cfg = make_cfg("+experiment=[paper_seaquest,ablation_nst]", *TINY)
    assert (cfg.algo.name, cfg.buffer_size, cfg.shaping.monotonicity) == ("c51", 30000, False)
    check(train(cfg, tmp_path), "seaquest", "c51")
    assert stored_a_reward(tmp_path), "precondition: no reward stored; pick a seed that scores"
    check_estimator_trained(tmp_path)


@pytest.mark.slow
def test_the_paper_protocol_preset_trains_on_the_v4_semantics_and_says_so(tmp_path):
    cfg = make_cfg("+experiment=paper_protocol_hero", *TINY)
    summary = train(cfg, tmp_path)
    assert summary["env_semantics"] == {"id": "ALE/Hero-v5", "semantics": "v4", "sticky_actions": 0.0,
                                        "frame_skip": [2, 5], "mean_frame_skip": 3.0, "frames_exact": False}
    assert summary["env_steps"] == 200 and summary["frames"] == 600  # approximate: env steps x the mean skip
    assert summary["updates"] > 0 and math.isfinite(summary["best_eval_return"])
