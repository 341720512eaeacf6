"""Reward-shaping plug-ins, by kind: the interface and ``none`` (:mod:`.base`), SSRS (:mod:`.ssrs`,
:mod:`.potential`, :mod:`.her_ssrs`), the baselines (:mod:`.sors`, :mod:`.her`, :mod:`.rcp`) and the placebo.
SSRS is imported on first use, so a baseline that imports the interface does not load the SSRS stack.
(Until the loop's wing, these lived in ``ssrs_torchrl.shaping`` and ``ssrs_torchrl.baselines``; saved runs that
name those paths still load: ``registry.MOVED``.)"""
from ssrs_torchrl.train.shaping.base import NoShaping, Shaping, ShapingContext, make_replay_buffer, make_shaping

__all__ = ["NoShaping", "SSRSShaping", "Shaping", "ShapingContext", "make_replay_buffer", "make_shaping"]


def __getattr__(name):
    if name == "SSRSShaping":
        from ssrs_torchrl.train.shaping.ssrs import SSRSShaping

        return SSRSShaping
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
