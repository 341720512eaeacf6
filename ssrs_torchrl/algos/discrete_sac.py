"""Discrete SAC: categorical actor, twin Q networks over actions, learned temperature."""
from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import InteractionType, TensorDictModule
from torchrl.envs.utils import ExplorationType, exploration_type
from torchrl.modules import OneHotCategorical, ProbabilisticActor
from torchrl.objectives import DiscreteSACLoss, ValueEstimators
from torchrl.objectives.utils import distance_loss
from torchrl.objectives.value import TD0Estimator

from ssrs_torchrl.algos.base import Backbone, ForeachSoftUpdate, LeanLoss, bound_copy, make_sac_optimizer
from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory


def make_discrete_sac(env, cfg, *, network: NetworkFactory = DEFAULT_NETWORK) -> Backbone:
    action_spec = env.action_spec_unbatched
    n = action_spec.space.n
    hidden = list(cfg.hidden_sizes)
    actor = ProbabilisticActor(
        TensorDictModule(network(out_features=n, num_cells=hidden), in_keys=[STATE_KEY], out_keys=["logits"]),
        in_keys=["logits"],
        spec=action_spec,
        distribution_class=OneHotCategorical,
        default_interaction_type=InteractionType.RANDOM,
        return_log_prob=False,
    )
    qvalue = TensorDictModule(network(out_features=n, num_cells=hidden), in_keys=[STATE_KEY], out_keys=["action_value"])
    with torch.no_grad():
        td = env.fake_tensordict()
        actor(td)
        qvalue(td)
    loss = LeanDiscreteSACLoss(
        actor, qvalue, action_space=action_spec, num_actions=n, num_qvalue_nets=2, loss_function=cfg.loss_function,
        alpha_init=float(cfg.alpha_init), target_entropy_weight=float(cfg.target_entropy_weight), delay_qvalue=True,
    )
    loss.make_value_estimator(ValueEstimators.TD0, gamma=float(cfg.gamma))
    return Backbone(
        loss=loss,
        explore_policy=actor,
        collect_policy=TensorDictModule(CategoricalSampler(actor.module[0].module), in_keys=[STATE_KEY],
                                        out_keys=["action"]),
        eval_policy=TensorDictModule(GreedyCategorical(actor.module[0].module), in_keys=[STATE_KEY], out_keys=["action"]),
        optimizer=make_sac_optimizer(loss, cfg),
        target_updater=ForeachSoftUpdate(loss, tau=float(cfg.tau)),
        max_grad_norm=float(cfg.max_grad_norm),
        derived_keys=("logits",),
    )


class LeanDiscreteSACLoss(LeanLoss, DiscreteSACLoss):
    """torchrl's :class:`~torchrl.objectives.DiscreteSACLoss`, the same terms and gradients, with its networks
    run as plain modules on the batch's tensors.

    ``DiscreteSACLoss`` runs its Q ensemble through ``vmap`` over a TensorDict, swaps the actor's parameters
    in with ``to_module`` for each of its two passes, clones the batch, and evaluates the Q networks on
    ``s`` twice (live parameters for the Q term, detached ones for the actor's term): 25 ms per update on the
    paper's Venture preset, 18 ms for the same algorithm in bare PyTorch, 17 ms here (``benchmarks/perf.py``'s
    components, one sitting). Here each Q network (live and target) is a copy bound once to its slice of the
    loss's stacked parameters (:func:`~ssrs_torchrl.algos.base.bound_copy`: optimiser steps, target updates and
    in-place checkpoint loads reach it), and the actor's term reads the Q term's values detached: the same
    numbers, and no gradient reaches the Q networks through it either way.

    The lean path needs what :func:`make_discrete_sac` builds: a ``ProbabilisticActor`` over
    ``TensorDictModule(net, [state] → [logits])`` with a ``OneHotCategorical``, a Q network reading the same
    state, one-hot actions, target Q networks, a TD(0) estimator, ``reduction="mean"`` and
    ``skip_done_states=False``; for anything else it runs ``DiscreteSACLoss.forward``.

    Examples:
        >>> from torchrl.data import OneHot
        >>> from torchrl.modules import MLP
        >>> spec = OneHot(3)
        >>> actor = ProbabilisticActor(TensorDictModule(MLP(in_features=4, out_features=3, num_cells=[8]),
        ...     ["state"], ["logits"]), in_keys=["logits"], spec=spec, distribution_class=OneHotCategorical)
        >>> qvalue = TensorDictModule(MLP(in_features=4, out_features=3, num_cells=[8]), ["state"], ["action_value"])
        >>> loss = LeanDiscreteSACLoss(actor, qvalue, action_space=spec, num_actions=3)
        >>> loss.make_value_estimator(ValueEstimators.TD0, gamma=0.9)
        >>> td = TensorDict({"state": torch.randn(6, 4), "action": spec.rand((6,)),
        ...                  "next": {"state": torch.randn(6, 4), "reward": torch.zeros(6, 1),
        ...                           "done": torch.zeros(6, 1, dtype=torch.bool),
        ...                           "terminated": torch.zeros(6, 1, dtype=torch.bool)}}, [6])
        >>> sorted(loss(td).keys())
        ['alpha', 'entropy', 'loss_actor', 'loss_alpha', 'loss_qvalue', 'q_mean']
    """

    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        parts = self._lean_parts()
        if (parts is None or type(self.value_estimator) is not TD0Estimator or tensordict.batch_dims != 1
                or self.reduction != "mean" or self.skip_done_states):
            return super().forward(tensordict)
        state_key, actor, qnets, target_qnets = parts
        weights = self._maybe_get_priority_weight(tensordict)
        alpha = self._alpha
        state = tensordict.get(state_key)
        with torch.no_grad():
            next_state = tensordict.get(("next", state_key))
            next_prob = _log_probs(actor(next_state)).softmax(-1)
            next_log_prob = torch.log(torch.where(next_prob == 0, 1e-8, next_prob))  # as DiscreteSACLoss
            next_q = torch.stack([q(next_state) for q in target_qnets]).min(0).values
            # the exact expectation over the discrete actions of min Q − α log π
            next_value = (next_prob * (next_q - alpha * next_log_prob)).sum(-1, keepdim=True)
            target = self.value_estimator.value_estimate(tensordict, next_value=next_value).squeeze(-1)
        q = torch.stack([qnet(state) for qnet in qnets])  # [nets, batch, actions]
        chosen = (q * tensordict.get(self.tensor_keys.action).to(q.dtype)).sum(-1)
        loss_qvalue = distance_loss(chosen, target.expand_as(chosen), loss_function=self.loss_function).sum(0)
        loss_qvalue = self._reduce_loss(loss_qvalue, tensordict=tensordict, weights=weights)
        tensordict.set(self.tensor_keys.priority, (chosen - target).abs().detach().max(0).values)

        log_prob = _log_probs(actor(state))
        prob = log_prob.softmax(-1)
        loss_actor = (prob * (alpha * log_prob - q.detach().min(0).values)).sum(-1)
        loss_actor = self._reduce_loss(loss_actor, tensordict=tensordict, weights=weights)
        expected_log_prob = (log_prob * prob).sum(-1).detach()
        loss_alpha = self._reduce_loss(self._alpha_loss(expected_log_prob), tensordict=tensordict, weights=weights)
        return TensorDict({"loss_actor": loss_actor, "loss_qvalue": loss_qvalue, "loss_alpha": loss_alpha,
                           "alpha": alpha, "entropy": -expected_log_prob.mean(),
                           "q_mean": chosen.detach().mean()}, batch_size=[])

    def _bind(self):
        actor, qvalue = self.actor_network, self.qvalue_network
        steps = getattr(actor, "module", ())
        if not (isinstance(actor, ProbabilisticActor) and len(steps) == 2 and type(steps[0]) is TensorDictModule
                and list(steps[0].out_keys) == ["logits"] and len(steps[0].in_keys) == 1
                and steps[1].distribution_class is OneHotCategorical and type(qvalue) is TensorDictModule
                and list(qvalue.in_keys) == list(steps[0].in_keys) and self.action_space == "one_hot"
                and self.delay_qvalue):
            return None
        with torch.enable_grad():  # the slices of the stacked live parameters carry their gradient back to them
            qnets = [bound_copy(qvalue, self.qvalue_network_params[i]).module for i in range(self.num_qvalue_nets)]
        targets = [bound_copy(qvalue, self.target_qvalue_network_params[i]).module
                   for i in range(self.num_qvalue_nets)]
        return steps[0].in_keys[0], steps[0].module, qnets, targets


class CategoricalSampler(torch.nn.Module):
    """A one-hot action drawn from the categorical distribution over a network's logits: the draws of the
    ``ProbabilisticActor(..., distribution_class=OneHotCategorical)`` in ``RANDOM`` mode (the same
    probabilities, the same ``torch.multinomial`` call, so the same actions from the same RNG state), without
    building a distribution and its TensorDicts on every env step: 0.35 ms per Venture step against 0.51 ms
    (as the collector calls it, wrapped in a ``TensorDictModule``; the module itself 0.17 ms).

    Examples:
        >>> net = torch.nn.Linear(4, 3)
        >>> TensorDictModule(CategoricalSampler(net), ["state"], ["action"])(TensorDict(state=torch.randn(2, 4),
        ...     batch_size=[2]))["action"].sum(-1)
        tensor([1, 1])
    """

    def __init__(self, net: torch.nn.Module):
        super().__init__()
        self.net = net

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        probs = _log_probs(self.net(state)).softmax(-1)
        n = probs.shape[-1]
        index = torch.multinomial(probs.reshape(-1, n), 1, True).reshape(probs.shape[:-1])  # as Categorical.sample
        return torch.nn.functional.one_hot(index, n)


class GreedyCategorical(CategoricalSampler):
    """What the ``ProbabilisticActor`` above plays in the current exploration type, without building a
    distribution and its TensorDicts on each evaluation step: in ``DETERMINISTIC`` mode the most probable
    action, one-hot (the argmax of the same normalised logits; torchrl's mode is multi-hot on an exact tie, of
    which the env plays the first, as here); in ``RANDOM`` mode a draw, as :class:`CategoricalSampler`
    (``eval_exploration=random``).

    Examples:
        >>> net = torch.nn.Linear(4, 3)
        >>> state = torch.randn(2, 4)
        >>> torch.equal(GreedyCategorical(net)(state).argmax(-1), net(state).argmax(-1))
        True
    """

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        if exploration_type() == ExplorationType.RANDOM:
            return super().forward(state)
        log_probs = _log_probs(self.net(state))
        return torch.nn.functional.one_hot(log_probs.argmax(-1), log_probs.shape[-1])


def _log_probs(logits: torch.Tensor) -> torch.Tensor:
    """The normalised log-probabilities ``OneHotCategorical(logits=...)`` holds."""
    return logits - logits.logsumexp(-1, keepdim=True)
