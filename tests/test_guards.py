import json

import pytest
import torch
from test_config import make_cfg

from ssrs_torchrl.algos import make_backbone
from ssrs_torchrl.envs import make_env
from ssrs_torchrl.errors import NonFiniteLossError
from ssrs_torchrl.train.loop import train


def test_non_finite_loss_never_reaches_the_weights():
    cfg = make_cfg("env.normalize_obs=false")
    env = make_env(cfg.env, seed=0)
    bb = make_backbone(env, cfg.algo)
    batch = env.rollout(64, break_when_any_done=False)
    bb.update(batch.clone())
    before = {k: v.clone() for k, v in bb.loss.state_dict().items()}
    batch["next", "reward"][3] = float("nan")
    with pytest.raises(NonFiniteLossError, match=r"loss_value is nan at update 1"):
        bb.update(batch)
    after = bb.loss.state_dict()
    assert all(torch.equal(before[k], after[k]) for k in before)


@pytest.mark.slow
def test_same_seed_same_summary(tmp_path):
    overrides = ["total_frames=300", "init_random_frames=100", "eval_every=150", "eval_episodes=2", "batch_size=32",
                 "progress=false", "logger=none", "env.norm_init_steps=200"]
    a = train(make_cfg(*overrides), tmp_path / "a")
    b = train(make_cfg(*overrides), tmp_path / "b")
    drop = ("wall_time_s", "fps")
    strip = lambda s: json.dumps({k: v for k, v in s.items() if k not in drop}, sort_keys=True)  # noqa: E731
    assert strip(a) == strip(b)


def _train_csvs(run_dir) -> dict:
    scalars = run_dir / "metrics" / "scalars"
    return {p.relative_to(scalars).as_posix(): p.read_text() for p in sorted((scalars / "train").glob("*.csv"))}


@pytest.mark.slow
def test_plain_and_ssrs_runs_of_one_seed_are_paired_until_a_reward_is_shaped(tmp_path):
    # Venture's random phase meets no reward, so SSRS never changes one: with the plug-in's randomness (its
    # networks' init, dropout, labelled-store samples) in its own stream, the agent acts, samples and learns
    # exactly as the plain run does; without it, the two runs part at the first random action
    overrides = ["env=venture", "algo=discrete_sac", "total_frames=600", "init_random_frames=200",
                 "frames_per_batch=100", "utd=0.25", "eval_every=600", "eval_episodes=1", "env.eval_max_steps=100",
                 "batch_size=32", "progress=false", "seed=3"]
    plain = train(make_cfg(*overrides, "shaping=none"), tmp_path / "plain")
    ssrs = train(make_cfg(*overrides, "shaping=ssrs"), tmp_path / "ssrs")
    assert (tmp_path / "ssrs" / "metrics" / "scalars" / "ssrs" / "unlabelled_shaped_fraction.csv").is_file()  # it ran
    assert ssrs["best_eval_return"] == plain["best_eval_return"] == 0.0
    a, b = _train_csvs(tmp_path / "plain"), _train_csvs(tmp_path / "ssrs")
    assert "train/loss_qvalue.csv" in a and a == b


@pytest.mark.slow
def test_an_ssrs_run_that_shapes_nothing_learns_as_the_plain_run_while_its_estimator_trains(tmp_path):
    # FetchReach seed 1 meets the goal in its random phase, so the estimator steps (the Venture test above never
    # does); with p_u = 0 it shapes nothing, so every draw of those steps (init, dropout, views, labelled samples)
    # must come from the plug-in's own stream for the agent's metrics to stay the plain run's, bit for bit
    overrides = ["total_frames=600", "init_random_frames=300", "eval_every=600", "eval_episodes=1", "batch_size=32",
                 "progress=false", "seed=1", "env.norm_init_steps=200"]
    plain = train(make_cfg(*overrides, "shaping=none"), tmp_path / "plain")
    ssrs = train(make_cfg(*overrides, "shaping=ssrs", "shaping.p_u=0.0", "shaping.update_every=2"), tmp_path / "ssrs")
    steps = (tmp_path / "ssrs" / "metrics" / "scalars" / "ssrs" / "estimator_updates.csv").read_text().split()
    assert int(float(steps[-1].split(",")[1])) >= 10  # precondition: the estimator trained
    a, b = _train_csvs(tmp_path / "plain"), _train_csvs(tmp_path / "ssrs")
    assert "train/loss_value.csv" in a and a == b
    assert ssrs["final_eval_return"] == plain["final_eval_return"]
