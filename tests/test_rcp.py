import math

import pytest
import torch
from tensordict import TensorDict
from test_config import make_cfg
from torch import nn
from torchrl.envs import ExplorationType, set_exploration_type

from ssrs_torchrl.algos import make_backbone
from ssrs_torchrl.envs import make_env
from ssrs_torchrl.train.config import ConfigError, validate_config
from ssrs_torchrl.train.loop import train
from ssrs_torchrl.train.shaping.rcp import RTG_KEY, TARGET_KEY, EpisodeAssembler, TargetConditioner


def steps(rewards, done_last=True, obs_dim=16):
    n = len(rewards)
    done = torch.zeros(n, 1, dtype=torch.bool)
    done[-1] = done_last
    r = torch.tensor(rewards).reshape(n, 1)
    return TensorDict({"state": torch.randn(n, obs_dim), "action": torch.rand(n, 4) * 2 - 1,
                       ("next", "reward"): r, ("next", "done"): done, ("next", "episode_reward"): r.cumsum(0)}, [n])


def test_return_to_go_matches_hand_computation_across_batches():
    assembler = EpisodeAssembler(gamma=0.5)
    episode = steps([0.0, 1.0, 0.0, 2.0])
    assert assembler(episode[:2]) is None  # the episode is not over: nothing is stored yet
    out = assembler(torch.cat([episode[2:], steps([5.0], done_last=False)]))
    # G_3 = 2, G_2 = 0 + .5·2 = 1, G_1 = 1 + .5·1 = 1.5, G_0 = 0 + .5·1.5 = 0.75
    assert out[RTG_KEY].squeeze(-1).tolist() == [0.75, 1.5, 1.0, 2.0]
    assert len(out) == 4 and assembler.returns[-1] == 3.0  # the unfinished next episode waits


@pytest.fixture(scope="module")
def fetch():
    return make_env(make_cfg("env.norm_init_steps=200").env, seed=0)


def test_advantage_target_and_clipped_weights(fetch):
    bb = make_backbone(fetch, make_cfg("algo=rcp", "algo.variant=A", "algo.beta=0.5", "algo.max_weight=3").algo)
    last = [m for m in bb.loss.value.modules() if isinstance(m, nn.Linear)][-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.fill_(0.5)  # V(s) = 0.5 everywhere
    td = steps([0.0, 1.0, 0.0, 2.0])
    td.set(RTG_KEY, torch.tensor([[0.75], [1.5], [1.0], [2.0]]))
    target, weight, value = bb.loss.targets_and_weights(td)
    assert torch.allclose(target.squeeze(-1), torch.tensor([0.25, 1.0, 0.5, 1.5]))  # A = G − V
    expected = [min(math.exp(a / 0.5), 3.0) for a in (0.25, 1.0, 0.5, 1.5)]
    assert torch.allclose(weight.squeeze(-1), torch.tensor(expected))  # exp(A/β), clipped at max_weight
    assert weight.max() == 3.0
    out = bb.loss(td)
    assert torch.isfinite(out["loss_actor"]) and torch.isfinite(out["loss_value"])
    assert torch.allclose(out["loss_value"], ((torch.tensor([0.75, 1.5, 1.0, 2.0]) - 0.5) ** 2).mean())


def test_return_variant_weights_against_the_batch_mean(fetch):
    bb = make_backbone(fetch, make_cfg("algo=rcp", "algo.beta=2", "algo.max_weight=100").algo)
    td = steps([0.0, 0.0])
    td.set(RTG_KEY, torch.tensor([[1.0], [3.0]]))
    target, weight, value = bb.loss.targets_and_weights(td)
    assert value is None and torch.equal(target, td[RTG_KEY])
    assert torch.allclose(weight.squeeze(-1), torch.tensor([math.exp(-0.5), math.exp(0.5)]))


def test_conditioned_policy_inputs_and_collection_target(fetch):
    bb = make_backbone(fetch, make_cfg("algo=rcp", "algo.target_scale=10").algo)
    conditioner = bb.explore_policy[0]
    assert isinstance(conditioner, TargetConditioner)
    conditioner.set_stats(mu=-20.0, sigma=4.0)
    td = fetch.reset()
    out = bb.explore_policy(td.clone())
    assert out["policy_in"].shape == (17,)  # 16 state features + the target
    c0 = out[TARGET_KEY].item() * 10
    assert -20.0 <= c0 <= -16.0  # drawn above the recent mean: μ + u·σ, u in [0, 1]
    later = td.clone()
    later["step_count"] = torch.tensor([5])
    later["episode_reward"] = torch.tensor([-5.0])
    assert math.isclose(bb.explore_policy(later)[TARGET_KEY].item() * 10, c0 + 5.0, rel_tol=1e-5)  # RCP-R: c − Σr
    evaluated = bb.eval_policy(td.clone())
    assert math.isclose(evaluated[TARGET_KEY].item() * 10, -16.0, rel_tol=1e-5)  # evaluation: μ + σ


def test_weighted_likelihood_trains_the_conditioned_policy(fetch):
    torch.manual_seed(0)
    bb = make_backbone(fetch, make_cfg("algo=rcp", "algo.beta=5", "algo.lr=1e-3").algo)
    # every state twice: once with a high return-to-go and action +0.6, once with a low one and action −0.6,
    # so only the conditioning target can tell which action to take
    n = 64
    state = torch.randn(n // 2, 16, generator=torch.Generator().manual_seed(0)).repeat(2, 1)
    high = torch.arange(n) < n // 2
    action = torch.where(high, 0.6, -0.6).reshape(n, 1).expand(n, 4).clone()
    td = TensorDict({"state": state, "action": action, RTG_KEY: torch.where(high, 10.0, 0.0).reshape(n, 1)}, [n])
    scale = bb.loss.scale

    def mean_action(c):
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            x = TensorDict({"state": state, TARGET_KEY: torch.full((n, 1), c / scale)}, [n])
            return bb.loss.actor(x)["action"].mean().item()

    # the loss is the weighted likelihood, −mean(w · log π(a | s, c)), with c the return-to-go
    target, weight, _ = bb.loss.targets_and_weights(td)
    with torch.no_grad():
        x = td.clone(False).set(TARGET_KEY, target / scale)
        log_prob = bb.loss.actor.get_dist(x).log_prob(action).reshape(weight.shape)
        assert torch.allclose(bb.loss(td)["loss_actor"], -(weight * log_prob).mean(), rtol=1e-5)
    assert abs(mean_action(10.0)) < 0.1 and abs(mean_action(0.0)) < 0.1
    losses = [float(bb.update(td.clone())["train/loss_actor"]) for _ in range(150)]
    assert losses[-1] < losses[0] - 2.0  # it trains on a fixed batch
    assert mean_action(10.0) > 0.45  # conditioned on the high return, the policy takes the high-return action
    assert mean_action(10.0) - mean_action(0.0) > 0.4  # and the target, not the state, decides


def test_rcp_with_ssrs_is_refused():
    with pytest.raises(ConfigError, match="algo=rcp"):
        validate_config(make_cfg("algo=rcp", "shaping=ssrs"))


TINY = ["algo=rcp", "shaping=none", "init_random_frames=100", "eval_episodes=1", "batch_size=32",
        "progress=false", "logger=csv"]


def read_scalar(path):
    import csv

    return [(int(step), float(value)) for step, value in csv.reader(path.open())]


@pytest.mark.slow
@pytest.mark.parametrize("env, variant", [("fetch_reach", "R"), ("fetch_reach", "A"), ("seaquest", "R"), ("seaquest", "A")])
def test_rcp_trains_on_fetch_and_atari(tmp_path, env, variant):
    # RCP stores an episode only when it ends: 50 steps on Fetch; a random Seaquest episode lasts ~300-700
    # steps, so the Atari runs get 1000 (Venture's or Hero's random episodes may outlast that: nothing to train on)
    frames = 300 if env == "fetch_reach" else 1000
    extra = (["env.eval_max_steps=100", "frames_per_batch=100", "utd=0.2"] if env != "fetch_reach"
             else ["env.norm_init_steps=200"])
    summary = train(make_cfg(f"env={env}", f"algo.variant={variant}", *TINY, f"total_frames={frames}",
                             f"eval_every={frames}", *extra), tmp_path)
    assert summary["algo"] == "rcp" and summary["env_steps"] == frames
    assert math.isfinite(summary["best_eval_return"])
    assert summary["updates"] > 0, "no episode was stored, so the policy never trained"
    train_dir = tmp_path / "metrics" / "scalars" / "train"
    losses = {p.stem: read_scalar(p) for p in train_dir.glob("loss_*.csv")}
    assert set(losses) == {"loss_actor"} | ({"loss_value"} if variant == "A" else set())
    assert all(math.isfinite(v) for rows in losses.values() for _, v in rows)
