import pytest
import torch
from test_config import make_cfg

from ssrs_torchrl.envs import describe_env, make_env, obs_norm_stats
from ssrs_torchrl.train.config import ConfigError, validate_config
from ssrs_torchrl.train.shaping import ShapingContext
from ssrs_torchrl.train.shaping.her import HERShaping


@pytest.fixture(scope="module")
def setup():
    cfg = make_cfg("shaping=her", "env.norm_init_steps=200", "shaping.her_ratio=1.0", "batch_size=256")
    env = make_env(cfg.env, seed=0)
    her = HERShaping(cfg.shaping, ShapingContext(describe_env(env), base_reward=-1.0, env=env))
    rb = her.make_replay_buffer(cfg, [])
    torch.manual_seed(0)
    data = env.rollout(500, break_when_any_done=False)
    rb.extend(data)
    return env, her, rb, data


def test_relabelled_goals_get_the_env_success_reward(setup):
    env, her, rb, data = setup
    batch = her.post_sample(rb.sample())
    stored_goals = set(map(tuple, data["desired_goal"].tolist()))
    relabelled = torch.tensor([tuple(g) not in stored_goals for g in batch["desired_goal"].tolist()])
    assert relabelled.float().mean() > 0.9  # her_ratio = 1: goals come from achieved ones
    # the reward is the env's own rule on the new goal: 0 within 5 cm of the achieved goal after the step
    dist = (batch["next", "achieved_goal"] - batch["desired_goal"]).norm(dim=-1)
    expected = -(dist > 0.05).float()
    assert torch.equal(batch["next", "reward"].squeeze(-1), expected)
    assert (batch["next", "reward"] == 0).float().mean() > 0.05  # hindsight creates successes
    assert torch.equal(batch["desired_goal"], batch["next", "desired_goal"])


def test_state_is_rebuilt_from_the_relabelled_goal(setup):
    env, her, rb, _ = setup
    batch = her.post_sample(rb.sample())
    stats = obs_norm_stats(env)
    raw = torch.cat([batch["observation"], batch["achieved_goal"], batch["desired_goal"]], -1)
    assert torch.allclose(batch["state"], (raw - stats["loc"]) / stats["scale"], atol=1e-5)
    assert torch.allclose(batch["state"][:, -3:] * stats["scale"][-3:] + stats["loc"][-3:], batch["desired_goal"], atol=1e-5)


def test_her_needs_a_goal_conditioned_env():
    with pytest.raises(ConfigError, match="shaping=her needs an env of the fetch or maze family.*relabels goals"):
        validate_config(make_cfg("shaping=her", "env=venture", "algo=c51"))
    with pytest.raises(ConfigError, match="shaping.her_ratio"):
        validate_config(make_cfg("shaping=her", "shaping.her_ratio=1.5"))


def test_her_samples_after_its_buffer_wrapped_around():
    """torchrl 0.14.1's HERReplayBuffer raised on the first sample after a second wrapping write (its episode
    cache key compares tensor cursors with !=): a HER run died just past buffer_size env steps. Ours samples
    on, and its relabelled goals still come from the rows the buffer holds now."""
    cfg = make_cfg("shaping=her", "env.norm_init_steps=200", "shaping.her_ratio=1.0", "batch_size=64",
                   "buffer_size=120")
    env = make_env(cfg.env, seed=0)
    her = HERShaping(cfg.shaping, ShapingContext(describe_env(env), base_reward=-1.0, env=env))
    rb = her.make_replay_buffer(cfg, [])
    torch.manual_seed(0)
    data = env.rollout(400, break_when_any_done=False)
    for start in range(0, 400, 50):  # the collector's 50-step batches: the buffer wraps from the third on
        rb.extend(data[start:start + 50])
        batch = rb.sample()
    held = set(map(tuple, rb[:]["next", "achieved_goal"].tolist()))
    assert len(rb) == 120 and batch.shape == (64,)
    assert all(tuple(g) in held for g in batch["desired_goal"].tolist())  # goals achieved in the stored rows
