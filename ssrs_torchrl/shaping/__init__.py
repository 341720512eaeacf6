"""Reward-shaping plug-ins: the interface and ``none`` (:mod:`.base`), SSRS (:mod:`.ssrs`); the baselines
SORS and HER live in :mod:`ssrs_torchrl.baselines`. SSRS is imported on first use, so a baseline that
imports the interface does not load the SSRS stack."""
from ssrs_torchrl.shaping.base import NoShaping, Shaping, ShapingContext, make_replay_buffer, make_shaping

__all__ = ["NoShaping", "SSRSShaping", "Shaping", "ShapingContext", "make_replay_buffer", "make_shaping"]


def __getattr__(name):
    if name == "SSRSShaping":
        from ssrs_torchrl.shaping.ssrs import SSRSShaping

        return SSRSShaping
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
