"""The SSRS method: the reward set and its estimator (:mod:`.estimator`), the estimator's loss (:mod:`.objectives`),
the relabel transforms (:mod:`.relabel`), the potential-based variant (:mod:`.potential`), the φ* controller
(:mod:`.control`), and :class:`SSRS` (:mod:`.component`), which wires them into any TorchRL loop. The trainer's
plug-ins (:mod:`ssrs_torchrl.train.shaping`) are thin over these.

Names load on first use, so importing a submodule (the config schema reads :mod:`.control`) stays light.
"""
from importlib import import_module

#: public name -> the submodule defining it
_WHERE = {
    "SSRS": "component", "MODES": "config", "SSRSConfig": "config",
    "RewardSet": "estimator", "RewardEstimator": "estimator", "RewardNet": "estimator", "EstimatorOutput": "estimator",
    "SSRSLoss": "objectives",
    "SSRSRelabel": "relabel", "BufferRelabel": "relabel", "adaptive_p_u": "relabel",
    "PotentialShaping": "potential", "state_potential": "potential",
    "ShapedFractionController": "control",
}
__all__ = sorted(_WHERE)


def __getattr__(name):
    if name in _WHERE:
        return getattr(import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
