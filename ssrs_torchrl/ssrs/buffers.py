"""Replay-buffer helpers shared by the SSRS method and the trainer's plug-ins: the base class of the
transforms that only run on sampled batches, a storage hook that checkpoints filled rows only, and a buffer as a
``torchrl.checkpoint`` component (:class:`BufferDump`: SSRS's labelled store and the loop's replay buffer), with the
rule that keeps a checkpoint from unpickling anything (:func:`refuse_unsafe_files`)."""
from __future__ import annotations

from pathlib import Path

from tensordict import TensorDictBase
from torchrl.envs.transforms import Transform

from ssrs_torchrl.errors import ConfigError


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
            out = td[:1].expand(capacity).clone().zero_()  # the shape of one row, capacity times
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


class UnsafeCheckpoint(ConfigError):
    """A checkpoint holding a file that loading would unpickle (or one no checkpoint of ours holds): refused
    outright, never skipped for an older one, since the directory is not what this code wrote."""


#: every file a checkpoint of ours holds: memory-mapped tensors, JSON, the empty-buffer marker, and the
#: integrity record's draft (left by a kill between the two writes, never read)
SAFE_SUFFIXES = (".memmap", ".json")
SAFE_NAMES = ("EMPTY", ".integrity.json.tmp")


def refuse_unsafe_files(path: Path) -> None:
    """Raise :class:`UnsafeCheckpoint` naming the first file under ``path`` that is not a tensor or JSON.

    >>> import tempfile; d = Path(tempfile.mkdtemp()); (d / "a.memmap").touch(); refuse_unsafe_files(d)
    >>> (d / "other.pickle").touch(); refuse_unsafe_files(d)
    Traceback (most recent call last):
    ...
    ssrs_torchrl.ssrs.buffers.UnsafeCheckpoint: ...other.pickle: ...
    """
    for file in sorted(Path(path).rglob("*")):
        if (file.is_file() or file.is_symlink()) and not (file.suffix in SAFE_SUFFIXES or file.name in SAFE_NAMES):
            raise UnsafeCheckpoint(
                f"{file}: a checkpoint holds only memory-mapped tensors and JSON, and this file would be unpickled "
                "(or is foreign to it); nothing was loaded from it, and nothing in the run was changed. A run "
                "directory from someone else cannot run code here: ask its author for a clean copy (or, if you "
                "wrote it yourself, delete the file and retry).")


class IncompatibleCheckpoint(UnsafeCheckpoint):
    """A checkpoint that does not fit the components this config builds (a replay buffer of another env's
    observation width): refused before training starts, whatever else of it was loaded."""


class BufferDump:
    """A replay buffer as a checkpoint component, tensors only.

    torchrl refuses to dump an uninitialised storage (the labelled store is empty until the first
    rewarded transition), so an empty buffer is a marker file. ``ReplayBuffer.loads`` unpickles what it
    finds (a ``prefetch.pkl``, a ``transform.t``, tensordict's ``other.pickle``): we write none of them, and
    :func:`refuse_unsafe_files` refuses a dump that holds one before torchrl reads anything.
    """

    PICKLE = "prefetch.pkl"

    def __init__(self, rb, widths: dict | None = None):
        self.rb, self.widths = rb, widths or {}

    def dump(self, path) -> None:
        path = Path(path)
        path.mkdir(parents=True, exist_ok=True)
        if len(self.rb):
            self.rb.dumps(path)
            (path / self.PICKLE).unlink(missing_ok=True)
        else:
            (path / "EMPTY").touch()

    def load(self, path) -> None:
        path = Path(path)
        refuse_unsafe_files(path)
        if not (path / "EMPTY").exists():
            self.rb.loads(path)
            self.check_widths(path)

    def check_widths(self, path: Path) -> None:
        """Raise :class:`IncompatibleCheckpoint` where a restored entry's last dimension is not the env's
        (the loop's ``entry_widths``), for each key and its ``("next", key)``: a buffer of another env would crash at
        the first extend, with the other components already restored."""
        data = getattr(self.rb.storage, "_storage", None)
        for key, width in self.widths.items() if data is not None else ():
            for stored_key in (key, ("next", *((key,) if isinstance(key, str) else key))):
                stored = data.get(stored_key, None)
                if stored is not None and stored.ndim >= 2 and stored.shape[-1] != width:
                    raise IncompatibleCheckpoint(
                        f"{path}: the replay buffer's {stored_key!r} rows are {stored.shape[-1]} wide, the env's are "
                        f"{width}: the buffer is another env's (or the checkpoint was edited). Nothing was trained "
                        "or written; resume it with the config it was made with, or start a new run.")
