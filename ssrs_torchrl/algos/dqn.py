"""DQN (discrete actions): Q network, ε-greedy, hard target updates, optional double-DQN targets."""
from __future__ import annotations

import torch
from tensordict.nn import TensorDictSequential
from torch import nn
from torchrl.modules import MLP, QValueActor
from torchrl.objectives import DQNLoss, HardUpdate, ValueEstimators

from ssrs_torchrl.algos.base import Backbone, make_egreedy
from ssrs_torchrl.envs import STATE_KEY


def make_dqn(env, cfg) -> Backbone:
    action_spec = env.action_spec_unbatched
    net = MLP(num_cells=list(cfg.hidden_sizes), out_features=action_spec.space.n, activation_class=nn.ReLU)
    actor = QValueActor(net, in_keys=[STATE_KEY], spec=action_spec)
    with torch.no_grad():
        actor(env.fake_tensordict())
    greedy = make_egreedy(action_spec, cfg)
    loss = DQNLoss(actor, loss_function=cfg.loss_function, delay_value=True, double_dqn=bool(cfg.double_dqn),
                   action_space=action_spec)
    loss.make_value_estimator(ValueEstimators.TD0, gamma=float(cfg.gamma))
    return Backbone(
        loss=loss,
        explore_policy=TensorDictSequential(actor, greedy),
        eval_policy=actor,
        optimizer=torch.optim.Adam(loss.value_network_params.flatten_keys().values(), lr=float(cfg.lr)),
        target_updater=HardUpdate(loss, value_network_update_interval=int(cfg.target_update_interval)),
        exploration_module=greedy,
        max_grad_norm=float(cfg.max_grad_norm),
    )
