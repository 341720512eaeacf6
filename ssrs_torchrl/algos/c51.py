"""C51 (discrete actions): a distributional Q network over a fixed support, ε-greedy, hard target updates."""
from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.modules import DistributionalQValueActor
from torchrl.modules.tensordict_module.common import DistributionalDQNnet
from torchrl.objectives import DistributionalDQNLoss

from ssrs_torchrl.algos.base import Backbone, LeanLoss, bound_copy, make_value_backbone, pick_first_max
from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory


def make_c51_network(obs_dim: int, num_actions: int, num_atoms: int, hidden,
                      network: NetworkFactory = DEFAULT_NETWORK) -> nn.Module:
    """MLP whose output is reshaped to ``[..., num_atoms, num_actions]`` logits, as torchrl expects."""
    return nn.Sequential(
        network(in_features=obs_dim, out_features=num_atoms * num_actions, num_cells=hidden),
        nn.Unflatten(-1, (num_atoms, num_actions)),
    )


def make_c51(env, cfg, *, network: NetworkFactory = DEFAULT_NETWORK) -> Backbone:
    action_spec = env.action_spec_unbatched
    support = torch.linspace(float(cfg.v_min), float(cfg.v_max), int(cfg.num_atoms))
    net = make_c51_network(
        env.observation_spec[STATE_KEY].shape[-1], action_spec.space.n, int(cfg.num_atoms), cfg.hidden_sizes, network
    )
    actor = pick_first_max(DistributionalQValueActor(net, support=support, in_keys=[STATE_KEY], spec=action_spec))
    loss = LeanDistributionalDQNLoss(actor, gamma=float(cfg.gamma), delay_value=True)
    return make_value_backbone(loss, actor, cfg, reward_bounds=(float(cfg.v_min), float(cfg.v_max)),
                               derived_keys=("action_value", "chosen_action_value"))


class LeanDistributionalDQNLoss(LeanLoss, DistributionalDQNLoss):
    """torchrl's :class:`~torchrl.objectives.DistributionalDQNLoss` (C51 with double-Q targets and the
    categorical projection), the same loss and gradients, with the network run as a plain module.

    ``DistributionalDQNLoss`` clones the batch, builds the next-step TensorDict and swaps the online and
    target parameter sets into the actor (``to_module``) for each of its three passes: ~2 ms of a ~10 ms
    update on Venture (``benchmarks/perf.py``). Here the online network is the actor's own module and the
    target one a copy bound once to the target parameters (:func:`~ssrs_torchrl.algos.base.bound_copy`).

    The lean path needs what :func:`make_c51` builds: a ``DistributionalQValueActor`` over
    ``TensorDictModule(net, [state] → [action_value])``, one-hot actions, a target network and no n-step
    ``steps_to_next_obs``; for anything else it runs ``DistributionalDQNLoss.forward``.

    Examples:
        >>> from torchrl.data import OneHot
        >>> spec = OneHot(3)
        >>> net = make_c51_network(4, 3, 5, [8])
        >>> actor = DistributionalQValueActor(net, support=torch.linspace(-1, 1, 5), in_keys=["state"], spec=spec)
        >>> loss = LeanDistributionalDQNLoss(actor, gamma=0.9, delay_value=True)
        >>> td = TensorDict({"state": torch.randn(6, 4), "action": spec.rand((6,)),
        ...                  "next": {"state": torch.randn(6, 4), "reward": torch.zeros(6, 1),
        ...                           "done": torch.zeros(6, 1, dtype=torch.bool),
        ...                           "terminated": torch.zeros(6, 1, dtype=torch.bool)}}, [6])
        >>> loss(td)["loss"].shape
        torch.Size([])
    """

    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        parts = self._lean_parts()
        if parts is None or tensordict.batch_dims != 1 or tensordict.get("steps_to_next_obs", None) is not None:
            return super().forward(tensordict)
        state_key, net, target_net = parts
        support = self.value_network_params["support"]
        atoms, v_min, v_max = support.numel(), support[0].item(), support[-1].item()
        nxt = tensordict.get("next")
        reward = nxt.get(self.tensor_keys.reward)
        terminated = nxt.get(self.tensor_keys.terminated, default=nxt.get(self.tensor_keys.done))
        rows = torch.arange(tensordict.shape[0])
        action = tensordict.get(self.tensor_keys.action).float().argmax(-1)  # one-hot → index
        log_p = net(tensordict.get(state_key)).log_softmax(-2)[rows, :, action]  # log p(s, a; θ) over atoms
        with torch.no_grad():
            next_state = nxt.get(state_key)
            online = net(next_state).log_softmax(-2).exp()
            next_action = (online * support.unsqueeze(-1)).sum(-2).argmax(-1)  # double Q: θ picks, θ⁻ scores
            p_next = target_net(next_state).log_softmax(-2).exp()[rows, :, next_action]
            # project T z = r + γ (1 − terminated) z onto the support (mass split between neighbouring atoms)
            tz = (reward + (1 - terminated.to(reward.dtype)) * self.gamma * support).clamp_(v_min, v_max)
            b = (tz - v_min) / ((v_max - v_min) / (atoms - 1))
            low, up = b.floor().to(torch.int64), b.ceil().to(torch.int64)
            low[(up > 0) & (low == up)] -= 1  # b on an atom: keep its mass (as DistributionalDQNLoss does)
            up[(low < atoms - 1) & (low == up)] += 1
            m = torch.zeros_like(p_next)
            m.scatter_add_(1, low, p_next * (up.to(b.dtype) - b))
            m.scatter_add_(1, up, p_next * (b - low.to(b.dtype)))
        loss = -(m * log_p).sum(1)
        tensordict.set(self.tensor_keys.priority, loss.detach().unsqueeze(1), inplace=True)
        weights = self._maybe_get_priority_weight(tensordict)
        return TensorDict(loss=self._reduce_loss(loss, tensordict=tensordict, weights=weights))

    def _bind(self):
        actor = self.value_network
        steps = getattr(actor, "module", ())
        if not (isinstance(actor, DistributionalQValueActor) and len(steps) == 3 and type(steps[0]) is TensorDictModule
                and isinstance(steps[1], DistributionalDQNnet) and len(steps[0].in_keys) == 1
                and self.action_space == "one_hot" and self.delay_value):
            return None
        target = bound_copy(actor, self.target_value_network_params)
        return steps[0].in_keys[0], steps[0].module, target.module[0].module
