"""Backbone builders, keyed by the ``algo.name`` config value, with the action type each one needs."""
from __future__ import annotations

from ssrs_torchrl.algos.base import Backbone
from ssrs_torchrl.algos.c51 import make_c51
from ssrs_torchrl.algos.ddpg import make_ddpg
from ssrs_torchrl.algos.discrete_sac import make_discrete_sac
from ssrs_torchrl.algos.dqn import make_dqn
from ssrs_torchrl.algos.sac import make_sac
from ssrs_torchrl.baselines.rcp import make_rcp
from ssrs_torchrl.registry import ALGO_ACTIONS

_BUILDERS = {"ddpg": make_ddpg, "sac": make_sac, "c51": make_c51, "dqn": make_dqn,
             "discrete_sac": make_discrete_sac, "rcp": make_rcp}
#: name -> (builder, action type it supports: continuous, discrete or any)
ALGOS = {name: (_BUILDERS[name], actions) for name, actions in ALGO_ACTIONS.items()}


def make_backbone(env, cfg) -> Backbone:
    """Build the backbone named by ``cfg.name`` for ``env``."""
    if cfg.name not in ALGOS:
        raise ValueError(f"Unknown algo {cfg.name!r}; choose one of {sorted(ALGOS)} (algo=<name>).")
    return ALGOS[cfg.name][0](env, cfg)


__all__ = ["ALGOS", "Backbone", "make_backbone"]
