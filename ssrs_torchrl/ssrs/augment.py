"""Weak and strong views of sampled states, as replay-buffer transforms.

Each view reads the state and the next state of a sampled batch and writes an augmented copy under its
own keys (``state_weak`` / ``state_strong`` by default); the source entries are never modified. The
action is never augmented. Random views draw from their own seeded :class:`torch.Generator`, since the
replay buffer's generator does not reach transforms.

A new augmentation is one small subclass of :class:`ViewTransform` that implements :meth:`augment` on a
``[batch, features]`` tensor.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from torch.nn import functional as F
from torchrl.envs.transforms import Transform

from ssrs_torchrl.seeding import seed_generator


def _view_keys(obs_key, suffix: str) -> tuple[list, list]:
    key = obs_key if isinstance(obs_key, str) else obs_key[-1]
    return [obs_key, ("next", obs_key)], [f"{key}_{suffix}", ("next", f"{key}_{suffix}")]


class ViewTransform(Transform):
    """Base class of the views: ``out_key = augment(in_key)`` for each key pair, on sampled batches.

    Args:
        in_keys (list of NestedKey): entries to augment. Defaults to ``["state", ("next", "state")]``.
        out_keys (list of NestedKey): where the views go. Defaults to the in keys with the suffix
            ``_<view>`` (``view`` is ``"weak"`` or ``"strong"``).

    Keyword Args:
        seed (int, optional): seed of this view's own generator.
    """

    view: str = "strong"

    def __init__(self, in_keys: Sequence | None = None, out_keys: Sequence | None = None, *, seed: int | None = None):
        default_in, default_out = _view_keys("state", self.view)
        in_keys = list(in_keys) if in_keys is not None else default_in
        if out_keys is None:
            out_keys = default_out if in_keys == default_in else [_view_keys(k, self.view)[1][0] for k in in_keys]
        if len(in_keys) != len(out_keys):
            raise ValueError(f"{type(self).__name__}: {len(in_keys)} in_keys but {len(out_keys)} out_keys.")
        super().__init__(in_keys=in_keys, out_keys=list(out_keys))
        self.generator = torch.Generator()
        self.set_seed(seed)

    def set_seed(self, seed: int | None) -> None:
        seed_generator(self.generator, seed)

    def augment(self, x: torch.Tensor) -> torch.Tensor:  # pragma: no cover - abstract
        raise NotImplementedError

    def _apply_transform(self, x: torch.Tensor) -> torch.Tensor:
        return self.augment(x)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        for in_key, out_key in zip(self.in_keys, self.out_keys):
            tensordict.set(out_key, self.augment(tensordict.get(in_key)))
        return tensordict

    def _randn_like(self, x: torch.Tensor) -> torch.Tensor:
        return torch.randn(x.shape, generator=self.generator, dtype=x.dtype).to(x.device)


class GaussianNoise(ViewTransform):
    """The weak view: ``x + σ·scale·ε``, ε ~ N(0, 1).

    Keyword Args:
        sigma (float): noise level. Defaults to ``0.1``.
        relative (bool): if ``True`` (default) the scale is each feature's standard deviation over the
            batch, so σ is a fraction of the feature scale whatever the units; else the scale is 1.

    Examples:
        >>> from tensordict import TensorDict
        >>> t = GaussianNoise(sigma=0.1, seed=0)
        >>> td = t(TensorDict({"state": torch.randn(8, 3), ("next", "state"): torch.randn(8, 3)}, [8]))
        >>> td["state_weak"].shape
        torch.Size([8, 3])
    """

    view = "weak"

    def __init__(self, in_keys=None, out_keys=None, *, sigma: float = 0.1, relative: bool = True, seed=None):
        if sigma < 0:
            raise ValueError(f"GaussianNoise sigma={sigma} must be >= 0.")
        super().__init__(in_keys, out_keys, seed=seed)
        self.sigma, self.relative = float(sigma), relative

    def augment(self, x: torch.Tensor) -> torch.Tensor:
        scale = x.std(0, correction=0, keepdim=True) if self.relative and x.ndim > 1 else 1.0
        return x + self.sigma * scale * self._randn_like(x)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(sigma={self.sigma}, relative={self.relative}, in_keys={self.in_keys})"


def chunk_ids(num_features: int, n_chunks: int) -> torch.Tensor:
    """Chunk index of each feature: ``n`` equal chunks, the last one taking the remainder."""
    n = max(1, min(int(n_chunks), num_features))
    width = num_features // n
    return (torch.arange(num_features) // width).clamp_max(n - 1)


def chunk_entropy_histogram(x: torch.Tensor, ids: torch.Tensor, bins: int = 256) -> torch.Tensor:
    """Entropy (bits) of the histogram of each ``batch × chunk`` submatrix: ``bins`` equal-width bins
    between the chunk's min and max (the authors' later variant). A constant chunk has entropy 0."""
    n = int(ids.max()) + 1
    flat = x.reshape(-1, x.shape[-1])
    lo = torch.full((n,), float("inf"), dtype=x.dtype, device=x.device).scatter_reduce(0, ids, flat.amin(0), reduce="amin")
    hi = torch.full((n,), -float("inf"), dtype=x.dtype, device=x.device).scatter_reduce(0, ids, flat.amax(0), reduce="amax")
    width = torch.where(hi > lo, hi - lo, 1.0)
    b = ((flat - lo[ids]) / width[ids] * bins).long().clamp_(0, bins - 1)  # [B, d] bin of each entry
    counts = torch.zeros(n * bins, dtype=x.dtype, device=x.device)
    counts.index_add_(0, (ids * bins + b).reshape(-1), torch.ones(b.numel(), dtype=x.dtype, device=x.device))
    p = counts.view(n, bins) / counts.view(n, bins).sum(-1, keepdim=True)
    return -torch.xlogy(p, p).sum(-1) / torch.log(torch.tensor(2.0, dtype=x.dtype))


def chunk_entropy(x: torch.Tensor, ids: torch.Tensor) -> torch.Tensor:
    """Shannon entropy (nats) of each ``batch × chunk`` submatrix of ``x`` [B, d], read as a distribution.

    A chunk with negative entries is shifted by its minimum to be non-negative, then normalised to sum
    to 1 (the paper's H(A)); an all-zero chunk has entropy 0.
    """
    n = int(ids.max()) + 1
    flat = x.reshape(-1, x.shape[-1])
    chunk_min = torch.full((n,), float("inf"), dtype=x.dtype, device=x.device)
    chunk_min = chunk_min.scatter_reduce(0, ids, flat.amin(0), reduce="amin")
    a = flat - chunk_min.clamp_max(0)[ids]
    total = torch.zeros(n, dtype=x.dtype, device=x.device).index_add(0, ids, a.sum(0))
    p = a / torch.where(total > 0, total, 1.0)[ids]
    return -torch.zeros(n, dtype=x.dtype, device=x.device).index_add(0, ids, torch.xlogy(p, p).sum(0))


class EntropyAugmentation(ViewTransform):
    """The paper's strong view: each of ``n`` feature chunks multiplied by its Shannon entropy.

    For a sampled batch ``S`` [B, d] the features are split into ``n_chunks`` equal chunks (the last one
    takes the remainder); chunk ``s^k`` becomes ``H(s^k)·s^k`` with ``H`` the entropy of the ``B × |k|``
    submatrix normalised as a distribution (direct normalisation, :func:`chunk_entropy`). The state and
    the next state are augmented separately. Deterministic given the batch.

    Keyword Args:
        n_chunks (int): the paper's n. Defaults to ``16``.
        mode (str): ``"direct"`` (default, the paper's normalisation) or ``"histogram"`` (entropy in
            bits of a ``bins``-bin histogram of the chunk, :func:`chunk_entropy_histogram`).
        bins (int): histogram bins. Defaults to ``256``.

    Examples:
        >>> from tensordict import TensorDict
        >>> t = EntropyAugmentation(n_chunks=2)
        >>> s = torch.tensor([[1.0, 2.0], [3.0, 2.0]])
        >>> t(TensorDict({"state": s, ("next", "state"): s}, [2]))["state_strong"]
        tensor([[0.5623, 1.3863],
                [1.6870, 1.3863]])
    """

    view = "strong"

    def __init__(self, in_keys=None, out_keys=None, *, n_chunks: int = 16, mode: str = "direct", bins: int = 256,
                 seed=None):
        if int(n_chunks) < 1:
            raise ValueError(f"EntropyAugmentation n_chunks={n_chunks} must be >= 1.")
        if mode not in ("direct", "histogram"):
            raise ValueError(f"EntropyAugmentation mode={mode!r}; choose 'direct' or 'histogram'.")
        if int(bins) < 2:
            raise ValueError(f"EntropyAugmentation bins={bins} must be >= 2.")
        super().__init__(in_keys, out_keys, seed=seed)
        self.n_chunks, self.mode, self.bins = int(n_chunks), mode, int(bins)

    def augment(self, x: torch.Tensor) -> torch.Tensor:
        ids = chunk_ids(x.shape[-1], self.n_chunks).to(x.device)
        h = chunk_entropy(x, ids) if self.mode == "direct" else chunk_entropy_histogram(x, ids, self.bins)
        return x * h[ids]

    def __repr__(self) -> str:
        return f"{type(self).__name__}(n_chunks={self.n_chunks}, mode={self.mode!r}, in_keys={self.in_keys})"


class Cutout(ViewTransform):
    """Zero ``n_features`` randomly chosen features of each row (default ⌊log₂ d⌋).

    Examples:
        >>> from tensordict import TensorDict
        >>> td = Cutout(n_features=2, seed=0)(TensorDict({"state": torch.ones(3, 8), ("next", "state"): torch.ones(3, 8)}, [3]))
        >>> (td["state_strong"] == 0).sum(-1)
        tensor([2, 2, 2])
    """

    def __init__(self, in_keys=None, out_keys=None, *, n_features: int | None = None, seed=None):
        if n_features is not None and int(n_features) < 0:
            raise ValueError(f"Cutout n_features={n_features} must be >= 0.")
        super().__init__(in_keys, out_keys, seed=seed)
        self.n_features = None if n_features is None else int(n_features)

    def draw_mask(self, shape: torch.Size) -> torch.Tensor:
        """Boolean mask of the features to zero: exactly ``k`` per row, uniformly without replacement."""
        d = shape[-1]
        k = min(d, self.n_features if self.n_features is not None else int(math.log2(d)) if d > 1 else 0)
        rank = torch.rand(shape, generator=self.generator).argsort(-1).argsort(-1)
        return rank < k

    def augment(self, x: torch.Tensor) -> torch.Tensor:
        return x.masked_fill(self.draw_mask(x.shape).to(x.device), 0.0)


class Smooth(ViewTransform):
    """Moving average over the feature axis (window ``window``, edges replicated): a constant vector
    is unchanged, sharp features are blurred. Deterministic."""

    def __init__(self, in_keys=None, out_keys=None, *, window: int = 3, seed=None):
        if int(window) < 1 or int(window) % 2 == 0:
            raise ValueError(f"Smooth window={window} must be a positive odd integer.")
        super().__init__(in_keys, out_keys, seed=seed)
        self.window = int(window)

    def augment(self, x: torch.Tensor) -> torch.Tensor:
        flat = x.reshape(-1, 1, x.shape[-1])
        padded = F.pad(flat, (self.window // 2, self.window // 2), mode="replicate")
        return F.avg_pool1d(padded, self.window, stride=1).reshape(x.shape)


class Translate(ViewTransform):
    """Shift each row along the feature axis by a random offset in ``[-max_shift, max_shift]``
    (default 10 % of the features), filling the vacated features with 0."""

    def __init__(self, in_keys=None, out_keys=None, *, max_fraction: float = 0.1, seed=None):
        if not 0.0 <= max_fraction < 1.0:
            raise ValueError(f"Translate max_fraction={max_fraction} must lie in [0, 1).")
        super().__init__(in_keys, out_keys, seed=seed)
        self.max_fraction = float(max_fraction)

    def draw_offsets(self, shape: torch.Size) -> torch.Tensor:
        m = int(self.max_fraction * shape[-1])
        return torch.randint(-m, m + 1, shape[:-1], generator=self.generator)

    def augment(self, x: torch.Tensor) -> torch.Tensor:
        offsets = self.draw_offsets(x.shape).to(x.device)
        src = torch.arange(x.shape[-1], device=x.device) - offsets.unsqueeze(-1)  # out[j] = x[j - offset]
        valid = (src >= 0) & (src < x.shape[-1])
        return torch.gather(x, -1, src.clamp(0, x.shape[-1] - 1)).masked_fill(~valid, 0.0)


AUGMENTATIONS = {"gaussian": GaussianNoise, "entropy": EntropyAugmentation, "cutout": Cutout, "smooth": Smooth,
                 "translate": Translate}


def make_view(name: str, obs_key="state", *, view: str, seed: int | None = None, **kwargs) -> ViewTransform:
    """Build a registered augmentation as the ``weak`` or ``strong`` view of ``obs_key``."""
    if name not in AUGMENTATIONS:
        raise ValueError(f"Unknown augmentation {name!r}; choose one of {sorted(AUGMENTATIONS)}.")
    in_keys, out_keys = _view_keys(obs_key, view)
    return AUGMENTATIONS[name](in_keys, out_keys, seed=seed, **kwargs)
