"""SAC (continuous actions): tanh-Gaussian actor, twin Q critics, learned temperature."""
from __future__ import annotations

import torch
from tensordict.nn import InteractionType, NormalParamExtractor, TensorDictModule
from torch import nn
from torchrl.modules import ProbabilisticActor, TanhNormal, ValueOperator
from torchrl.objectives import SACLoss, ValueEstimators

from ssrs_torchrl.algos.base import Backbone, ForeachSoftUpdate, make_sac_optimizer
from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory


def make_sac(env, cfg, *, network: NetworkFactory = DEFAULT_NETWORK) -> Backbone:
    action_spec = env.action_spec_unbatched
    hidden = list(cfg.hidden_sizes)
    actor_net = nn.Sequential(
        network(out_features=2 * action_spec.shape[-1], num_cells=hidden),
        NormalParamExtractor(scale_mapping="biased_softplus_1.0", scale_lb=1e-4),
    )
    actor = ProbabilisticActor(
        TensorDictModule(actor_net, in_keys=[STATE_KEY], out_keys=["loc", "scale"]),
        in_keys=["loc", "scale"],
        spec=action_spec,
        distribution_class=TanhNormal,
        distribution_kwargs={"low": action_spec.space.low, "high": action_spec.space.high, "tanh_loc": False},
        default_interaction_type=InteractionType.RANDOM,
        return_log_prob=False,
    )
    critic = ValueOperator(
        network(out_features=1, num_cells=hidden), in_keys=[STATE_KEY, "action"]
    )
    with torch.no_grad():
        critic(actor(env.fake_tensordict()))
    loss = SACLoss(
        actor, critic, num_qvalue_nets=2, loss_function=cfg.loss_function, alpha_init=float(cfg.alpha_init),
        delay_actor=False, delay_qvalue=True, action_spec=action_spec,
    )
    loss.make_value_estimator(ValueEstimators.TD0, gamma=float(cfg.gamma))
    return Backbone(
        loss=loss,
        explore_policy=actor,
        eval_policy=actor,  # evaluated under ExplorationType.DETERMINISTIC: the tanh of the mean
        optimizer=make_sac_optimizer(loss, cfg),
        target_updater=ForeachSoftUpdate(loss, tau=float(cfg.tau)),
        derived_keys=("loc", "scale"),
    )
