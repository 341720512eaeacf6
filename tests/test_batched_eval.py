"""Evaluation with the episodes side by side: the same episodes, returns and transitions as one at a time,
whichever number of copies plays them, with the episodes that end early no longer counted."""
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tensordict.nn import TensorDictModule
from torchrl.envs import GymEnv, RenameTransform, TransformedEnv

from ssrs_torchrl import registry
from ssrs_torchrl.envs import gym_base, gym_envs, make_env, make_eval_env
from ssrs_torchrl.train.loop import episode_returns, episode_successes, evaluate

CONF = Path(__file__).resolve().parents[1] / "conf"
EPISODES, MAX_STEPS = 5, 120


def make_cartpole(cfg, *, device="cpu", copies=None):
    """A builder for env._registry_.builder: CartPole, whose episodes end at different steps; with
    ``copies``, in one vector env as the project's builders make them."""
    return TransformedEnv(gym_base("CartPole-v1", copies=copies, device=device),
                          RenameTransform(["observation"], ["state"]))


def make_cartpole_singly(cfg, *, device="cpu"):
    """A builder that knows nothing of copies, as a user's may: its eval env is a SerialEnv of them."""
    return TransformedEnv(GymEnv("CartPole-v1", device=device), RenameTransform(["observation"], ["state"]))


def cartpole(builder):
    return OmegaConf.create({"name": "cartpole", "family": "test", "id": "CartPole-v1", "normalize_obs": False,
                             "_registry_": {"builder": f"{__name__}:{builder}"}})


CARTPOLE = cartpole("make_cartpole")


@pytest.fixture(autouse=True)
def trust_this_module():
    """The builders above live beside no config directory of ours: trust them as a user's method is trusted,
    by passing this directory as a search path (``hydra.searchpath=[file://...]``)."""
    registry.allow_search_paths([f"file://{Path(__file__).resolve().parent}"])
    yield
    registry.allow_search_paths([])


def lean(state):  # a fixed deterministic policy that keeps the pole up for a while: varied episode lengths
    push = (state[..., 2] > 0).long()
    return torch.nn.functional.one_hot(push, 2)


POLICY = TensorDictModule(lean, in_keys=["state"], out_keys=["action"])


def run_eval(env, **kwargs):
    metrics, rollout = evaluate(env, POLICY, EPISODES, MAX_STEPS, seed=7, **kwargs)
    return metrics, rollout, env


@pytest.mark.parametrize("builder", ["make_cartpole", "make_cartpole_singly"])
def test_the_episodes_are_the_same_whichever_number_plays_at_once(builder):
    cfg = cartpole(builder)
    single = run_eval(make_env(cfg))
    batched = {n: run_eval(make_eval_env(cfg, envs=n)) for n in (1, 2, 5)}  # 2: a last chunk of one
    kind = type(batched[2][2].base_env).__name__
    assert kind == {"make_cartpole": "PartialStepGymWrapper", "make_cartpole_singly": "SerialEnv"}[builder]
    returns = episode_returns(single[1])
    assert len(returns) == EPISODES and len(set(returns)) > 1  # varied lengths ...
    assert min(returns) < MAX_STEPS  # ... and some end before the step limit: the rows after it must not count
    for n, (metrics, rollout, _) in batched.items():
        assert episode_returns(rollout) == returns, n
        assert metrics["eval/return"] == pytest.approx(sum(returns) / EPISODES)
        assert metrics["eval/episode_steps"] == sum(returns) / EPISODES  # CartPole: one reward per step
        assert rollout.batch_size == single[1].batch_size == torch.Size([int(sum(returns))])  # one row per counted step
        assert torch.equal(rollout["state"], single[1]["state"]) and torch.equal(rollout["action"], single[1]["action"])
        assert int(rollout["next", "episode_end"].sum()) == EPISODES


def test_episode_i_is_seeded_from_its_index_alone():
    env = make_eval_env(CARTPOLE, envs=2)
    whole = episode_returns(run_eval(env)[1])
    assert episode_returns(evaluate(env, POLICY, 2, MAX_STEPS, seed=7, first=3)[1]) == whole[3:5]
    other_seed = episode_returns(evaluate(env, POLICY, EPISODES, MAX_STEPS, seed=8)[1])
    assert other_seed != whole


def test_a_fetch_policy_scores_the_same_batched_and_one_at_a_time():
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=["env.normalize_obs=false"]).env

    def reach(state):  # a deterministic controller: the gripper (state[:3]) towards the goal (the last 3)
        move = torch.clamp(10 * (state[..., -3:] - state[..., :3]), -1, 1)
        return torch.cat([move, torch.zeros_like(move[..., :1])], -1)

    policy = TensorDictModule(reach, in_keys=["state"], out_keys=["action"])
    one_at_a_time = evaluate(make_env(cfg), policy, 4, 50, seed=0)[1]
    side_by_side = evaluate(make_eval_env(cfg, envs=3), policy, 4, 50, seed=0)[1]
    assert episode_successes(one_at_a_time) == episode_successes(side_by_side) == [1.0] * 4
    assert torch.equal(one_at_a_time["state"], side_by_side["state"])


def _env_cfg(name, *overrides):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        return compose("config", overrides=[f"env={name}", *overrides]).env


def test_a_maze_policy_scores_the_same_batched_and_one_at_a_time():
    cfg = _env_cfg("pointmaze_umaze", "env.normalize_obs=false")

    def head_for_goal(state):  # x, y are state[:2], the desired goal the last 2: success on some episodes only
        return torch.clamp(5 * (state[..., -2:] - state[..., :2]), -1, 1)

    policy = TensorDictModule(head_for_goal, in_keys=["state"], out_keys=["action"])
    one_at_a_time = evaluate(make_env(cfg), policy, 4, 150, seed=3)[1]
    side_by_side = evaluate(make_eval_env(cfg, envs=3), policy, 4, 150, seed=3)[1]
    successes = episode_successes(one_at_a_time)
    assert successes == episode_successes(side_by_side) and 0 < sum(successes) < 4
    assert torch.equal(one_at_a_time["state"], side_by_side["state"])


def test_an_atari_policy_plays_the_same_batched_and_one_at_a_time():
    """Sticky actions draw from each copy's own seeded generator: the same frames whichever copy plays."""
    cfg = _env_cfg("venture")

    def from_ram(state):  # deterministic, yet varied: the action follows a RAM byte
        return torch.nn.functional.one_hot((state[..., 20] * 255).long() % 18, 18)

    policy = TensorDictModule(from_ram, in_keys=["state"], out_keys=["action"])
    one_at_a_time = evaluate(make_env(cfg), policy, 3, 200, seed=1)[1]
    side_by_side = evaluate(make_eval_env(cfg, envs=2), policy, 3, 200, seed=1)[1]
    assert one_at_a_time.batch_size == side_by_side.batch_size == torch.Size([600])
    assert torch.equal(one_at_a_time["state"], side_by_side["state"])
    assert not torch.equal(one_at_a_time["state"][:200], one_at_a_time["state"][200:400])  # seeded apart


@pytest.mark.parametrize("builder", ["make_cartpole", "make_cartpole_singly"])
def test_a_copy_whose_episode_is_over_takes_no_env_step(builder):
    """Four copies play five episodes: the first chunk's copies stop stepping as each episode ends, and in
    the second chunk three copies have no episode to play. Env steps = counted rows, and the rows are the
    same as before (the test above)."""
    env = make_eval_env(cartpole(builder), envs=4)
    run_eval(env)  # a SerialEnv starts its workers on first use
    calls = []
    for i, gym_env in enumerate(gym_envs(env)):
        def counted(action, _step=gym_env.step, _i=i):
            calls.append(_i)
            return _step(action)
        gym_env.step = counted
    metrics, rollout, _ = run_eval(env)
    returns = episode_returns(rollout)
    assert len(calls) == rollout.numel() == int(sum(returns))  # CartPole: a reward per step
    assert calls.count(0) == returns[0] + returns[4] and calls.count(3) == returns[3]  # copy 0 plays episodes 0 and 4
    assert metrics["eval/return"] == pytest.approx(sum(returns) / EPISODES)


def test_a_random_evaluation_samples_the_policy_reproducibly_and_leaves_trainings_rng_alone():
    # eval_exploration=random: discrete SAC's eval module draws from its actor instead of taking the argmax,
    # the draws come from a generator seeded per episode chunk (the same numbers each time, whatever torch's
    # global RNG held), and the global RNG is as it was: training's random stream does not see evaluations.
    from ssrs_torchrl.algos.discrete_sac import GreedyCategorical

    torch.manual_seed(0)
    net = torch.nn.Linear(4, 2)
    with torch.no_grad():
        net.weight.mul_(0.1)  # near-even probabilities: a draw often differs from the argmax
    policy = TensorDictModule(GreedyCategorical(net), in_keys=["state"], out_keys=["action"])
    env = make_eval_env(CARTPOLE, envs=2)
    greedy = evaluate(env, policy, 4, MAX_STEPS, seed=7)[1]
    before = torch.get_rng_state()
    sampled = evaluate(env, policy, 4, MAX_STEPS, seed=7, exploration="random")[1]
    assert torch.equal(torch.get_rng_state(), before)
    torch.manual_seed(123)  # another global state: the same draws
    again = evaluate(env, policy, 4, MAX_STEPS, seed=7, exploration="random")[1]
    assert torch.equal(sampled["action"], again["action"]) and episode_returns(sampled) == episode_returns(again)
    with torch.no_grad():  # the greedy run plays each state's argmax; the sampled one does not
        assert torch.equal(greedy["action"].argmax(-1), net(greedy["state"]).argmax(-1))
        off_argmax = (sampled["action"].argmax(-1) != net(sampled["state"]).argmax(-1)).float().mean()
    assert 0.2 < off_argmax < 0.8, off_argmax
