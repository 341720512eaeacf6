"""How much SSRS shapes, held where the user asks: an offset on the estimator's non-base log-probabilities.

A transition is shaped when its decoded reward α(q, λ) is not r0. Adding an offset δ to every non-base
log q (and renormalising) moves each row's non-base mass monotonically, so the set of shaped rows only
grows with δ. Each row has a closed-form *threshold offset* δ_i, the smallest δ at which it would be
shaped; the fraction shaped at δ is the fraction of rows with δ_i < δ. Holding a target share f is then
a quantile: δ = the f-quantile of δ_i. The controller takes that quantile over the most recent candidate
rows, pooled across batches until they are enough for f (:func:`controller_window`): a quantile of one
small batch is biased when f is small (the average of per-batch quantiles of 25 rows held 3.6× a φ* of
0.001), a pooled one is not. It acts at inference only: the estimator is trained as before and stays a
classifier of what is rewarded; the offset says how confident "rewarded" must look before it is used.
"""
from __future__ import annotations

import math

import torch
from torch import nn

from ssrs_torchrl.ssrs.estimator import RewardSet

#: threshold offsets are clipped here: past ±30 nats a row is always / never shaped in float32
OFFSET_LIMIT = 30.0
#: the pooled window holds this many rows that should be shaped: the quantile's relative error is ~1/√50
MIN_SHAPED_IN_WINDOW = 50
#: a window that needs more batches than this lags the estimator too far: such a φ* is refused (schema)
MAX_WINDOW_BATCHES = 1000


def controller_window(target: float | None, p_u: float) -> int:
    """Candidate rows the φ* quantile is taken over: enough that ``MIN_SHAPED_IN_WINDOW`` of them are the
    ``target / p_u`` share to shape (0: no target).

    Examples:
        >>> controller_window(0.02, 0.1), controller_window(0.001, 0.1), controller_window(0.1, 0.1)
        (250, 5000, 50)
    """
    if not target:
        return 0
    return math.ceil(MIN_SHAPED_IN_WINDOW / min(target / p_u, 1.0) - 1e-9)  # 50 / 0.2 is 250.00000000000003


def threshold_offsets(log_q: torch.Tensor, threshold: float) -> torch.Tensor:
    """Per row, the smallest offset δ on the non-base log q at which α(q, λ) is not r0 (``+inf``: never).

    With q_0 the base probability, q_k the largest non-base one and S the non-base total, the shifted
    q'_k = q_k e^δ / (q_0 + S e^δ) must exceed λ (``e^δ (q_k − λS) > λ q_0``) and q'_0 (``q_k e^δ > q_0``).

    Examples:
        >>> log_q = torch.tensor([[0.9, 0.1], [0.5, 0.5]]).log()
        >>> threshold_offsets(log_q, 0.8)  # row 0 needs log(0.8·0.9 / (0.1 − 0.8·0.1)) = 3.58
        tensor([3.5835, 1.3863])
    """
    q = log_q.exp()
    q0, rest = q[..., 0], q[..., 1:]
    qk, total = rest.max(-1).values, rest.sum(-1)
    gap = qk - threshold * total
    confident = torch.where(gap > 0, (threshold * q0).log() - gap.clamp_min(1e-38).log(), torch.full_like(gap, torch.inf))
    return torch.maximum(confident, q0.log() - qk.log())


class ShapedFractionController(nn.Module):
    """Decodes α(q, λ) with an offset on the non-base log q; with a ``target``, steers the offset so that
    a ``target`` share of the *unlabelled* rows gets shaped.

    Candidates reach it already thinned by p_u (each unlabelled row is a candidate with probability p_u),
    so the share it holds among candidates is ``target / p_u``; a target above p_u cannot be reached and
    is capped (validation refuses it when p_u is a constant). At each decode the offset is set to that
    quantile of the threshold offsets of the most recent ``max(window, batch)`` candidates: this batch's
    and, where it has fewer than ``window``, those of the batches before it. ``target=None`` fixes the
    offset at 0: the plain decoding rule. ``target=0`` shapes nothing. While Z holds only r0 nothing can
    be shaped and the controller does not move: it starts at the first reward. The offset lifts every
    non-base value alike, so a row whose non-base mass is split between values such that none can pass λ
    is never shaped: the controller says how sure "rewarded" must be, never which reward.

    Args:
        target (float, optional): φ*, the share of unlabelled rows to shape, in [0, 1].

    Keyword Args:
        p_u (float): the candidate share the window is sized for (:func:`controller_window`). Defaults to ``1``.

    Examples:
        >>> z = RewardSet(2, base_reward=0.0)
        >>> _ = z.update(torch.tensor([1.0]))
        >>> ctrl = ShapedFractionController(0.25)
        >>> log_q = torch.linspace(0.05, 0.95, 200).unsqueeze(-1)
        >>> log_q = torch.cat([1 - log_q, log_q], -1).log()  # q(rewarded) from 0.05 to 0.95
        >>> (ctrl.decode(log_q, z, threshold=0.8, p_u=1.0) != 0).float().mean()
        tensor(0.2500)
    """

    def __init__(self, target: float | None = None, *, p_u: float = 1.0):
        super().__init__()
        if target is not None and not 0.0 <= target <= 1.0:
            raise ValueError(f"ShapedFractionController target={target} (φ*) must lie in [0, 1].")
        if target and not 0.0 < p_u <= 1.0:
            raise ValueError(f"ShapedFractionController p_u={p_u} must lie in (0, 1] for a φ* target.")
        self.target = target
        self.register_buffer("offset", torch.tensor(-torch.inf if target == 0 else 0.0))
        # the pooled candidates (newest first) and how many of its slots are filled: in the checkpoint
        self.register_buffer("window", torch.zeros(controller_window(target, p_u)))
        self.register_buffer("filled", torch.zeros((), dtype=torch.long))

    def shift(self, log_q: torch.Tensor) -> torch.Tensor:
        """log q with the offset added to every non-base slot, renormalised."""
        if float(self.offset) == 0.0:
            return log_q
        bump = torch.zeros(log_q.shape[-1], dtype=log_q.dtype, device=log_q.device)
        bump[1:] = self.offset.clamp(-1e4, 1e4)
        return (log_q + bump).log_softmax(-1)

    @torch.no_grad()
    def decode(self, log_q: torch.Tensor, reward_set: RewardSet, threshold: float, *, p_u: float = 1.0,
               update: bool = True) -> torch.Tensor:
        """α(q, λ) of each row. With ``update`` and a target (and a reward in Z), the offset is first set to
        the quantile that shapes the target share of these rows pooled with the window's."""
        if update and self.target and log_q.shape[0] and p_u > 0 and len(reward_set) > 1:
            offsets = threshold_offsets(log_q, threshold).clamp(-OFFSET_LIMIT, OFFSET_LIMIT).to(self.window.dtype)
            pooled = torch.cat([offsets, self.window[: int(self.filled)]])
            self.offset.copy_(pooled[: max(self.window.numel(), offsets.numel())].quantile(min(self.target / p_u, 1.0)))
            kept = pooled[: self.window.numel()]
            self.window[: kept.numel()] = kept
            self.filled.fill_(kept.numel())
        return reward_set.decode(self.shift(log_q).exp(), threshold)

    def _load_from_state_dict(self, state_dict, prefix, *args, **kwargs):
        # a checkpoint of the exponential-average controller (before the window): no window, an unused flag
        state_dict.pop(prefix + "started", None)
        for name in ("window", "filled"):
            state_dict.setdefault(prefix + name, getattr(self, name).clone())
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    def extra_repr(self) -> str:
        return f"target={self.target}, window={self.window.numel()}, offset={float(self.offset):.3f}"
