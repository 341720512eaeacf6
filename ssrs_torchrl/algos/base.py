"""What every backbone builder returns: one object the training loop can drive without knowing the algo."""
from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch.nn import functional as F
from torchrl.modules import DistributionalQValueModule, QValueModule
from torchrl.objectives import LossModule, SoftUpdate

from ssrs_torchrl.errors import check_finite
from ssrs_torchrl.optim import make_adam


@dataclass
class Backbone:
    """An RL backbone: its loss, policies, optimiser and target-network updater.

    ``update(batch)`` runs one gradient step on the sum of the loss's ``loss*`` terms (torchrl's
    losses detach what each term must not move, so one backward pass is correct) and returns the
    terms as floats.
    """

    loss: LossModule
    explore_policy: TensorDictModuleBase
    eval_policy: TensorDictModuleBase
    optimizer: torch.optim.Optimizer
    target_updater: object | None = None
    exploration_module: object | None = None
    max_grad_norm: float | None = None
    #: (low, high) the rewards fed to the loss must lie in (C51's support), checked on every batch
    reward_bounds: tuple[float, float] | None = None
    reward_key: object = ("next", "reward")
    updates: int = 0
    #: turns each collected batch into what is stored (``None``: store nothing yet); RCP assembles episodes
    prepare: object | None = None
    #: what the exploration policy writes besides the action and the loss recomputes from the state (Q values,
    #: distribution parameters): left out of the replay buffer, where it would only cost memory and copies
    derived_keys: tuple = ()
    #: what the collector runs: the explore policy's very draws, computed without its TensorDict passes
    #: (``CategoricalSampler``, ``GaussianExplorer``); checkpoints hold ``explore_policy``, whose state it shares.
    #: Defaults to ``explore_policy``.
    collect_policy: TensorDictModuleBase | None = None

    def __post_init__(self) -> None:
        if self.collect_policy is None:
            self.collect_policy = self.explore_policy

    def update(self, batch: TensorDictBase) -> dict[str, torch.Tensor]:
        if self.reward_bounds is not None:
            self._check_reward_bounds(batch.get(self.reward_key))
        out = self.loss(batch)
        terms = {k: v for k, v in out.items() if k.startswith("loss")}
        check_finite(terms, "backbone", self.updates)
        self.optimizer.zero_grad(set_to_none=True)
        sum(terms.values()).backward()
        norm = torch.nn.utils.clip_grad_norm_(self.loss.parameters(), self.max_grad_norm or float("inf"))
        check_finite({"gradient norm": norm}, "backbone", self.updates)
        self.optimizer.step()
        self.updates += 1
        if self.target_updater is not None:
            self.target_updater.step()
        metrics = {f"train/{k}": v.detach() for k, v in terms.items()}
        if "pred_value" in out.keys():  # the critic's scale (DDPG, C51): what a shaping bonus is measured against
            metrics["train/q_mean"] = out.get("pred_value").detach().float().mean()
        # what decides whether a soft actor-critic explores or settles: its temperature, the policy's entropy and
        # the soft Q (mostly entropy bonus while α is large; docs/atari_protocol.md)
        for key in ("alpha", "entropy", "q_mean"):
            if key in out.keys():
                metrics[f"train/{key}"] = out.get(key).detach().float().mean()
        return metrics

    def _check_reward_bounds(self, reward: torch.Tensor) -> None:
        low, high = self.reward_bounds
        if reward.min() < low or reward.max() > high:
            raise ValueError(
                f"the backbone was fed rewards in [{reward.min().item():g}, {reward.max().item():g}] but its support "
                f"is [{low:g}, {high:g}]: set reward_scale=clip (or a smaller reward_scale_factor), or widen "
                "algo.v_min / algo.v_max."
            )

    def use_reward_key(self, key) -> None:
        """Make the loss read its reward from ``("next", key[-1])`` (buffer-mode shaping)."""
        self.reward_key = key
        self.loss.set_keys(reward=key[-1] if isinstance(key, tuple) else key)

    def step_exploration(self, frames: int) -> None:
        if self.exploration_module is not None and hasattr(self.exploration_module, "step"):
            self.exploration_module.step(frames)


def make_egreedy(action_spec, cfg):
    """ε-greedy exploration annealed linearly from ``eps_init`` to ``eps_end`` over ``eps_steps`` env steps."""
    from torchrl.modules import EGreedyModule

    return EGreedyModule(action_spec, eps_init=float(cfg.eps_init), eps_end=float(cfg.eps_end),
                         annealing_num_steps=int(cfg.eps_steps))


def pick_first_max(actor):
    """Make a torchrl Q-value actor (``QValueActor``, ``DistributionalQValueActor``) pick exactly one action
    on ties, the first maximum; in place, returns the actor.

    torchrl 0.14's one-hot Q-value modules mark *every* action whose value equals the maximum. Exact ties do
    occur (C51's saturated distributions gave one after ~80k Seaquest steps); the multi-hot action then
    went into the replay buffer and crashed ``DistributionalDQNLoss``'s gather (in DQN it would silently
    sum two Q-values). The losses' targets do not go through this mapping: with every action value tied,
    both losses already ran on valid actions.
    """
    qvalue = actor.module[-1]
    if not isinstance(qvalue, QValueModule):
        raise TypeError(f"pick_first_max needs a Q-value actor ending in a QValueModule, got {type(qvalue).__name__}")
    distributional = isinstance(qvalue, DistributionalQValueModule)

    def one_hot(values: torch.Tensor) -> torch.Tensor:
        q = qvalue._support_expected(values) if distributional else values  # C51: Q = E[z] over the atoms
        return F.one_hot(q.argmax(-1), q.shape[-1])

    qvalue.action_func_mapping["one_hot"] = one_hot
    return actor


def make_value_backbone(loss: LossModule, actor, cfg, **kwargs) -> Backbone:
    """A Q-learning backbone (DQN, C51): ε-greedy exploration, Adam, hard target updates."""
    from tensordict.nn import TensorDictSequential
    from torchrl.objectives import HardUpdate

    greedy = make_egreedy(actor.spec, cfg)
    return Backbone(
        loss=loss,
        explore_policy=TensorDictSequential(actor, greedy),
        eval_policy=actor,
        optimizer=make_adam(loss.value_network_params.flatten_keys().values(), lr=float(cfg.lr)),
        target_updater=HardUpdate(loss, value_network_update_interval=int(cfg.target_update_interval)),
        exploration_module=greedy,
        max_grad_norm=float(cfg.max_grad_norm),
        **kwargs,
    )


def make_sac_optimizer(loss: LossModule, cfg) -> torch.optim.Optimizer:
    """Adam over the actor, the Q networks and the temperature, each with its own learning rate."""
    return make_adam(
        [
            {"params": loss.actor_network_params.flatten_keys().values(), "lr": float(cfg.lr_actor)},
            {"params": loss.qvalue_network_params.flatten_keys().values(), "lr": float(cfg.lr_critic)},
            {"params": [loss.log_alpha], "lr": float(cfg.lr_alpha)},
        ]
    )


class ForeachSoftUpdate(SoftUpdate):
    """torchrl's :class:`~torchrl.objectives.SoftUpdate` (θ' ← θ' + (1 − ε)(θ − θ')), stepped as one
    ``torch._foreach_lerp_`` over every parameter leaf instead of one TensorDict ``lerp_`` per network:
    0.03 ms instead of 0.43 ms per update on FetchReach DDPG, the same result.

    Examples:
        >>> from torchrl.modules import MLP, ValueOperator
        >>> from torchrl.objectives import DQNLoss
        >>> loss = DQNLoss(ValueOperator(MLP(in_features=3, out_features=2, num_cells=[4]), in_keys=["observation"]),
        ...                action_space="one-hot", delay_value=True)
        >>> updater = ForeachSoftUpdate(loss, tau=0.5)
        >>> updater.step()
    """

    def step(self) -> None:
        pairs = self.__dict__.get("_leaf_pairs")
        if pairs is None:  # the leaves' storage stays put (checkpoints load in place), so gather them once
            if not self.initialized:
                raise RuntimeError(f"{type(self).__name__} must be initialized (init_()) before step().")
            targets, sources = [], []
            for key, source in self._sources.items():
                target = self._targets.get(f"target_{key}")
                for leaf, value in source.items(True, True):
                    sources.append(value.data)
                    targets.append(target.get(leaf).data)
            pairs = self.__dict__["_leaf_pairs"] = (targets, sources)
        torch._foreach_lerp_(pairs[0], pairs[1], 1 - self.eps)


def bound_copy(module: torch.nn.Module, params: TensorDictBase) -> torch.nn.Module:
    """A copy of ``module`` whose parameters and buffers are ``params``' tensors (shared storage, not copies).

    The lean losses (``LeanDDPGLoss``, ``LeanDistributionalDQNLoss``) run their detached and target networks
    through such copies instead of swapping a parameter set in with ``to_module`` on every call: optimiser
    steps, target updates and in-place checkpoint loads of ``params`` reach the copy. Keep the copy out of
    the loss's submodules (it would enter the state dict twice).
    """
    module = copy.deepcopy(module)
    params.to_module(module)
    if not any(t.requires_grad for t in params.values(True, True)):
        # to_module wraps detached tensors as Parameters that require grad: every backward through the copy
        # would then also compute (and pile up) weight gradients nobody reads, 3 of DDPG's 16 matmuls
        module.requires_grad_(False)
    return module


class LeanLoss:
    """Mixin of the lean losses: ``_bind()`` returns the plain modules (and bound copies) a loss's fast path
    runs, or ``None`` when the networks are not the shape it knows (the loss then runs torchrl's own
    ``forward``); ``_lean_parts()`` binds once, on first use, and keeps the result out of the module tree."""

    def _bind(self):
        raise NotImplementedError

    def _lean_parts(self):
        parts = self.__dict__.get("_lean")
        if parts is None:
            parts = self.__dict__["_lean"] = self._bind() or ()
        return parts or None
