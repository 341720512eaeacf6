"""DDPG (continuous actions): deterministic tanh actor, Gaussian exploration, soft target updates."""
from __future__ import annotations

import torch
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.modules import AdditiveGaussianModule, TanhModule, ValueOperator
from torchrl.objectives import DDPGLoss, ValueEstimators

from ssrs_torchrl.algos.base import Backbone, ForeachSoftUpdate
from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory
from ssrs_torchrl.optim import make_adam


def make_ddpg(env, cfg, *, network: NetworkFactory = DEFAULT_NETWORK) -> Backbone:
    action_spec = env.action_spec_unbatched
    hidden = list(cfg.hidden_sizes)
    actor = TensorDictSequential(
        TensorDictModule(
            network(out_features=action_spec.shape[-1], num_cells=hidden),
            in_keys=[STATE_KEY], out_keys=["param"],
        ),
        TanhModule(in_keys=["param"], out_keys=["action"], spec=action_spec),
    )
    critic = ValueOperator(
        network(out_features=1, num_cells=hidden), in_keys=[STATE_KEY, "action"]
    )
    with torch.no_grad():  # materialise lazy layers
        td = env.fake_tensordict()
        critic(actor(td))
    noise = AdditiveGaussianModule(
        spec=action_spec, sigma_init=1.0, sigma_end=1.0, mean=0.0, std=float(cfg.exploration_noise)
    )
    loss = DDPGLoss(actor, critic, loss_function=cfg.loss_function, delay_actor=True, delay_value=True)
    loss.make_value_estimator(ValueEstimators.TD0, gamma=float(cfg.gamma))
    optimizer = make_adam(
        [
            {"params": loss.actor_network_params.flatten_keys().values(), "lr": float(cfg.lr_actor)},
            {"params": loss.value_network_params.flatten_keys().values(), "lr": float(cfg.lr_critic)},
        ]
    )
    return Backbone(
        loss=loss,
        explore_policy=TensorDictSequential(actor, noise),
        eval_policy=actor,
        optimizer=optimizer,
        target_updater=ForeachSoftUpdate(loss, tau=float(cfg.tau)),
        exploration_module=noise,
        derived_keys=("param",),  # the pre-tanh actor output
    )
