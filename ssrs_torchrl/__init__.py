"""Semi-Supervised Reward Shaping (SSRS) for sparse-reward RL, as a TorchRL pipeline.

The public API, for a TorchRL loop of your own (``docs/own_loop.md``)::

    from ssrs_torchrl import SSRS

    ssrs = SSRS.from_env(env, base_reward=-1.0)   # Z, estimator, loss, optimiser, views, labelled store, cadence
    for t in ssrs.transforms():
        rb.append_transform(t)                     # sampled batches carry the shaped reward
    ssrs.observe(data)                             # after each collection
    ssrs.step(batch)                               # after each backbone update

and the pieces it is made of, to wire by hand: :class:`RewardSet` (Z), :class:`RewardEstimator`, :class:`SSRSLoss`,
the replay-buffer transforms :class:`SSRSRelabel`, :class:`BufferRelabel` and :class:`PotentialShaping`, the
:class:`ShapedFractionController` (φ*), and the views :class:`GaussianNoise` (weak), :class:`EntropyAugmentation`,
:class:`Cutout`, :class:`Smooth`, :class:`Translate` (strong) with :func:`make_view`. Names load on first use: importing
the package does not import torch.
"""
import sys
from importlib import import_module

__version__ = "0.1.0"

#: public name -> the module defining it
_API = {
    "SSRS": "ssrs_torchrl.ssrs.component",
    "SSRSConfig": "ssrs_torchrl.ssrs.config",
    "RewardSet": "ssrs_torchrl.ssrs.estimator",
    "RewardEstimator": "ssrs_torchrl.ssrs.estimator",
    "SSRSLoss": "ssrs_torchrl.ssrs.objectives",
    "SSRSRelabel": "ssrs_torchrl.ssrs.relabel",
    "BufferRelabel": "ssrs_torchrl.ssrs.relabel",
    "PotentialShaping": "ssrs_torchrl.ssrs.potential",
    "ShapedFractionController": "ssrs_torchrl.ssrs.control",
    "GaussianNoise": "ssrs_torchrl.ssrs.augment",
    "EntropyAugmentation": "ssrs_torchrl.ssrs.augment",
    "Cutout": "ssrs_torchrl.ssrs.augment",
    "Smooth": "ssrs_torchrl.ssrs.augment",
    "Translate": "ssrs_torchrl.ssrs.augment",
    "ViewTransform": "ssrs_torchrl.ssrs.augment",
    "make_view": "ssrs_torchrl.ssrs.augment",
    "BufferTransform": "ssrs_torchrl.ssrs.buffers",
}
__all__ = ["__version__", *_API]


def __getattr__(name):
    if name in _API:
        return getattr(import_module(_API[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))

# The modules that are commands (``python -m <module>``). tests/test_packaging.py checks this against the
# modules that have a ``__main__`` block.
COMMANDS = (
    "ssrs_torchrl",  # training: the same as ssrs-train
    "ssrs_torchrl.evaluate",
    "ssrs_torchrl.status",
    "ssrs_torchrl.analysis.aggregate",
    "ssrs_torchrl.analysis.confirm",
    "ssrs_torchrl.analysis.consensus",
    "ssrs_torchrl.analysis.inference",
    "ssrs_torchrl.analysis.paired",
    "ssrs_torchrl.analysis.pilot",
    "ssrs_torchrl.analysis.results",
    "ssrs_torchrl.analysis.stats",
)


def _refuse_a_module_that_is_not_a_command() -> None:
    """``python -m ssrs_torchrl.train.loop total_frames=500`` would import the module and exit 0, having trained
    nothing: refuse it (exit 2) and name the command. While ``-m`` imports the package, ``sys.argv[0]`` is
    ``"-m"`` and ``sys.orig_argv`` holds the module's name."""
    if sys.argv[:1] != ["-m"]:
        return
    argv = getattr(sys, "orig_argv", [])
    flag = next((i for i, a in enumerate(argv[1:], 1) if a.startswith("-m")), None)
    if flag is None:
        return
    module = argv[flag][2:] or (argv[flag + 1] if flag + 1 < len(argv) else "")
    if module.startswith(f"{__name__}.") and module not in COMMANDS and module != f"{__name__}.__main__":
        print(f"error: {module} is not a command. Train with `ssrs-train ...` (or `python -m ssrs_torchrl ...`, "
              f"`python train.py ...` in a checkout); the other commands are: {', '.join(COMMANDS[1:])}.",
              file=sys.stderr)
        sys.exit(2)


_refuse_a_module_that_is_not_a_command()
