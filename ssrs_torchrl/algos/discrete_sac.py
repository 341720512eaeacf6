"""Discrete SAC: categorical actor, twin Q networks over actions, learned temperature."""
from __future__ import annotations

import torch
from tensordict.nn import InteractionType, TensorDictModule
from torchrl.modules import OneHotCategorical, ProbabilisticActor
from torchrl.objectives import DiscreteSACLoss, ValueEstimators

from ssrs_torchrl.algos.base import Backbone, ForeachSoftUpdate, make_sac_optimizer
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
    loss = DiscreteSACLoss(
        actor, qvalue, action_space=action_spec, num_actions=n, num_qvalue_nets=2, loss_function=cfg.loss_function,
        alpha_init=float(cfg.alpha_init), target_entropy_weight=float(cfg.target_entropy_weight), delay_qvalue=True,
    )
    loss.make_value_estimator(ValueEstimators.TD0, gamma=float(cfg.gamma))
    return Backbone(
        loss=loss,
        explore_policy=actor,
        eval_policy=actor,  # DETERMINISTIC evaluation takes the most probable action
        optimizer=make_sac_optimizer(loss, cfg),
        target_updater=ForeachSoftUpdate(loss, tau=float(cfg.tau)),
        max_grad_norm=float(cfg.max_grad_norm),
        derived_keys=("logits",),
    )
