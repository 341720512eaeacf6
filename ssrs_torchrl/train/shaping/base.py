"""The shaping plug-in interface, the plain backbone's do-nothing plug-in, the context every plug-in gets,
and the builder. Light on purpose: a baseline imports this, not the SSRS stack.

A shaping plug-in gives the replay buffer its transforms, sees every collected batch (``observe``),
takes its own gradient steps beside the backbone's (``update``) and reports held-out diagnostics on
evaluation rollouts (``evaluate``). ``none`` does nothing, so the plain backbone runs through exactly
the same loop. Each ``conf/shaping/<name>.yaml`` names its class in ``_registry_.builder``.
"""
from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from torch import nn
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.envs.transforms import Compose, Transform

from ssrs_torchrl.envs import EnvInfo
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory
from ssrs_torchrl.registry import build
from ssrs_torchrl.ssrs.buffers import BufferTransform, dump_filled_rows_only  # noqa: F401 (re-exported)


def make_replay_buffer(cfg, transforms: list[Transform]) -> TensorDictReplayBuffer:
    """The default replay buffer: ``buffer_size`` rows, ``batch_size`` per sample, ``transforms`` at every
    sample, checkpointed filled rows only."""
    return dump_filled_rows_only(TensorDictReplayBuffer(
        storage=LazyTensorStorage(int(cfg.buffer_size)),
        batch_size=int(cfg.batch_size),
        transform=Compose(*transforms) if transforms else None,
    ))


class Shaping(nn.Module):
    """The plug-in interface, with do-nothing defaults; ``none`` is exactly this."""

    name = "none"
    backbone_reward_key = ("next", "reward")
    #: whether ``reward_scale`` (clip / scale) applies to what this plug-in hands the backbone; a learned
    #: reward that is already bounded (SORS) must not be sign-clipped
    rescale_reward = True

    def transforms(self) -> list[Transform]:
        """Replay-buffer transforms, run at every ``sample()`` in this order."""
        return []

    def make_replay_buffer(self, cfg, transforms: list[Transform]):
        """The replay buffer (HER needs its own class)."""
        return make_replay_buffer(cfg, transforms)

    def post_sample(self, batch: TensorDictBase) -> TensorDictBase:
        """Called on each sampled batch after the buffer is done with it (after HER's relabelling)."""
        return batch

    def sample_chunk(self, step: int, remaining: int) -> int:
        """How many of the next ``remaining`` backbone batches (the first for update ``step``) the loop may
        draw in one ``rb.sample`` and split: 1 (one call per batch) unless the plug-in's transforms give a
        big sample the same rows as that many small ones."""
        return 1

    def observe(self, data: TensorDictBase) -> None:
        """Sees each collected batch before it is written to the buffer."""

    def after_extend(self, rb, env_steps: int, progress: float) -> dict:
        return {}

    def generators(self) -> list[torch.Generator]:
        return []

    def counters(self) -> dict:
        """Running counts (estimator steps, relabel passes, ...), logged as they stand whenever they change:
        a count averaged over a batch's updates would not be the count."""
        return {}

    def checkpoint_components(self) -> dict:
        return {}

    def update(self, batch: TensorDictBase, step: int) -> dict:
        return {}

    def evaluate(self, rollout: TensorDictBase) -> dict:
        return {}

    #: whether :meth:`evaluate_probe` scores anything (the loop then builds the task's probe set, ``probe.py``)
    scores_probe = False

    def evaluate_probe(self, probe: TensorDictBase) -> dict:
        """Diagnostics on the task's fixed probe transitions (:mod:`ssrs_torchrl.train.probe`), shared by every arm."""
        return {}


class NoShaping(Shaping):
    """The plain backbone: no transform, no extra work."""

    def sample_chunk(self, step: int, remaining: int) -> int:
        return remaining  # no transform: one big iid sample is the small ones

    def __init__(self, cfg=None, ctx=None):
        super().__init__()


@dataclass(frozen=True)
class ShapingContext:
    """What a shaping plug-in may need of the run, one object for all of them (a plug-in takes
    ``(cfg, ctx)``: its own ``shaping/`` config section and this)."""

    info: EnvInfo  # dimensions and action type of the env
    base_reward: float | None  # r0 (None: a dense reward)
    seed: int = 0  # the run's seed: derive streams with ``seeding.stream_seed(seed, name)``
    augment: object = None  # the ``augment/`` config (SSRS's views)
    buffer_size: int | None = None  # the replay buffer's capacity
    env: object = None  # the training env, where a plug-in needs more than ``info`` (HER's goal rule)
    network: NetworkFactory = DEFAULT_NETWORK  # builds its networks: the ``model/`` config (ssrs_torchrl.models)


def make_shaping(cfg, augment_cfg, info: EnvInfo, base_reward: float, *, seed: int = 0, env=None,
                 buffer_size: int | None = None, network: NetworkFactory = DEFAULT_NETWORK) -> Shaping:
    """Build the shaping plug-in a ``shaping/`` config describes (its yaml names the class)."""
    ctx = ShapingContext(info=info, base_reward=None if base_reward is None else float(base_reward), seed=seed,
                         augment=augment_cfg, buffer_size=buffer_size, env=env, network=network)
    return build(cfg, "shaping", cfg, ctx)
