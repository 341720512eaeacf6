"""C51 (discrete actions): a distributional Q network over a fixed support, ε-greedy, hard target updates."""
from __future__ import annotations

import torch
from torch import nn
from torchrl.modules import DistributionalQValueActor
from torchrl.objectives import DistributionalDQNLoss

from ssrs_torchrl.algos.base import Backbone, make_value_backbone, pick_first_max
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
    loss = DistributionalDQNLoss(actor, gamma=float(cfg.gamma), delay_value=True)
    return make_value_backbone(loss, actor, cfg, reward_bounds=(float(cfg.v_min), float(cfg.v_max)),
                               derived_keys=("action_value", "chosen_action_value"))
