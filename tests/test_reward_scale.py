import torch
from conftest import make_batch, set_constant_logits
from omegaconf import OmegaConf

from ssrs_torchrl.ssrs.relabel import SSRSRelabel
from ssrs_torchrl.train.loop import make_replay_buffer, make_reward_scale

REWARDS = [0.0] * 8 + [200.0, -20.0, 200.0, 5.0]


def buffer(estimator, mode, factor=0.01):
    cfg = OmegaConf.create({"reward_scale": mode, "reward_scale_factor": factor, "buffer_size": 100, "batch_size": 64})
    estimator.reward_set.update(torch.tensor(REWARDS))
    relabel = SSRSRelabel(estimator, p_u=1.0, seed=0)
    rb = make_replay_buffer(cfg, [relabel] + make_reward_scale(cfg, ("next", "reward")))
    rb.extend(make_batch(rewards=REWARDS))
    return rb


def test_clip_takes_the_sign_after_shaping_and_keeps_raw_rewards(estimator):
    set_constant_logits(estimator, [0.0, 10.0, 0.0])  # shapes unlabelled rows to z[1] = 1
    rb = buffer(estimator, "clip")
    s = rb.sample()
    raw = s["next", "reward_env"]
    assert torch.equal(s["next", "reward"], torch.where(raw == 0, torch.ones_like(raw), raw.sign()))
    assert set(raw.unique().tolist()) <= set(REWARDS)  # the env reward beside it stays raw
    assert rb.storage[:12]["next", "reward"].squeeze(-1).tolist() == REWARDS
    assert estimator.reward_set.values[estimator.reward_set.mask].tolist() == [0.0, 1.0, 5.0]


def test_scale_multiplies_and_none_passes_through(estimator):
    set_constant_logits(estimator, [10.0, 0.0, 0.0])  # nothing shaped
    s = buffer(estimator, "scale", 0.01).sample()
    assert torch.allclose(s["next", "reward"], 0.01 * s["next", "reward_env"])
    s = buffer(estimator, "none").sample()
    assert torch.equal(s["next", "reward"], s["next", "reward_env"])
