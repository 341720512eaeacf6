import math

import pytest
import torch
from tensordict import TensorDict
from test_config import make_cfg
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.envs import TransformedEnv
from torchrl.testing.mocking_classes import ContinuousActionVecMockEnv

from ssrs_torchrl.train.loop import train
from ssrs_torchrl.train.shaping.sors import RewardEnsemble, SORSReward, TrajectoryStore, ranking_loss


def episode(rewards, obs_dim=3, seed=0):
    g = torch.Generator().manual_seed(seed)
    n = len(rewards)
    done = torch.zeros(n, 1, dtype=torch.bool)
    done[-1] = True
    return TensorDict({"state": torch.randn(n, obs_dim, generator=g), "action": torch.randn(n, 2, generator=g),
                       ("next", "reward"): torch.tensor(rewards).reshape(n, 1), ("next", "done"): done}, [n])


def test_ranking_loss_matches_hand_computation():
    # trajectory i: predicted rewards (0.2, 0.3), return 1; trajectory j: (0.1, -0.4), return 0
    sums_i, sums_j = torch.tensor([[0.5]]), torch.tensor([[-0.3]])
    expected = -math.log(1 / (1 + math.exp(-(0.5 - (-0.3)))))  # −log σ(R_i − R_j), y = 1
    assert torch.allclose(ranking_loss(sums_i, sums_j, torch.tensor([1.0]), torch.tensor([0.0])), torch.tensor(expected))
    # reversed preference: y = 0
    expected_rev = -math.log(1 - 1 / (1 + math.exp(-0.8)))
    assert torch.allclose(ranking_loss(sums_i, sums_j, torch.tensor([0.0]), torch.tensor([1.0])), torch.tensor(expected_rev))
    # a tie: target ½ -> −½ log σ(d) − ½ log σ(−d); skipped with ties="skip"
    tie = 0.5 * expected + 0.5 * expected_rev
    assert torch.allclose(ranking_loss(sums_i, sums_j, torch.tensor([2.0]), torch.tensor([2.0])), torch.tensor(tie))
    assert ranking_loss(sums_i, sums_j, torch.tensor([2.0]), torch.tensor([2.0]), ties="skip").item() == 0.0


def test_store_splits_episodes_across_batches_and_keeps_returns():
    store = TrajectoryStore(capacity=2)
    a, b, c = episode([0.0, 1.0, 0.0]), episode([0.0, 0.0]), episode([5.0])
    data = torch.cat([a, b[:1]])
    store.add(data)  # a complete, b half-way
    assert len(store) == 1 and store.returns == [1.0]
    store.add(torch.cat([b[1:], c]))
    assert store.returns == [0.0, 5.0]  # capacity 2: the oldest went
    assert [len(r) for r in store.rows] == [2, 1]
    assert torch.equal(store.rows[0]["state"], b["state"])


def test_store_and_ensemble_state_round_trip():
    store = TrajectoryStore()
    store.add(torch.cat([episode([0.0, 1.0]), episode([0.0, 0.0, 0.0], seed=1)]))
    other = TrajectoryStore()
    other.load_state_dict(store.state_dict())
    assert other.returns == store.returns and all(torch.equal(x["state"], y["state"]) for x, y in zip(other.rows, store.rows))
    model, twin = RewardEnsemble(3, 2, members=4), RewardEnsemble(3, 2, members=4)
    twin.load_state_dict(model.state_dict())
    x, act = torch.randn(5, 3), torch.randn(5, 2)
    assert model(x, act).shape == (4, 5)
    assert torch.equal(model.reward(x, act), twin.reward(x, act))
    assert not torch.allclose(model(x, act)[0], model(x, act)[1])  # members differ


def test_learned_reward_replaces_the_env_reward_in_sampled_batches():
    model = RewardEnsemble(3, 2)
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(100), batch_size=16)
    rb.append_transform(SORSReward(model))
    data = torch.cat([episode([0.0] * 9 + [1.0]), episode([0.0] * 10, seed=1)])
    rb.extend(data)
    sample = rb.sample()
    assert torch.allclose(sample["next", "reward"], model.reward(sample["state"], sample["action"]))
    assert set(sample["next", "reward_env"].unique().tolist()) <= {0.0, 1.0}
    assert torch.equal(rb.storage[:20]["next", "reward"], data["next", "reward"])  # storage keeps env rewards
    assert model.training  # not switched by the buffer
    with pytest.raises(ValueError, match="cannot be attached to an env"):
        TransformedEnv(ContinuousActionVecMockEnv(), SORSReward(model))


def test_training_ranks_the_rewarded_trajectory_higher():
    from omegaconf import OmegaConf

    from ssrs_torchrl.envs import EnvInfo
    from ssrs_torchrl.train.shaping import ShapingContext
    from ssrs_torchrl.train.shaping.sors import SORSShaping

    torch.manual_seed(0)
    cfg = OmegaConf.create({"ensemble": 2, "hidden": [32], "lr": 3e-3, "trajectories": 50, "update_every": 10,
                            "updates": 10, "pairs": 8, "ties": "half"})
    sors = SORSShaping(cfg, ShapingContext(EnvInfo(3, 2, False, False, 1), base_reward=0.0))
    good = [episode([0.0, 0.0, 1.0], seed=s) for s in range(5)]
    for e in good:
        e["state"][:, 0] = 2.0  # rewarded trajectories visit states with a large first feature
    bad = [episode([0.0, 0.0, 0.0], seed=10 + s) for s in range(5)]
    good_rows, bad_rows = torch.cat(good), torch.cat(bad)

    def learned(rows):
        return sors.model.reward(rows["state"], rows["action"]).mean().item()

    r_good_before, r_bad_before = learned(good_rows), learned(bad_rows)
    sors.observe(torch.cat(good + bad))
    assert sors.after_extend(None, 9, 0.0) == {}  # before P_r = 10 env steps: no round
    rounds, counts = [], []
    for steps in (10, 20, 25, 30, 40, 50):
        rounds.append(sors.after_extend(None, steps, 0.0))
        counts.append(sors.counters()["sors/rounds"])
    assert rounds[2] == {}  # 25 < 30: not due
    logged = [m for m in rounds if m]
    assert counts == [1.0, 2.0, 2.0, 3.0, 4.0, 5.0] and int(sors.rounds) == 5
    assert all(m["sors/trajectories"] == 10.0 for m in logged)
    # the ranking loss falls (ties keep a floor of ln 2 per member on their pairs) ...
    assert logged[-1]["sors/loss"] < 0.7 * logged[0]["sors/loss"]
    # ... because the learned reward moved toward the higher-return trajectories
    r_good, r_bad = learned(good_rows), learned(bad_rows)
    assert r_good > r_good_before + 0.2 and r_good > r_bad + 0.4
    assert r_good - r_bad > (r_good_before - r_bad_before) + 0.4


TINY = ["total_frames=300", "init_random_frames=100", "eval_every=300", "eval_episodes=1", "batch_size=32",
        "progress=false", "logger=csv", "shaping=sors", "shaping.update_every=100", "shaping.updates=3"]


def read_scalar(path):
    import csv

    return [(int(step), float(value)) for step, value in csv.reader(path.open())]


@pytest.mark.slow
@pytest.mark.parametrize("env, algo", [("fetch_reach", "ddpg"), ("fetch_reach", "sac"), ("seaquest", "c51")])
def test_sors_trains_with_each_backbone(tmp_path, env, algo):
    # a round needs two complete stored trajectories: random Seaquest episodes last ~300-700 steps, so it gets
    # 2500, at a low UTD to keep it cheap (Venture's random episodes run for thousands of steps: no round there)
    frames = 2500 if env == "seaquest" else 300
    extra = (["env.eval_max_steps=100", f"total_frames={frames}", f"eval_every={frames}", "frames_per_batch=100", "utd=0.05"]
             if env == "seaquest" else ["env.norm_init_steps=200"])
    summary = train(make_cfg(f"env={env}", f"algo={algo}", *TINY, *extra), tmp_path)
    assert summary["shaping"] == "sors" and summary["env_steps"] == frames
    assert math.isfinite(summary["best_eval_return"])
    scalars = tmp_path / "metrics" / "scalars"
    assert (scalars / "sors" / "rounds.csv").exists(), "no ranking round ran: the reward model never trained"
    rounds = read_scalar(scalars / "sors" / "rounds.csv")
    if env == "fetch_reach":  # 50-step episodes: two stored by env step 100, then one round per 100 steps
        assert rounds == [(100, 1.0), (200, 2.0), (300, 3.0)]
    else:
        assert rounds and [r for _, r in rounds] == [float(k) for k in range(1, len(rounds) + 1)]
        assert all(b - a >= 100 for (a, _), (b, _) in zip(rounds, rounds[1:]))  # on schedule, no burst
    assert all(math.isfinite(v) for _, v in read_scalar(scalars / "sors" / "loss.csv"))
    assert read_scalar(scalars / "sors" / "trajectories.csv")[-1][1] >= 2
