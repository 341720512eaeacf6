"""Seeds for a run's random streams, each derived from (run seed, stream name).

Offsets such as ``seed + 1`` make run s's second stream run s+1's first one, so two "independent" seeds
share random numbers. Hashing the stream's name into a :class:`numpy.random.SeedSequence` gives every
(seed, name) pair its own well-mixed 32-bit seed, stable across Python processes (no ``hash()``).
"""
from __future__ import annotations

import hashlib
import random

import numpy as np


def stream_seed(seed: int, name: str) -> int:
    """The seed of stream ``name`` in run ``seed``.

    Examples:
        >>> stream_seed(0, "eval_env") == stream_seed(0, "eval_env")
        True
        >>> stream_seed(0, "views/main/strong") != stream_seed(1, "views/main/weak")
        True
    """
    key = int.from_bytes(hashlib.sha256(name.encode()).digest()[:8], "little")
    return int(np.random.SeedSequence(entropy=int(seed), spawn_key=(key,)).generate_state(1)[0])


def seed_everything(seed: int) -> None:
    """Seed Python's, NumPy's and torch's global generators from ``seed``'s ``"global"`` stream."""
    import torch

    s = stream_seed(seed, "global")
    random.seed(s)
    np.random.seed(s)
    torch.manual_seed(s)
