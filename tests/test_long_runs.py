"""What a long run meets and a short smoke run does not: a full reward set, learned rewards on Atari,
schedules across a resume, a wrapped buffer, seed streams across runs, batches of any shape."""
import csv
import logging

import pytest
import torch
from conftest import make_batch
from omegaconf import OmegaConf
from test_config import make_cfg

from ssrs_torchrl.envs import EnvInfo
from ssrs_torchrl.seeding import stream_seed
from ssrs_torchrl.ssrs.objectives import SSRSLoss
from ssrs_torchrl.train.loop import make_run, train
from ssrs_torchrl.train.shaping import make_shaping

INFO = EnvInfo(obs_dim=4, action_dim=2, discrete_actions=False, has_success=False, frame_skip=1)
BUFFER = OmegaConf.create({"buffer_size": 10_000, "batch_size": 64})


def ssrs(*overrides, seed=0):
    cfg = make_cfg("env=venture", "algo=c51", "augment=gaussian", *overrides)
    return make_shaping(cfg.shaping, cfg.augment, INFO, float(cfg.env.base_reward), seed=seed)


def with_views(td):
    """The weak view = the state, the strong one = twice it (deterministic stand-ins for the augmentations)."""
    for prefix in ((), ("next",)):
        td[(*prefix, "state_weak")] = td[(*prefix, "state")]
        td[(*prefix, "state_strong")] = 2 * td[(*prefix, "state")]
    return td


# 1. a full reward set
def test_rewards_outside_a_full_reward_set_are_kept_out_counted_and_reported_once(caplog):
    shaping = ssrs("shaping.n_z=3", "shaping.p_u=1.0")
    rb = shaping.make_replay_buffer(BUFFER, shaping.transforms())
    data = make_batch(rewards=[0.0] * 10 + [20.0, 40.0, 60.0, 60.0, 80.0])
    with caplog.at_level(logging.WARNING):
        shaping.observe(data)
        shaping.observe(make_batch(rewards=[0.0, 100.0], seed=1))
    rb.extend(data)
    z = shaping.reward_set
    assert z.values[z.mask].tolist() == [0.0, 20.0, 40.0]
    assert shaping.labelled["next", "reward"].reshape(-1).tolist() == [20.0, 40.0]  # 60, 80, 100 stay out
    assert int(shaping.rewards_outside_z) == 4
    warnings = [r.getMessage() for r in caplog.records if "reward set Z is full" in r.getMessage()]
    assert len(warnings) == 1 and "n_z (shaping.n_z) to 5 or more" in warnings[0]  # 60 and 80 were the values seen by then

    metrics = shaping.update(rb.sample(), step=0)  # the loss no longer raises on them
    assert torch.isfinite(metrics["ssrs/loss"]) and shaping.counters()["ssrs/rewards_outside_z"] == 4
    batch = rb.sample()
    env_reward = batch["next", "reward_env"]
    outside = z.index_of(env_reward) < 0
    assert outside.any()
    assert torch.equal(batch["next", "reward"][outside], env_reward[outside])  # never relabelled


def test_rows_outside_the_reward_set_take_no_part_in_the_loss(estimator):
    loss = SSRSLoss(estimator, base_supervision="balanced")
    estimator.eval()  # no dropout: the two passes see the same network
    torch.manual_seed(0)
    td = with_views(make_batch(rewards=[0.0] * 6 + [1.0, 5.0, 7.0, 9.0]))  # Z = {0, 1, 5}: 7 and 9 are outside
    full, known = loss(td), loss(td[:8])
    for term in ("loss_r", "loss_s", "loss_qv", "term_r", "term_s", "accuracy"):
        torch.testing.assert_close(full[term], known[term])


def test_a_reward_stream_that_overflows_z_runs_to_the_end():
    # 200 batches of 50 transitions, rewards drawn from 12 values with N_z = 3: Z is full after a few batches
    shaping = ssrs("shaping.n_z=3", "shaping.update_every=1", "shaping.labelled_batch_size=16")
    rb = shaping.make_replay_buffer(BUFFER, shaping.transforms())
    g = torch.Generator().manual_seed(0)
    outside = steps = 0
    for i in range(200):
        rewards = torch.where(torch.rand(50, generator=g) < 0.1, torch.randint(1, 12, (50,), generator=g) * 10.0, 0.0)
        data = make_batch(rewards=rewards, seed=i)
        shaping.observe(data)
        rb.extend(data)
        outside += int((shaping.reward_set.index_of(rewards) < 0).sum())
        steps += len(shaping.labelled) > 0
        metrics = shaping.update(rb.sample(), step=i)
        assert not metrics or torch.isfinite(metrics["ssrs/loss"])
    assert shaping.reward_set.is_full() and int(shaping.rewards_outside_z) == outside > 0
    assert int(shaping.estimator_updates) == steps > 150  # one step per update once the labelled store had a row
    stored = shaping.labelled["next", "reward"].reshape(-1)
    assert (shaping.reward_set.index_of(stored) > 0).all()


# 2. SORS on Atari: its bounded learned reward reaches the backbone as it is
def test_sors_reward_reaches_the_backbone_unclipped(tmp_path):
    cfg = make_cfg("env=venture", "algo=c51", "shaping=sors", "buffer_size=1000", "batch_size=64")
    assert cfg.reward_scale == "clip"  # the Atari default, which must not touch a learned reward
    run = make_run(cfg, tmp_path)
    data = run.env.rollout(100, break_when_any_done=False)
    run.rb.extend(data)
    batch = run.shaping.post_sample(run.rb.sample())
    read = batch.get(run.backbone.reward_key)
    expected = run.shaping.model.reward(batch["state"], batch["action"]).reshape(read.shape)
    torch.testing.assert_close(read, expected)
    assert (read.abs() < 1).all() and read.unique().numel() > 2  # not signs


# 3. schedules survive a resume
def last_value(run_dir, name):
    rows = list(csv.reader((run_dir / "metrics" / "scalars" / f"{name}.csv").open()))
    return float(rows[-1][1])


RESUME = ["init_random_frames=100", "frames_per_batch=50", "eval_every=300", "eval_episodes=1", "batch_size=32",
          "progress=false", "env.norm_init_steps=200", "utd=0.1", "checkpoint.every=0"]


@pytest.mark.slow
@pytest.mark.parametrize("shaping, counter", [
    (["shaping=sors", "shaping.update_every=200", "shaping.updates=2"], "sors/rounds"),
    (["+experiment=buffer_mode", "shaping.relabel_every=200", "shaping.p_u=0.5", "shaping.threshold=0.5",
      "seed=1"],  # a seed whose runs meet rewards in both halves (seed 0: only after the uninterrupted 600)
     "ssrs/relabel_passes"),
])
def test_a_resumed_run_keeps_its_schedules(tmp_path, shaping, counter):
    whole = make_cfg(*RESUME, *shaping, "total_frames=1200")
    train(whole, tmp_path / "whole")
    first = make_cfg(*RESUME, *shaping, "total_frames=600")
    train(first, tmp_path / "resumed")
    second = make_cfg(*RESUME, *shaping, "total_frames=1200", f"resume={tmp_path / 'resumed'}")
    train(second, tmp_path / "resumed")
    expected = last_value(tmp_path / "whole", counter)
    assert expected >= 4  # 1200 / 200 passes, less the ones before there was anything to learn from
    assert last_value(tmp_path / "resumed", counter) == expected


def test_a_schedule_that_had_to_wait_does_not_catch_up_in_a_burst():
    shaping = ssrs("shaping.mode=buffer", "shaping.relabel_every=100")
    rb = shaping.make_replay_buffer(BUFFER, shaping.transforms())
    unlabelled = make_batch(n=50)
    shaping.observe(unlabelled)
    rb.extend(unlabelled)
    for steps in (100, 200, 300, 400):  # nothing labelled yet: no pass
        shaping.after_extend(rb, steps, 0.1)
        assert "ssrs/relabel_passes" not in shaping.counters()
    labelled = make_batch(rewards=[1.0] * 4, seed=1)
    shaping.observe(labelled)
    rb.extend(labelled)
    passes = []
    for steps in (450, 500, 550, 600):
        shaping.after_extend(rb, steps, 0.2)
        passes.append(shaping.counters()["ssrs/relabel_passes"])
    assert passes == [1.0, 2.0, 2.0, 3.0]  # once now, then on schedule: not one pass per batch until 400 is made up


# 4. adaptive p_u counts the labelled rows in the buffer now
def test_adaptive_p_u_counts_labelled_rows_still_in_a_wrapped_buffer():
    shaping = ssrs("shaping.adaptive_p_u=true")
    rb = shaping.make_replay_buffer(BUFFER, shaping.transforms())
    for data in (make_batch(rewards=[1.0] * 100), make_batch(rewards=[0.0] * 9900, seed=1)):
        shaping.observe(data)
        rb.extend(data)
    assert shaping.after_extend(rb, 10_000, 0.1)["ssrs/p_u"] == pytest.approx(10 * 100 / 10_000)
    later = make_batch(rewards=[0.0] * 40, seed=2)  # overwrites 40 of the 100 labelled rows
    shaping.observe(later)
    rb.extend(later)
    assert len(shaping.labelled) == 100  # the store still has them all ...
    assert shaping.after_extend(rb, 10_080, 0.1)["ssrs/p_u"] == pytest.approx(10 * 60 / 10_000)  # ... the buffer not


# 5. seed streams of different runs do not overlap
def run_streams(seed):
    shaping = ssrs(seed=seed)
    sors = make_shaping(make_cfg("shaping=sors").shaping, None, INFO, -1.0, seed=seed)
    seeds = [g.initial_seed() for g in shaping.generators() + sors.generators()]
    return seeds + [stream_seed(seed, name) for name in ("global", "env", "eval/0", "eval/1")]


def test_seed_streams_are_distinct_within_and_across_runs():
    streams = [s for seed in range(4) for s in run_streams(seed)]
    assert len(set(streams)) == len(streams)
    assert run_streams(0) == run_streams(0)  # and reproducible


# 6. any batch shape
def test_ssrs_loss_accepts_a_batch_of_any_shape(estimator):
    loss = SSRSLoss(estimator)
    estimator.eval()
    td = with_views(make_batch(n=24, rewards=[0.0] * 20 + [1.0, 5.0, 1.0, 5.0]))
    flat, shaped = loss(td), loss(td.reshape(4, 6))
    for term in ("loss_r", "loss_s", "loss_qv", "term_r", "term_s"):
        torch.testing.assert_close(flat[term], shaped[term])
