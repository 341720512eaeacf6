import pytest
import torch
from test_config import make_cfg

from ssrs_torchrl.algos import make_backbone
from ssrs_torchrl.algos.c51 import make_c51_network
from ssrs_torchrl.envs import make_env
from ssrs_torchrl.train.config import ConfigError, validate_config


@pytest.fixture(scope="module")
def venture():
    return make_env(make_cfg("env=venture").env, seed=0)


@pytest.fixture(scope="module")
def venture_batch(venture):
    torch.manual_seed(0)
    data = venture.rollout(256, break_when_any_done=False)
    data["next", "reward"][::16] = 1.0  # a few rewarded steps, within C51's support
    return data


def test_c51_network_outputs_atoms_by_actions():
    net = make_c51_network(128, 18, 51, [64])
    assert net(torch.rand(7, 128)).shape == (7, 51, 18)


def test_c51_actor_and_loss_shapes(venture, venture_batch):
    bb = make_backbone(venture, make_cfg("env=venture", "algo=c51").algo)
    td = bb.eval_policy(venture_batch[:5].clone())
    assert td["action_value"].shape == (5, 51, 18)
    assert torch.allclose(td["action_value"].exp().sum(-2), torch.ones(5, 18), atol=1e-5)  # log-softmax over atoms
    assert td["action"].shape == (5, 18) and (td["action"].sum(-1) == 1).all()


@pytest.mark.parametrize("algo", ["c51", "dqn"])
def test_tied_action_values_give_one_action_and_a_working_loss(venture, venture_batch, algo):
    # torchrl's one-hot Q-value modules mark every tied action; with all action values equal, ours must pick one
    bb = make_backbone(venture, make_cfg("env=venture", f"algo={algo}").algo)
    last = [m for m in bb.eval_policy.modules() if isinstance(m, torch.nn.Linear)][-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.zero_()
    acted = bb.eval_policy(venture_batch[:32].clone())
    assert (acted["action"].sum(-1) == 1).all() and (acted["action"][:, 0] == 1).all()  # the first maximum
    # what the policy acts with goes to the buffer and then the loss, which crashed on a multi-hot action (C51)
    assert torch.isfinite(bb.loss(acted)["loss"]).all()


@pytest.mark.parametrize("algo", ["c51", "dqn", "discrete_sac"])
def test_discrete_loss_is_finite_and_decreases_on_a_fixed_batch(venture, venture_batch, algo):
    torch.manual_seed(0)
    cfg = make_cfg("env=venture", f"algo={algo}")
    bb = make_backbone(venture, cfg.algo)
    bb.target_updater = None  # a fixed target: the loss on a fixed batch must go down
    losses = []
    for _ in range(60):
        metrics = bb.update(venture_batch.clone())
        losses.append(sum(float(v) for k, v in metrics.items() if "alpha" not in k))
    assert all(torch.isfinite(torch.tensor(losses)))
    assert sum(losses[-10:]) < sum(losses[:10])


def test_c51_refuses_rewards_outside_its_support(venture, venture_batch):
    bb = make_backbone(venture, make_cfg("env=venture", "algo=c51").algo)
    batch = venture_batch.clone()
    batch["next", "reward"][0] = 200.0  # a raw Kangaroo reward
    with pytest.raises(ValueError, match="reward_scale=clip"):
        bb.update(batch)


def test_egreedy_anneals_with_env_steps(venture):
    bb = make_backbone(venture, make_cfg("env=venture", "algo=c51", "algo.eps_steps=1000").algo)
    eps0 = float(bb.exploration_module.eps)
    bb.step_exploration(500)
    bb.step_exploration(600)
    assert eps0 == 1.0 and abs(float(bb.exploration_module.eps) - 0.05) < 1e-6


@pytest.mark.parametrize("env, algo", [("fetch_reach", "c51"), ("fetch_reach", "discrete_sac"), ("venture", "ddpg"),
                                       ("kangaroo", "sac")])
def test_action_type_mismatch_is_refused(env, algo):
    with pytest.raises(ConfigError, match=f"algo={algo} needs"):
        validate_config(make_cfg(f"env={env}", f"algo={algo}"))


def test_every_algo_config_builds_its_backbone(venture):
    from test_config import GROUPS

    fetch = make_env(make_cfg().env, seed=0)
    for name in GROUPS["algo"]:
        cfg = make_cfg(f"algo={name}", "shaping=none")
        env = venture if cfg.algo._registry_.get("requires", {}).get("actions") == ["discrete"] else fetch
        assert make_backbone(env, cfg.algo).loss is not None, name


@pytest.mark.parametrize("algo", ["ddpg", "sac"])
def test_foreach_soft_update_moves_targets_as_torchrls_soft_update(algo):
    """The fused target update gives torchrl's SoftUpdate's targets, also after the weights are loaded in
    place (a resume), and the fused Adam steps the weights it should."""
    from torchrl.objectives import SoftUpdate

    from ssrs_torchrl.algos.base import ForeachSoftUpdate

    fetch = make_env(make_cfg("env.norm_init_steps=50").env, seed=0)
    cfg = make_cfg(f"algo={algo}", "algo.tau=0.3").algo
    ours, theirs = make_backbone(fetch, cfg), make_backbone(fetch, cfg)
    theirs.loss.load_state_dict(ours.loss.state_dict())
    reference = SoftUpdate(theirs.loss, tau=0.3)
    assert isinstance(ours.target_updater, ForeachSoftUpdate)

    def perturb(loss, k):
        with torch.no_grad():
            for i, p in enumerate(loss.parameters()):
                p.add_(0.01 * (k + 1) * (i + 1))

    for k in range(3):
        perturb(ours.loss, k)
        perturb(theirs.loss, k)
        ours.target_updater.step()
        reference.step()
        if k == 1:  # a checkpoint restored in place, mid-run
            ours.loss.load_state_dict(ours.loss.state_dict())
    a, b = ours.loss.state_dict(), theirs.loss.state_dict()
    targets = [k for k in a if k.startswith("target_") and k in b]
    assert targets and all(torch.allclose(a[k], b[k], atol=1e-6) for k in a.keys() & b.keys())
    assert any(not torch.equal(a[k], a[k.replace("target_", "")]) for k in targets)  # targets lag their sources
    assert all(g["fused"] for g in ours.optimizer.param_groups)


def test_lean_ddpg_loss_gives_torchrls_ddpg_losses_and_gradients():
    """LeanDDPGLoss against torchrl's DDPGLoss on the same weights: equal loss terms, gradients and td_error
    through optimiser steps, soft updates, an in-place checkpoint load, a shaped reward key and a terminal step;
    it runs the lean path (no ``to_module`` swaps) and keeps DDPGLoss's state dict."""
    from torchrl.objectives import DDPGLoss, ValueEstimators

    from ssrs_torchrl.algos.ddpg import LeanDDPGLoss

    torch.manual_seed(0)
    env = make_env(make_cfg("env.norm_init_steps=50").env, seed=0)
    ours = make_backbone(env, make_cfg("algo=ddpg", "algo.tau=0.3").algo)
    assert isinstance(ours.loss, LeanDDPGLoss)
    theirs = DDPGLoss(ours.loss.actor_network, ours.loss.value_network, loss_function="l2",
                      delay_actor=True, delay_value=True)
    theirs.make_value_estimator(ValueEstimators.TD0, gamma=0.98)
    assert theirs.state_dict().keys() == ours.loss.state_dict().keys()
    with torch.no_grad():
        data = env.rollout(64, ours.explore_policy, break_when_any_done=False)
    data["next", "shaped"] = data["next", "reward"] + torch.randn_like(data["next", "reward"])
    data["next", "terminated"][5] = True
    ours.use_reward_key(("next", "shaped"))
    theirs.set_keys(reward="shaped")

    def step(loss, batch):
        for p in loss.parameters():
            p.grad = None
        out = loss(batch)
        (out["loss_actor"] + out["loss_value"]).backward()
        return out, [None if p.grad is None else p.grad.clone() for p in loss.parameters()], batch["td_error"]

    for k in range(4):
        theirs.load_state_dict(ours.loss.state_dict())  # the same weights, targets included
        batch = data.clone()
        if k % 2:  # a prioritized buffer's importance weights: the weighted reduction
            batch["priority_weight"] = torch.rand(batch.shape)
        (o1, g1, e1), (o2, g2, e2) = step(ours.loss, batch.clone()), step(theirs, batch.clone())
        assert set(o1.keys()) == set(o2.keys())
        for term in o2.keys():  # the losses and DDPGLoss's metadata (td_error, pred_value, target_value, ...)
            assert torch.allclose(o1[term], o2[term], atol=1e-5), (k, term)
        assert [g is None for g in g1] == [g is None for g in g2] and sum(g is not None for g in g1) > 0
        assert all(torch.allclose(a, b, atol=1e-6) for a, b in zip(g1, g2) if a is not None), k
        assert torch.allclose(e1, e2, atol=1e-5)
        ours.update(data.clone())  # moves the weights and, by τ = 0.3, the targets the lean path is bound to
        if k == 1:  # a checkpoint restored in place, mid-run
            ours.loss.load_state_dict({key: v + 0.01 for key, v in ours.loss.state_dict().items()})
    assert ours.loss._lean_parts() is not None
    assert not any(k.startswith("_lean") for k in dict(ours.loss.named_modules()))


def test_lean_c51_loss_gives_torchrls_distributional_loss_and_gradients(venture, venture_batch):
    """LeanDistributionalDQNLoss against torchrl's DistributionalDQNLoss on the same weights: equal loss,
    gradients and priorities with a lagging target network, terminal steps and rewards on and between atoms
    (the projection's edge cases), also after updates and an in-place checkpoint load."""
    from torchrl.objectives import DistributionalDQNLoss

    from ssrs_torchrl.algos.c51 import LeanDistributionalDQNLoss

    torch.manual_seed(0)
    ours = make_backbone(venture, make_cfg("env=venture", "algo=c51", "algo.hidden_sizes=[32]",
                                           "algo.target_update_interval=1000").algo)
    assert isinstance(ours.loss, LeanDistributionalDQNLoss)
    theirs = DistributionalDQNLoss(ours.loss.value_network, gamma=0.99, delay_value=True)
    assert theirs.state_dict().keys() == ours.loss.state_dict().keys()
    data = venture_batch.exclude("action_value", "chosen_action_value").clone()
    data["next", "reward"] = torch.tensor([0.0, 1.0, -1.0, 0.4, 10.0, -10.0, 0.37, 9.93]).repeat(32)[:, None]
    data["next", "terminated"][::7] = True

    def step(loss, batch):
        for p in loss.parameters():
            p.grad = None
        out = loss(batch)
        out["loss"].backward()
        return out["loss"], [None if p.grad is None else p.grad.clone() for p in loss.parameters()], batch["td_error"]

    for k in range(4):
        theirs.load_state_dict(ours.loss.state_dict())
        batch = data.clone()
        if k % 2:  # a prioritized buffer's importance weights: the weighted reduction
            batch["priority_weight"] = torch.rand(batch.shape)
        (l1, g1, e1), (l2, g2, e2) = step(ours.loss, batch.clone()), step(theirs, batch.clone())
        assert torch.allclose(l1, l2, atol=1e-6), k
        assert [g is None for g in g1] == [g is None for g in g2] and sum(g is not None for g in g1) > 0
        assert all(torch.allclose(a, b, atol=1e-6) for a, b in zip(g1, g2) if a is not None), k
        assert torch.allclose(e1, e2, atol=1e-6)
        ours.update(data.clone())  # the online net moves; the target lags it (no hard update yet)
        if k == 1:  # a checkpoint restored in place, mid-run, with targets unlike the online net
            ours.loss.load_state_dict({key: v + 0.01 if key.startswith("target_") else v
                                       for key, v in ours.loss.state_dict().items()})
    assert ours.loss._lean_parts() is not None


def test_lean_discrete_sac_loss_gives_torchrls_discrete_sac_losses_and_gradients(venture, venture_batch):
    """LeanDiscreteSACLoss against torchrl's DiscreteSACLoss on the same weights: equal loss terms, alpha,
    entropy, gradients (actor, both Q networks, temperature) and priorities, with lagging targets, terminal steps
    and importance weights, also after updates and an in-place checkpoint load; its first call under no_grad
    (an evaluation before any update) still binds Q networks that carry gradients."""
    from torchrl.objectives import DiscreteSACLoss, ValueEstimators

    from ssrs_torchrl.algos.discrete_sac import LeanDiscreteSACLoss

    torch.manual_seed(0)
    cfg = make_cfg("env=venture", "algo=discrete_sac", "algo.hidden_sizes=[32]", "algo.tau=0.3").algo
    ours = make_backbone(venture, cfg)
    assert isinstance(ours.loss, LeanDiscreteSACLoss)
    spec = venture.action_spec_unbatched
    theirs = DiscreteSACLoss(ours.loss.actor_network, ours.loss.qvalue_network, action_space=spec,
                             num_actions=spec.space.n, num_qvalue_nets=2, loss_function=cfg.loss_function,
                             target_entropy_weight=float(cfg.target_entropy_weight), delay_qvalue=True)
    theirs.make_value_estimator(ValueEstimators.TD0, gamma=float(cfg.gamma))
    assert theirs.state_dict().keys() == ours.loss.state_dict().keys()
    data = venture_batch.exclude("logits").clone()
    data["next", "reward"] = torch.randn(data.shape[0], 1)
    data["next", "terminated"][::7] = True
    with torch.no_grad():
        ours.loss(data.clone())

    def step(loss, batch):
        for p in loss.parameters():
            p.grad = None
        out = loss(batch)
        sum(v for k, v in out.items() if k.startswith("loss")).backward()
        return out, [None if p.grad is None else p.grad.clone() for p in loss.parameters()], batch["td_error"]

    for k in range(4):
        theirs.load_state_dict(ours.loss.state_dict())
        batch = data.clone()
        if k % 2:
            batch["priority_weight"] = torch.rand(batch.shape)
        (o1, g1, e1), (o2, g2, e2) = step(ours.loss, batch.clone()), step(theirs, batch.clone())
        assert set(o2.keys()) == {"loss_actor", "loss_qvalue", "loss_alpha", "alpha", "entropy"}
        assert set(o1.keys()) == set(o2.keys()) | {"q_mean"}  # ours also reports the Q of the batch's actions
        state_key, _, qnets, _ = ours.loss._lean_parts()
        q = torch.stack([qnet(batch[state_key]) for qnet in qnets])  # both Q nets, every action
        taken = q.gather(-1, batch["action"].argmax(-1).expand(2, -1).unsqueeze(-1))
        assert torch.allclose(o1["q_mean"], taken.mean(), atol=1e-6)
        for term in o2.keys():
            assert torch.allclose(o1[term], o2[term], rtol=1e-5, atol=1e-6), (k, term, o1[term], o2[term])
        assert [g is None for g in g1] == [g is None for g in g2] and all(g is not None for g in g1)
        assert all(torch.allclose(a, b, rtol=1e-4, atol=1e-6) for a, b in zip(g1, g2)), k
        assert torch.allclose(e1, e2, atol=1e-5)
        ours.update(data.clone())  # moves the weights and, by τ = 0.3, the targets the lean path is bound to
        if k == 1:  # a checkpoint restored in place, mid-run, with targets unlike the online nets
            ours.loss.load_state_dict({key: v + 0.01 if key.startswith("target_") else v
                                       for key, v in ours.loss.state_dict().items()})
    assert ours.loss._lean_parts() is not None


def test_discrete_sac_explore_policy_draws_the_actors_actions(venture, venture_batch):
    """The collector's lean sampler draws exactly the actions the ProbabilisticActor draws in RANDOM mode from
    the same RNG state, on single states and on batches, also with peaked logits."""
    from tensordict.nn import InteractionType, set_interaction_type

    torch.manual_seed(0)
    bb = make_backbone(venture, make_cfg("env=venture", "algo=discrete_sac", "algo.hidden_sizes=[32]").algo)
    with torch.no_grad():
        bb.loss.actor_network_params.apply_(lambda p: p.mul_(30))  # peaked logits: near-ties in the draw
    for td in (venture_batch[:64].select("state"), *[venture_batch[i].select("state") for i in range(8)]):
        torch.manual_seed(1)
        with torch.no_grad(), set_interaction_type(InteractionType.RANDOM):
            expected = bb.explore_policy(td.clone())["action"]
        torch.manual_seed(1)
        with torch.no_grad():
            drawn = bb.collect_policy(td.clone())["action"]
        assert drawn.dtype == expected.dtype and torch.equal(drawn, expected)
        assert drawn.sum(-1).eq(1).all()


def test_discrete_sac_eval_policy_plays_the_actors_deterministic_actions(venture, venture_batch):
    """The evaluation's lean greedy module plays the action the ProbabilisticActor takes in DETERMINISTIC mode,
    with ordinary and peaked logits, on batches and single states."""
    from tensordict.nn import InteractionType, set_interaction_type

    torch.manual_seed(0)
    bb = make_backbone(venture, make_cfg("env=venture", "algo=discrete_sac", "algo.hidden_sizes=[32]").algo)
    assert bb.eval_policy is not bb.explore_policy
    for scale in (1.0, 30.0):
        with torch.no_grad():
            bb.loss.actor_network_params.apply_(lambda p, s=scale: p.mul_(s))
        for td in (venture_batch[:64].select("state"), venture_batch[3].select("state")):
            with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
                expected = bb.explore_policy(td.clone())["action"]
                played = bb.eval_policy(td.clone())["action"]
            assert played.dtype == expected.dtype and torch.equal(played, expected)
            assert len(set(played.reshape(-1, played.shape[-1]).argmax(-1).tolist())) > (1 if td.ndim else 0)


def test_discrete_sac_eval_policy_draws_the_actors_actions_in_random_mode(venture, venture_batch):
    """eval_exploration=random: under ExplorationType.RANDOM the evaluation's module draws exactly what the
    ProbabilisticActor draws from the same RNG state, not its argmax."""
    from tensordict.nn import InteractionType, set_interaction_type
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    torch.manual_seed(0)
    bb = make_backbone(venture, make_cfg("env=venture", "algo=discrete_sac", "algo.hidden_sizes=[32]").algo)
    td = venture_batch[:64].select("state")
    torch.manual_seed(1)
    with torch.no_grad(), set_interaction_type(InteractionType.RANDOM):
        expected = bb.explore_policy(td.clone())["action"]
    torch.manual_seed(1)
    with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
        drawn = bb.eval_policy(td.clone())["action"]
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        greedy = bb.eval_policy(td.clone())["action"]
    assert torch.equal(drawn, expected) and not torch.equal(drawn, greedy)


def test_a_copy_bound_to_detached_parameters_computes_no_weight_gradients():
    """bound_copy of detached parameters shares their storage and passes gradients to its input only: no weight
    gradient is computed or accumulated (DDPG's frozen critic, the targets); a copy bound to live tensors keeps
    theirs."""
    from tensordict import TensorDict

    from ssrs_torchrl.algos.base import bound_copy

    net = torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.ReLU(), torch.nn.Linear(4, 1))
    params = TensorDict.from_module(net)
    frozen = bound_copy(net, params.detach())
    x = torch.randn(5, 3, requires_grad=True)
    frozen(x).sum().backward()
    assert x.grad is not None and all(p.grad is None and not p.requires_grad for p in frozen.parameters())
    with torch.no_grad():
        net[0].weight.add_(1.0)  # the copy sees its source move
    assert torch.equal(frozen[0].weight, net[0].weight)
    live = bound_copy(net, params)
    live(x).sum().backward()
    assert net[0].weight.grad is not None


@pytest.mark.parametrize("std", [0.2, 3.0])  # 3.0: most actions land outside the box and are clamped
def test_ddpg_collect_policy_draws_the_explore_policys_actions(std):
    """DDPG's collector policy (GaussianExplorer) gives exactly the actions of TensorDictSequential(actor,
    AdditiveGaussianModule) from the same RNG state, clamping included, and follows the module's sigma."""
    torch.manual_seed(0)
    env = make_env(make_cfg("env.norm_init_steps=50").env, seed=0)
    bb = make_backbone(env, make_cfg("algo=ddpg", f"algo.exploration_noise={std}").algo)
    assert bb.collect_policy is not bb.explore_policy
    with torch.no_grad():
        states = env.rollout(32, break_when_any_done=False).select("state")
    for sigma in (1.0, 0.5):
        bb.exploration_module.sigma.fill_(sigma)
        for td in (states, states[0]):
            torch.manual_seed(3)
            with torch.no_grad():
                expected = bb.explore_policy(td.clone())["action"]
            torch.manual_seed(3)
            with torch.no_grad():
                drawn = bb.collect_policy(td.clone())["action"]
            assert torch.equal(drawn, expected), (std, sigma)
    low, high = env.action_spec_unbatched.space.low, env.action_spec_unbatched.space.high
    assert (drawn >= low).all() and (drawn <= high).all()
