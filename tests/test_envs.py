import pytest
import torch
from omegaconf import OmegaConf
from test_config import make_cfg
from torchrl.envs.utils import check_env_specs

from ssrs_torchrl.envs import check_base_reward, describe_env, make_env, obs_norm_stats


@pytest.fixture(scope="module")
def fetch():
    return make_env(make_cfg("env.normalize_obs=false").env, seed=0)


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
    with pytest.raises(ValueError, match="env.base_reward=5.0 never occurred"):
        check_base_reward(fetch, 5.0, steps=50)


def test_an_env_without_a_builder_is_refused_with_the_fix():
    with pytest.raises(ValueError, match="has no _registry_.builder"):
        make_env(OmegaConf.create({"name": "hopper", "family": "mujoco", "id": "Hopper-v5"}))
    with pytest.raises(ValueError, match="cannot load 'ssrs_torchrl.envs:make_mujoco_env'"):
        make_env(OmegaConf.create({"name": "hopper", "id": "Hopper-v5",
                                   "_registry_": {"builder": "ssrs_torchrl.envs:make_mujoco_env"}}))


def test_normalised_state_uses_the_training_env_statistics():
    cfg = make_cfg("env.norm_init_steps=500").env
    env = make_env(cfg, seed=0)
    stats = obs_norm_stats(env)
    torch.manual_seed(0)  # random actions come from torch's global generator
    raw = make_env(make_cfg("env.normalize_obs=false").env, seed=3).rollout(100, break_when_any_done=False)
    assert (stats["scale"] >= 1e-2).all()  # near-constant features are not blown up
    eval_env = make_env(cfg, seed=3, obs_stats=stats)
    assert torch.equal(obs_norm_stats(eval_env)["loc"], stats["loc"])
    torch.manual_seed(0)
    td = eval_env.rollout(100, break_when_any_done=False)
    assert torch.allclose(td["state"], (raw["state"] - stats["loc"]) / stats["scale"], atol=1e-4)
    assert torch.equal(td["desired_goal"], raw["desired_goal"])  # the raw goal keys stay raw


def test_cached_statistics_change_nothing_but_the_time(tmp_path, monkeypatch):
    """Computed (cache miss) or read back (hit), the statistics and every other random stream are the same;
    a corrupted entry is recomputed; SSRS_TORCHRL_CACHE=off writes nothing."""
    monkeypatch.setenv("SSRS_TORCHRL_CACHE", str(tmp_path))
    cfg = make_cfg("env.norm_init_steps=300").env

    def run():
        torch.manual_seed(0)
        env = make_env(cfg, seed=5)
        td = env.rollout(60, break_when_any_done=False)  # random actions: torch's global generator
        return obs_norm_stats(env), td["state"], torch.rand(3)

    miss = run()
    (entry,) = (tmp_path / "obs_stats").iterdir()
    hit = run()
    entry.write_bytes(b"not a tensor file")
    recomputed = run()
    for other in (hit, recomputed):
        assert all(torch.equal(miss[0][k], other[0][k]) for k in ("loc", "scale"))
        assert torch.equal(miss[1], other[1]) and torch.equal(miss[2], other[2])
    assert torch.load(entry, weights_only=True)["loc"].shape == miss[0]["loc"].shape  # rewritten whole
    assert not torch.equal(obs_norm_stats(make_env(cfg, seed=6))["loc"], miss[0]["loc"])  # per seed
    off = tmp_path / "off"
    monkeypatch.setenv("SSRS_TORCHRL_CACHE", "off")
    monkeypatch.setenv("XDG_CACHE_HOME", str(off))
    make_env(cfg, seed=5)
    assert not off.exists()


def test_statistics_from_raw_gymnasium_steps_match_torchrls_pipeline():
    """The statistics' random steps go straight to gymnasium (twice as fast) and through the env's own
    transforms in one batch: each state is the one torchrl's step pipeline makes of that observation
    (dtype, key order, reset observations included), and the statistics are their mean and floored std."""
    import copy

    from tensordict import TensorDict

    from ssrs_torchrl.envs import _raw_random_states, random_obs_stats
    from ssrs_torchrl.registry import build
    from ssrs_torchrl.seeding import stream_seed

    cfg = make_cfg("env.norm_init_steps=120").env
    states = _raw_random_states(build(cfg, "env", cfg), 120, 7)  # 50-step episodes: two resets inside
    env = build(cfg, "env", cfg)
    raw = env.base_env._env
    space = copy.deepcopy(raw.action_space)
    space.seed(7)
    obs, _ = raw.reset(seed=7)
    expected = []
    for _ in range(120):
        td = TensorDict(env.base_env.read_obs(obs), [])  # torchrl's own per-step conversion
        expected.append(env.transform(td)["state"])
        obs, _, terminated, truncated, _ = raw.step(space.sample())
        if terminated or truncated:
            obs, _ = raw.reset()
    assert states.dtype == torch.float32 and torch.equal(states, torch.stack(expected))
    stats_states = _raw_random_states(build(cfg, "env", cfg), 120, stream_seed(0, "obs_stats"))
    stats = random_obs_stats(cfg, seed=0)
    assert torch.equal(stats["loc"], stats_states.mean(0))
    assert torch.equal(stats["scale"], stats_states.std(0).clamp_min(1e-2))


def test_atari_ram_env_is_scaled_and_skips_four_frames():
    cfg = OmegaConf.create({"id": "ALE/Venture-v5", "frame_skip": 4, "sticky_actions": 0.25,
                            "_registry_": {"builder": "ssrs_torchrl.envs:make_atari_env"}})
    env = make_env(cfg, seed=0)
    td = env.rollout(20)
    assert td["state"].shape == (20, 128) and td["state"].dtype == torch.float32
    assert td["state"].min() >= 0.0 and td["state"].max() <= 1.0
    assert torch.allclose(td["state"], td["observation"].float() / 255)
    assert env.base_env._env.unwrapped._frameskip == 4  # not torchrl's default of 1
    info = describe_env(env, frame_skip=4)
    assert info.discrete_actions and info.action_dim == 18 and not info.has_success


def test_atari_v4_semantics_play_without_sticky_actions_and_draw_the_frame_skip_from_its_range():
    import gymnasium as gym
    import numpy as np

    from ssrs_torchrl.envs import gym_envs, make_eval_env

    cfg = make_cfg("env=hero", "algo=c51", "env.sticky_actions=0", "env.frame_skip=[2,5]").env

    def play(seed):
        torch.manual_seed(0)  # the same random actions
        env = make_env(cfg, seed=seed)
        ale = gym_envs(env)[0].unwrapped
        frames = []  # the emulator's frame counter after each step (torchrl calls back after all but the last)
        td = env.rollout(300, callback=lambda *_: frames.append(ale.ale.getEpisodeFrameNumber()),
                         break_when_any_done=False)
        assert not td["next", "done"].any()  # one episode, so each step's frames are a difference of the counter
        return env, ale, td, np.diff(frames)

    env, ale, td, skips = play(0)
    # ale-py 0.12's own Hero-v4 id carries the same two values (it has no -ram id: hence ALE/Hero-v5 given them)
    v4 = gym.spec("Hero-v4").kwargs
    assert ale.ale.getFloat("repeat_action_probability") == v4["repeat_action_probability"] == 0.0
    assert ale._frameskip == v4["frameskip"] == (2, 5)
    assert set(skips.tolist()) == {2, 3, 4}  # high is exclusive: never 5, and every value of the range occurs
    assert abs(skips.mean() - 3.0) < 0.2  # uniform draws: summary.frames counts env steps x 3
    assert td["state"].shape == (300, 128) and env.action_spec == make_env(make_cfg("env=hero").env).action_spec
    # the draws come from the env's seed: a run is reproducible, and its paired arm meets the same skips
    assert np.array_equal(play(0)[3], skips) and not np.array_equal(play(1)[3], skips)
    eval_env = make_eval_env(cfg, envs=3)  # evaluation's copies (one vector env) play the same semantics
    assert [g.unwrapped._frameskip for g in gym_envs(eval_env)] == [(2, 5)] * 3
    assert {g.unwrapped.ale.getFloat("repeat_action_probability") for g in gym_envs(eval_env)} == {0.0}
