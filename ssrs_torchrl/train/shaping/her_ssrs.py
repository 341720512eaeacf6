"""``shaping=her_ssrs``: SSRS on top of HER, two replay-buffer relabellings composed.

HER first replaces the desired goal of a ``her_ratio`` share of each sampled batch and recomputes its reward with
the env's own rule; SSRS's relabel then shapes what is still unrewarded. The order is the point: shaped before
HER, a reward would belong to a goal that HER then swaps out. torchrl's :class:`~torchrl.data.HERReplayBuffer`
relabels *after* the buffer's transforms, so the SSRS relabel runs in :meth:`post_sample`, on the rebuilt state.

The estimator, its loss and its training are SSRS's. It trains on the batch's rewards as HER left them: for a
relabelled goal those are the env's own reward for that goal, true labels, so HER also feeds the estimator
rewarded transitions (the labelled store still holds only collected ones).
"""
from __future__ import annotations

from tensordict import TensorDictBase

from ssrs_torchrl.train.shaping.her import HERShaping
from ssrs_torchrl.train.shaping.ssrs import SSRSShaping


class HERSSRSShaping(SSRSShaping):
    """HER's buffer and goal relabelling (:class:`HERShaping`), then SSRS's relabel on each sampled batch."""

    name = "her_ssrs"

    def __init__(self, cfg, ctx):
        super().__init__(cfg, ctx)
        self.her = HERShaping(cfg, ctx)

    def transforms(self) -> list:
        return []  # the relabel runs after HER's goal relabelling: post_sample

    def make_replay_buffer(self, cfg, transforms):
        return self.her.make_replay_buffer(cfg, transforms)

    def sample_chunk(self, step: int, remaining: int) -> int:
        return 1  # HER draws its goals per sample: a big sample split is not the small ones

    def post_sample(self, batch: TensorDictBase) -> TensorDictBase:
        return self.relabel.forward(self.her.post_sample(batch))
