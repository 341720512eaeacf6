"""Replay-buffer helpers shared by the SSRS method and the trainer's plug-ins: the base class of the
transforms that only run on sampled batches, and a storage hook that checkpoints filled rows only."""
from __future__ import annotations

from tensordict import TensorDictBase
from torchrl.envs.transforms import Transform


def dump_filled_rows_only(rb):
    """Make ``rb.dumps`` write only the filled rows of a lazy storage (not all ``capacity`` rows it allocated
    at its first write), and ``rb.loads`` put them back at the head of the storage; a full (wrapped) buffer
    is written as it is. A 30k buffer holding 2k transitions then costs 2k rows on disk, not 30k."""
    storage = rb.storage

    def save(td, path=None):
        n = len(storage)
        return td if n >= td.shape[0] else td[:n]

    def load(td, out=None):
        capacity = storage.max_size
        if td.shape[0] >= capacity:
            return td
        if out is None:  # a fresh buffer: allocate the full storage here, as its first write would
            out = td[:1].expand(capacity).clone().zero_()  # noqa: the shape of one row, capacity times
        out[: td.shape[0]] = td
        return out

    rb.register_save_hook(save)
    rb.register_load_hook(load)
    return rb


class BufferTransform(Transform):
    """A transform of sampled replay-buffer batches only (the reward shapings): attached to an env, where it
    would rewrite the rewards the agent collects, it refuses with ``ENV_ERR``."""

    ENV_ERR = "this transform rewrites sampled replay-buffer rewards and cannot be attached to an env"

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        raise ValueError(self.ENV_ERR)

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.parent is not None:
            raise ValueError(self.ENV_ERR)
        return tensordict

    def set_container(self, container) -> None:
        from torchrl.envs import EnvBase

        if isinstance(container, EnvBase) or getattr(container, "parent", None) is not None:
            raise ValueError(self.ENV_ERR)
        super().set_container(container)
