"""The oracle test bed: sparse tasks and their dense twins, the oracle rank correlation, potential-based SSRS."""
import pytest
import torch
from conftest import make_batch
from tensordict import TensorDict
from test_config import make_cfg

from ssrs_torchrl.envs import make_env
from ssrs_torchrl.ssrs.diagnostics import oracle_reward, rank_correlation
from ssrs_torchrl.ssrs.estimator import RewardEstimator, RewardSet
from ssrs_torchrl.train.config import ConfigError, validate_config
from ssrs_torchrl.train.shaping.potential import PotentialShaping, state_potential


def _steer(env, steps: int):
    """A trajectory a P controller steers towards the goal (PointMaze: reaches it), with the success and reward seen."""
    td, seen = env.reset(), []
    for _ in range(steps):
        err = td["desired_goal"] - td["achieved_goal"]
        td["action"] = (3 * err - 0.5 * td["observation"][2:4]).clamp(-1, 1)
        td = env.step(td)
        seen.append((float(td["next", "is_success"]), float(td["next", "reward"]), td["next", "achieved_goal"].clone()))
        td = td["next"]
    return seen


@pytest.mark.parametrize("maze", ["umaze", "medium"])
def test_the_sparse_and_dense_twin_report_the_same_success_on_the_same_trajectory(maze):
    sparse = _steer(make_env(make_cfg(f"env=pointmaze_{maze}", "env.normalize_obs=false").env, seed=0), 300)
    dense = _steer(make_env(make_cfg(f"env=pointmaze_{maze}_dense", "env.normalize_obs=false").env, seed=0), 300)
    assert all(torch.equal(a[2], b[2]) for a, b in zip(sparse, dense))  # the same trajectory...
    assert [s for s, _, _ in sparse] == [s for s, _, _ in dense]  # ... scored alike
    if maze == "umaze":
        assert sum(s for s, _, _ in sparse) > 100  # precondition: the goal is reached and held
    assert all((r == 1.0) == (s == 1.0) for s, r, _ in sparse)  # sparse: rewarded exactly where successful
    assert all(0 < r <= 1 for _, r, _ in dense)  # dense: exp(-distance)


def test_fetch_push_and_its_dense_twin_report_the_same_success_on_the_same_trajectory():
    def play(env_name):
        env = make_env(make_cfg(f"env={env_name}", "env.normalize_obs=false").env, seed=26)
        actions = torch.Generator().manual_seed(0)
        td, seen = env.reset(), []
        for _ in range(50):  # one episode of random pushes
            td["action"] = torch.rand(env.action_spec.shape, generator=actions) * 2 - 1
            nxt = env.step(td)["next"]
            seen.append((float(nxt["is_success"]), float(nxt["reward"]), nxt["achieved_goal"], nxt["desired_goal"]))
            td = nxt
        return seen

    sparse, dense = play("fetch_push"), play("fetch_push_dense")
    assert all(torch.equal(a[2], b[2]) for a, b in zip(sparse, dense))  # the same trajectory...
    assert [s for s, *_ in sparse] == [s for s, *_ in dense]  # ... scored alike
    assert 0 < sum(s for s, *_ in sparse) < 50  # precondition: the block starts at the goal, then is pushed off
    assert all(r == s - 1 for s, r, *_ in sparse)  # sparse: 0 where successful, else -1
    for _, r, achieved, desired in dense:  # dense: -distance(block, goal)
        assert r == pytest.approx(-float((achieved - desired).norm()), abs=1e-5)


def test_a_dense_twin_is_refused_by_ssrs_naming_its_sparse_task():
    with pytest.raises(ConfigError, match=r"env=pointmaze_medium_dense is dense.*use env=pointmaze_medium"):
        validate_config(make_cfg("env=pointmaze_medium_dense", "shaping=ssrs"))
    with pytest.raises(ConfigError, match=r"use env=fetch_push,"):
        validate_config(make_cfg("env=fetch_push_dense", "shaping=ssrs_potential"))
    validate_config(make_cfg("env=pointmaze_medium_dense", "shaping=none"))
    validate_config(make_cfg("env=pointmaze_medium", "shaping=her"))
    cfg = make_cfg("env=pointmaze_umaze")
    assert cfg.env.dense_twin == "pointmaze_umaze_dense"
    assert make_cfg(f"env={cfg.env.dense_twin}").env.sparse_twin == "pointmaze_umaze"


def test_rank_correlation_and_the_oracle_on_a_hand_built_rollout():
    goal = torch.zeros(5, 2)
    distance = torch.tensor([3.0, 1.0, 2.0, 0.0, 4.0])
    rollout = TensorDict({"desired_goal": goal, ("next", "achieved_goal"): torch.stack([distance, torch.zeros(5)], -1)}, [5])
    oracle = oracle_reward(rollout)
    torch.testing.assert_close(oracle, -distance)
    assert rank_correlation(torch.tensor([0.1, 0.7, 0.4, 0.9, 0.0]), oracle) == pytest.approx(1.0)  # closer: higher
    assert rank_correlation(distance, oracle) == pytest.approx(-1.0)
    # ties: ranks of x = [1, 2.5, 2.5, 4, 5] against y = [1..5]: Σd² = 0.5, n = 5, tie-corrected Pearson of the ranks
    x, y = torch.tensor([0.0, 1.0, 1.0, 2.0, 3.0]), torch.arange(5.0)
    rx = torch.tensor([1.0, 2.5, 2.5, 4.0, 5.0]) - 3
    ry = torch.arange(1.0, 6.0) - 3
    assert rank_correlation(x, y) == pytest.approx(float((rx * ry).sum() / (rx.norm() * ry.norm())))  # 0.9747
    assert rank_correlation(x, y) == pytest.approx(0.97468, abs=1e-4)
    assert oracle_reward(TensorDict({"state": torch.zeros(3, 2)}, [3])) is None  # no goal keys: no oracle


def _estimator_with_known_potential():
    """Z = {0, 1} and R_V(s) = (1 − σ(s_0), σ(s_0)): Φ(s) = σ(s_0)."""
    z = RewardSet(2, base_reward=0.0)
    z.update(torch.tensor([1.0]))
    est = RewardEstimator(4, 2, z).eval()
    head = torch.nn.Linear(4, 2)
    with torch.no_grad():
        head.weight.zero_()
        head.bias.zero_()
        head.weight[1, 0] = 1.0
    est.net.v_head = head
    return est


def test_potential_bonus_against_a_hand_computation():
    est = _estimator_with_known_potential()
    td = make_batch(6, rewards=[0.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    td["next", "terminated"] = torch.tensor([0, 0, 1, 0, 1, 0], dtype=torch.bool).unsqueeze(-1)
    out = PotentialShaping(est, gamma=0.9, scale=2.0)(td.clone())
    phi, phi_next = 2 * torch.sigmoid(td["state"][:, 0]), 2 * torch.sigmoid(td["next", "state"][:, 0])
    expected = 0.9 * phi_next * (1 - td["next", "terminated"].squeeze(-1).float()) - phi
    torch.testing.assert_close(out["next", "potential_bonus"].squeeze(-1), expected)
    torch.testing.assert_close(out["next", "reward"], td["next", "reward"] + expected.unsqueeze(-1))
    torch.testing.assert_close(out["next", "reward_env"], td["next", "reward"])  # the env reward is kept
    torch.testing.assert_close(state_potential(est, td["state"]), phi / 2)
    z0 = RewardEstimator(4, 2, RewardSet(2, base_reward=0.0)).eval()  # Z = {r0}: no potential at all
    assert (PotentialShaping(z0, gamma=0.9)(td.clone())["next", "potential_bonus"] == 0).all()


@pytest.mark.parametrize("terminated", [True, False])
def test_the_discounted_bonus_of_an_episode_telescopes(terminated):
    est, gamma, steps = _estimator_with_known_potential(), 0.95, 12
    states = torch.randn(steps + 1, 4, generator=torch.Generator().manual_seed(3))
    ends = torch.zeros(steps, 1, dtype=torch.bool)
    ends[-1] = terminated  # terminated at the last step, or cut by a time limit (truncation: Φ(s_T) still counts)
    td = TensorDict({"state": states[:-1], "action": torch.zeros(steps, 2), ("next", "state"): states[1:],
                     ("next", "reward"): torch.zeros(steps, 1), ("next", "terminated"): ends}, [steps])
    f = PotentialShaping(est, gamma=gamma)(td)["next", "potential_bonus"].squeeze(-1)
    discounted = (gamma ** torch.arange(steps) * f).sum()
    phi = torch.sigmoid(states[:, 0])
    expected = (0.0 if terminated else gamma ** steps * phi[-1]) - phi[0]
    torch.testing.assert_close(discounted, torch.as_tensor(expected, dtype=discounted.dtype))


def test_potential_shaping_refuses_what_does_not_apply():
    with pytest.raises(ConfigError, match="reward_scale=none"):
        validate_config(make_cfg("env=venture", "algo=c51", "shaping=ssrs_potential"))
    with pytest.raises(ConfigError, match="do not apply"):
        validate_config(make_cfg("shaping=ssrs_potential", "shaping.mode=buffer"))
    cfg = make_cfg("shaping=ssrs_potential", "algo=sac")
    validate_config(cfg)
    assert cfg.shaping.gamma == cfg.algo.gamma  # F discounts as the backbone does


@pytest.mark.slow
@pytest.mark.parametrize("shaping, metric", [("ssrs_potential", "ssrs/oracle_rank_corr"), ("sors", "sors/oracle_rank_corr")])
def test_a_pointmaze_run_logs_how_its_learned_reward_ranks_against_the_dense_twin(tmp_path, shaping, metric):
    import math

    from ssrs_torchrl.train.loop import train

    overrides = ["env=pointmaze_umaze", f"shaping={shaping}", "total_frames=1800", "init_random_frames=900", "eval_every=900",
                 "eval_episodes=2", "batch_size=32", "progress=false", "env.norm_init_steps=200", "seed=1"]
    overrides += ["shaping.update_every=2"] if shaping == "ssrs_potential" else ["shaping.update_every=300"]
    summary = train(make_cfg(*overrides), tmp_path)
    last = summary["eval_history"][-1]
    assert metric in last and -1 <= last[metric] <= 1 and math.isfinite(last[metric])
    rows = (tmp_path / "metrics" / "scalars" / f"{metric}.csv").read_text().split()
    assert len(rows) == 2  # logged at each evaluation (seed 1 meets a reward in its random phase)
    if shaping == "ssrs_potential":
        bonus = (tmp_path / "metrics" / "scalars" / "ssrs" / "potential_bonus_abs.csv").read_text().split()
        assert float(bonus[-1].split(",")[1]) > 0  # the estimator met a reward and shaped every sampled row
