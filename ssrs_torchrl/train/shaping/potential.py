"""``shaping=ssrs_potential``: potential-based shaping (Ng, Harada & Russell 1999) with the SSRS estimator's
R_V head as the potential: the :class:`~ssrs_torchrl.ssrs.SSRS` component in ``mode="potential"``
(:class:`~ssrs_torchrl.ssrs.potential.PotentialShaping` adds F = γΦ(s') − Φ(s) to every sampled reward).
Estimator, loss and training are SSRS's own."""
from __future__ import annotations

from ssrs_torchrl.ssrs.potential import PotentialShaping, potential, state_potential  # noqa: F401 (re-exported)
from ssrs_torchrl.train.shaping.ssrs import SSRSShaping


class SSRSPotentialShaping(SSRSShaping):
    """SSRS's estimator, loss and training; the buffer transform is :class:`PotentialShaping` (every sampled
    transition gets F) instead of the relabel (a p_u share of the unlabelled ones gets α(q, λ))."""

    name = "ssrs_potential"

    def __init__(self, cfg, ctx):
        super().__init__(cfg, ctx, mode="potential")  # gamma and potential_scale: read from the section by name
