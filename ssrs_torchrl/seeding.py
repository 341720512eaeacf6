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


def seed_generator(generator, seed: int | None):
    """``generator`` seeded with ``seed``, or from the OS's entropy where ``seed`` is None; returned.

    Examples:
        >>> import torch
        >>> torch.equal(torch.rand(2, generator=seed_generator(torch.Generator(), 3)),
        ...             torch.rand(2, generator=torch.Generator().manual_seed(3)))
        True
    """
    if seed is None:
        generator.seed()
    else:
        generator.manual_seed(int(seed))
    return generator


def seed_everything(seed: int) -> None:
    """Seed Python's, NumPy's and torch's global generators from ``seed``'s ``"global"`` stream."""
    import torch

    s = stream_seed(seed, "global")
    random.seed(s)
    np.random.seed(s)
    torch.manual_seed(s)


class PrivateRNG:
    """A private stream for torch's global CPU generator: code run ``with`` it (dropout, ``torch.rand``, a
    replay buffer's sampler) draws from this stream, and the global one is left as it was.

    The run gives its shaping plug-in one, so the plug-in's own randomness (its networks' initialisation,
    the estimator's dropout and labelled-store samples) never shifts the agent's: a plain run and a shaped
    run of the same seed then act alike until shaping first changes a reward (paired seeds). Nested
    ``with`` blocks run in the same stream. CUDA generators are not swapped.

    Examples:
        >>> import torch
        >>> rng = PrivateRNG(0)
        >>> _ = torch.manual_seed(1)
        >>> expected = torch.rand(2)
        >>> _ = torch.manual_seed(1)
        >>> with rng:
        ...     _ = torch.rand(100)  # the plug-in's draws
        >>> torch.equal(torch.rand(2), expected)  # the global stream did not move
        True
    """

    def __init__(self, seed: int):
        import torch

        self.generator = torch.Generator().manual_seed(int(seed))  # the stream's state between blocks
        self._outer = None
        self._depth = 0

    def __enter__(self) -> PrivateRNG:
        import torch

        if self._depth == 0:
            self._outer = torch.get_rng_state()
            torch.set_rng_state(self.generator.get_state())
        self._depth += 1
        return self

    def __exit__(self, *exc) -> None:
        import torch

        self._depth -= 1
        if self._depth == 0:
            self.generator.set_state(torch.get_rng_state())
            torch.set_rng_state(self._outer)
            self._outer = None
