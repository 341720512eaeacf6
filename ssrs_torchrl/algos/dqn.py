"""DQN (discrete actions): Q network, ε-greedy, hard target updates, optional double-DQN targets."""
from __future__ import annotations

import torch
from torchrl.modules import QValueActor
from torchrl.objectives import DQNLoss, ValueEstimators

from ssrs_torchrl.algos.base import Backbone, make_value_backbone, pick_first_max
from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory


def make_dqn(env, cfg, *, network: NetworkFactory = DEFAULT_NETWORK) -> Backbone:
    action_spec = env.action_spec_unbatched
    net = network(out_features=action_spec.space.n, num_cells=cfg.hidden_sizes)
    actor = pick_first_max(QValueActor(net, in_keys=[STATE_KEY], spec=action_spec))
    with torch.no_grad():
        actor(env.fake_tensordict())
    loss = DQNLoss(actor, loss_function=cfg.loss_function, delay_value=True, double_dqn=bool(cfg.double_dqn),
                   action_space=action_spec)
    loss.make_value_estimator(ValueEstimators.TD0, gamma=float(cfg.gamma))
    return make_value_backbone(loss, actor, cfg, derived_keys=("action_value", "chosen_action_value"))
