import pytest
import torch
from omegaconf import OmegaConf
from torchrl.envs.utils import check_env_specs

from ssrs_torchrl.envs import check_base_reward, describe_env, make_env
from test_config import make_cfg


@pytest.fixture(scope="module")
def fetch():
    return make_env(make_cfg().env, seed=0)


def test_fetch_reach_state_and_success(fetch):
    check_env_specs(fetch)
    td = fetch.rollout(60, break_when_any_done=False)
    assert td["state"].dtype == torch.float32 and td["state"].shape == (60, 16)
    # state = [observation, achieved_goal, desired_goal]
    assert torch.equal(td["state"][:, -3:], td["desired_goal"])
    assert torch.equal(td["next", "state"][:, 10:13], td["next", "achieved_goal"])
    assert set(td["next", "reward"].unique().tolist()) <= {-1.0, 0.0}
    assert ("next", "is_success") in td.keys(True)
    assert td["next", "truncated"].sum() == 1  # 50-step episodes
    info = describe_env(fetch)
    assert (info.obs_dim, info.action_dim, info.discrete_actions, info.has_success) == (16, 4, False, True)


def test_eval_env_is_seeded_separately():
    cfg = make_cfg().env
    a = make_env(cfg, seed=0).reset()["desired_goal"]
    b = make_env(cfg, seed=0).reset()["desired_goal"]
    c = make_env(cfg, seed=10_000).reset()["desired_goal"]
    assert torch.equal(a, b) and not torch.equal(a, c)


def test_base_reward_that_never_occurs_is_refused(fetch):
    check_base_reward(fetch, -1.0, steps=50)
    with pytest.raises(ValueError, match="env.base_reward=0.0 never occurred"):
        check_base_reward(fetch, 0.0, steps=50)


def test_unknown_family_is_refused():
    with pytest.raises(ValueError, match="Unknown env family"):
        make_env(OmegaConf.create({"family": "mujoco", "id": "Hopper-v5"}))
