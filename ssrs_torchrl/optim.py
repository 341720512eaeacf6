"""The optimiser of every learner in the project (backbones, the SSRS estimator, SORS, RCP)."""
from __future__ import annotations

import torch


def make_adam(params, lr: float = 1e-3) -> torch.optim.Adam:
    """Adam with PyTorch's fused kernel: one pass over all parameters instead of a Python loop over
    them. On these small CPU networks the loop costs ~1 ms per step (a DDPG update is ~8 ms); the fused
    step is ~0.2 ms (``benchmarks/perf.py``). ``params``: tensors or param groups, as for Adam.

    Examples:
        >>> net = torch.nn.Linear(3, 1)
        >>> opt = make_adam(net.parameters(), lr=1e-2)
        >>> net(torch.ones(2, 3)).sum().backward(); opt.step()
    """
    return torch.optim.Adam(params, lr=lr, fused=True)
