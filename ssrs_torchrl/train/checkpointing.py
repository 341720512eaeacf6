"""Full-state checkpoints through ``torchrl.checkpoint``: save, rotate, resume, and fall back on corruption.

A checkpoint holds the backbone (policy, critics, targets), its optimiser and exploration state, the
shaping plug-in (Z, estimator, its optimiser, the labelled store), the replay buffer (optional), every
random generator (Python, NumPy, torch, the transforms' own, the envs'), the observation normaliser and
the loop's counters, history and best scores. Tensors are stored as memory-mapped arrays beside a JSON
manifest, written atomically by torchrl.

Nothing read from a checkpoint is unpickled: a run directory may come from someone else. Before a load,
:func:`refuse_unsafe_files` refuses a checkpoint holding any file but memory-mapped tensors and JSON
(tensordict's ``other.pickle``, torch's ``.pt``, a buffer's ``prefetch.pkl`` or ``transform.t``), and
state dicts are read by :class:`SafeStateDict`, tensordict's load with pickling off. The SHA-256 record
(:func:`write_integrity`) catches damage, not tampering: whoever writes the directory can recompute it.
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import shutil
import sys
import warnings
from collections import defaultdict
from pathlib import Path

import tensordict
import torch
from torchrl.checkpoint import (
    Checkpoint,
    CheckpointRotation,
    DumpLoadCheckpointAdapter,
    GlobalRNGState,
    StateDictCheckpointAdapter,
)
from torchrl.checkpoint._checkpoint import _decode_state_dict_value  # the JSON schema -> state dict half of its load

from ssrs_torchrl.errors import ConfigError
from ssrs_torchrl.ssrs.buffers import BufferDump, UnsafeCheckpoint, refuse_unsafe_files  # the no-pickle rule
from ssrs_torchrl.train.rundir import path_for, write_atomic

log = logging.getLogger(__name__)
# torchrl warns when a buffer restored from disk is saved before its next write; the cursor it lacks
# only matters for storage save hooks that shift data, which our buffers do not use
warnings.filterwarnings("ignore", message="last_cursor is None", category=UserWarning)


class RunState:
    """The loop's own counters, history and best scores, as a JSON-compatible state dict."""

    def __init__(self):
        self.env_steps = 0
        self.updates = 0
        self.next_eval = 0
        self.eval_pending = False  # a stop signal came mid-evaluation: the resumed run plays it first
        self.elapsed = 0.0  # wall seconds spent in earlier sessions of this run
        self.history: list[dict] = []
        self.sessions: list[dict] = []  # the code version of each session (start and resumes): provenance.code_version
        self.best = {"eval/return": -float("inf"), "eval/success_rate": -float("inf")}

    def state_dict(self) -> dict:
        return dict(vars(self))

    def load_state_dict(self, state: dict) -> None:
        """Take a checkpoint's counters (a key that is not one of the loop's is data, and left out), once
        :func:`check_history` passes its evaluation history: its metric keys become file names on resume."""
        check_history(state.get("history", []))
        for key, value in state.items():
            if key in vars(self):
                setattr(self, key, value)


def check_history(history) -> None:
    """Refuse (:class:`UnsafeCheckpoint`) a run state's evaluation history that is not a list of mappings with
    an integer ``env_steps`` and numbers under metric keys that may name a file (:func:`rundir.check_name`):
    :func:`truncate_csv_logs` writes ``metrics/scalars/<key>.csv`` for each key."""
    from numbers import Real

    from ssrs_torchrl.train.rundir import UnsafeRunDirectory, check_name

    where = "the checkpoint's run state (components/*-run), history"
    if not isinstance(history, list):
        raise UnsafeCheckpoint(f"{where} is a {type(history).__name__}, not a list of evaluations; the checkpoint "
                               "was edited or damaged: nothing was loaded or written.")
    for i, entry in enumerate(history):
        steps = entry.get("env_steps") if isinstance(entry, dict) else None
        if not isinstance(steps, int) or isinstance(steps, bool) or steps < 0:
            raise UnsafeCheckpoint(f"{where}[{i}] has no env_steps count (a non-negative int); the checkpoint was "
                                   "edited or damaged: nothing was loaded or written.")
        for key, value in entry.items():
            try:
                check_name(key, f"{where}[{i}]")
            except UnsafeRunDirectory as err:
                raise UnsafeCheckpoint(str(err)) from None
            if not isinstance(value, Real):
                raise UnsafeCheckpoint(f"{where}[{i}][{key!r}] is a {type(value).__name__}, not a number; the "
                                       "checkpoint was edited or damaged: nothing was loaded or written.")


class GeneratorStates:
    """The states of a list of :class:`torch.Generator` (the transforms' own)."""

    def __init__(self, generators: list[torch.Generator]):
        self.generators = generators

    def state_dict(self) -> dict:
        return {str(i): g.get_state() for i, g in enumerate(self.generators)}

    def load_state_dict(self, state: dict) -> None:
        for i, g in enumerate(self.generators):
            g.set_state(state[str(i)])


class EnvRNGState:
    """The NumPy generators of gymnasium envs (goal sampling on Fetch, sticky actions on ALE)."""

    def __init__(self, envs):
        self.envs = envs

    def _np_random(self, env):
        return env.base_env._env.unwrapped.np_random

    def state_dict(self) -> dict:
        return {str(i): self._np_random(e).bit_generator.state for i, e in enumerate(self.envs)}

    def load_state_dict(self, state: dict) -> None:
        for i, env in enumerate(self.envs):
            self._np_random(env).bit_generator.state = state[str(i)]


class SafeStateDict(StateDictCheckpointAdapter):
    """torchrl's state-dict adapter (same id and format: every checkpoint it wrote loads), reading only the
    tensordict directory payload, with pickling off. torchrl's own load calls ``tensordict.load`` without
    ``allow_pickle=False`` (a pickled non-tensor entry runs code) and reads ``state.pt`` with ``torch.load``."""

    def load(self, component, path: Path, *, map_location, tensor_load_kwargs, args, kwargs):
        directory = path / self.state_directory
        if not directory.is_dir():
            raise UnsafeCheckpoint(f"{path}: no {self.state_directory}/ payload (only the tensordict directory "
                                   "format is read; archives and torch.save files are not)")
        try:
            tensors = tensordict.load(directory, allow_pickle=False)
        except RuntimeError as err:
            if "pickle" in str(err):
                raise UnsafeCheckpoint(f"{directory}: holds a pickled entry; refused ({err})") from err
            raise
        schema = json.loads((path / self.schema_filename).read_text(encoding="utf-8"))
        component.load_state_dict(_decode_state_dict_value(schema, tensors, map_location), *args, **kwargs)


def safe_checkpoint(**components) -> Checkpoint:
    """A :class:`Checkpoint` whose components load without unpickling: state dicts through
    :class:`SafeStateDict`, ``dump`` / ``load`` objects (:class:`BufferDump`) through their own guard."""
    checkpoint = Checkpoint()
    for name, value in components.items():
        dumps = callable(getattr(value, "dump", None)) and callable(getattr(value, "load", None))
        checkpoint.register(name, value, adapter=DumpLoadCheckpointAdapter() if dumps else SafeStateDict())
    return checkpoint


def unsafe_cause(err: BaseException, path: Path | None = None) -> UnsafeCheckpoint | None:
    """The :class:`UnsafeCheckpoint` behind ``err`` (torchrl wraps an adapter's error in a ``CheckpointError``),
    its message led by the checkpoint ``path`` where it does not name it yet."""
    while err is not None:
        if isinstance(err, UnsafeCheckpoint):
            return err if path is None or str(path) in str(err) else UnsafeCheckpoint(f"{path}: {err}")
        err = err.__cause__ or err.__context__
    return None


# Components added after checkpoints were already being written: a checkpoint without one still loads (the
# component keeps its fresh state, and the run says so) instead of being set aside as unreadable.
ADDED_COMPONENTS = ("shaping_rng",)


def make_checkpoint(*, backbone, shaping, rb, envs, state: RunState, save_buffer: bool,
                    shaping_rng: torch.Generator | None = None) -> Checkpoint:
    """Register every piece of training state with one :class:`~torchrl.checkpoint.Checkpoint`."""
    components = {
        "backbone": backbone.loss,
        "explore_policy": backbone.explore_policy,  # exploration noise / ε schedule
        "optimizer": backbone.optimizer,
        "shaping": shaping,
        "generators": GeneratorStates(shaping.generators()),
        "env_rng": EnvRNGState(envs),
        "env_transforms": envs[0].transform,  # the observation normaliser's statistics
        "rng": GlobalRNGState(),
        "run": state,
        "backbone_updates": _Counter(backbone),
    }
    components.update(shaping.checkpoint_components())
    if shaping_rng is not None:
        components["shaping_rng"] = GeneratorStates([shaping_rng])
    if save_buffer:
        components["replay_buffer"] = BufferDump(rb, widths=entry_widths(envs[0]))
    return safe_checkpoint(**components)


def entry_widths(env) -> dict:
    """The last dimension of each entry the env produces (observations, the action), by key: what a restored
    replay buffer's rows must have (:meth:`BufferDump.load`). Scalar entries are left out."""
    specs = {**dict(env.full_observation_spec.items(True, True)), **dict(env.full_action_spec.items(True, True))}
    return {key: int(spec.shape[-1]) for key, spec in specs.items() if len(spec.shape) > len(env.batch_size)}


class _Counter:
    """The backbone's update count and its target updater's own counter (torchrl's ``HardUpdate`` counts the
    updates since its last copy: without it a resumed C51 / DQN run would copy up to an interval late)."""

    def __init__(self, backbone):
        self.backbone = backbone

    def state_dict(self) -> dict:
        state = {"updates": self.backbone.updates}
        if hasattr(self.backbone.target_updater, "counter"):
            state["target_counter"] = int(self.backbone.target_updater.counter)
        return state

    def load_state_dict(self, state: dict) -> None:
        self.backbone.updates = int(state["updates"])
        updater = self.backbone.target_updater
        if hasattr(updater, "counter"):
            # a checkpoint from before the counter was saved: HardUpdate's counter runs 0..interval from update 0
            derived = self.backbone.updates % (updater.value_network_update_interval + 1)
            updater.counter = int(state.get("target_counter", derived))


INTEGRITY = "integrity.json"


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_integrity(path: Path) -> None:
    """Record the SHA-256 of every file of a saved checkpoint (written atomically, after the checkpoint).

    torchrl reads a truncated memory-mapped tensor without complaint, so loads verify these digests;
    a checkpoint without the record (killed between the two writes) counts as unverified.
    """
    files = {str(p.relative_to(path)): _digest(p) for p in sorted(path.rglob("*")) if p.is_file() and p.name != INTEGRITY}
    write_atomic(path / INTEGRITY, json.dumps(files))  # its draft .integrity.json.tmp: O_NOFOLLOW, then renamed


def verify_integrity(path: Path) -> None:
    """Raise ``ValueError`` where a file of the checkpoint at ``path`` does not match its recorded SHA-256 (damage:
    the checkpoint is set aside), :class:`UnsafeCheckpoint` where a tensor declares more bytes than its file holds
    (:func:`check_declared_sizes`)."""
    record = path / INTEGRITY
    if not record.is_file():
        raise ValueError("no integrity record (the save was interrupted)")
    for name, digest in json.loads(record.read_text()).items():
        if not (path / name).is_file() or _digest(path / name) != digest:
            raise ValueError(f"{name} is missing or does not match its recorded SHA-256")
    check_declared_sizes(path)


def _dtype_size(name) -> int | None:
    """The bytes of one element of a dtype as tensordict's ``meta.json`` names it (``torch.float32``)."""
    dtype = getattr(torch, str(name).removeprefix("torch."), None)
    return dtype.itemsize if isinstance(dtype, torch.dtype) else None


def check_declared_sizes(path: Path) -> None:
    """Raise :class:`UnsafeCheckpoint` naming the first tensor whose ``meta.json`` entry (shape × dtype) declares
    more bytes than its ``.memmap`` file holds, or names no known dtype: checked before anything is allocated,
    since a shape comes from the file and the memory it costs would be taken before the load fails. Run once the
    SHA-256 record verified, so the files are as their writer left them: not damage, a crafted checkpoint (refused
    outright, as a pickle is)."""
    def refuse(message: str):
        return UnsafeCheckpoint(f"{path}: {message}. A checkpoint of ours declares each tensor at its file's size: "
                                "nothing was loaded or written; ask the run's author for a clean copy.")

    for meta in sorted(Path(path).rglob("meta.json")):
        try:
            entries = json.loads(meta.read_text())
        except ValueError as err:
            raise refuse(f"{meta.relative_to(path)} is not JSON ({err})") from err
        for key, info in (entries.items() if isinstance(entries, dict) else ()):
            if not (isinstance(info, dict) and "shape" in info):
                continue
            shape, size = info.get("shape"), _dtype_size(info.get("dtype"))
            if size is None or not (isinstance(shape, list) and all(isinstance(n, int) and n >= 0 for n in shape)):
                raise refuse(f"{meta.relative_to(path)}: {key!r} declares shape {shape!r} of dtype "
                             f"{info.get('dtype')!r}, not a tensor this code saves")
            file = meta.parent / f"{key}.memmap"
            declared, held = math.prod(shape) * size, file.stat().st_size if file.is_file() else 0
            if declared > held:
                raise refuse(f"{file.relative_to(path)} holds {held:,} bytes but its meta.json declares shape "
                             f"{shape} ({declared:,} bytes); refused before allocating it")


class DiskFull(ConfigError):
    """Too little free space for the next checkpoint: refused before writing it (a memory-mapped write onto a
    full tmpfs ends in SIGBUS, with no message and a stage directory left)."""


def needed_bytes(last_size: int) -> int:
    """What the next checkpoint may take, going by the last one: its size, half again for the replay buffer's
    growth since, and 1 MiB for the JSON and the file system's own blocks."""
    return int(last_size * 1.5) + (1 << 20)


def latest_on_disk(directory: Path) -> Path | None:
    """The newest ``checkpoint-<step>`` directory (by name, read or not)."""
    found = sorted(p for p in Path(directory).glob("checkpoint-*") if p.is_dir()) if Path(directory).is_dir() else []
    return found[-1] if found else None


def _tensor_bytes(node) -> int:
    """The bytes of the tensors in a state dict (nested mappings and sequences)."""
    if isinstance(node, torch.Tensor):
        return node.numel() * node.element_size()
    if isinstance(node, dict):
        return sum(_tensor_bytes(v) for v in node.values())
    if isinstance(node, (list, tuple)):
        return sum(_tensor_bytes(v) for v in node)
    return 0


def state_bytes(checkpoint: Checkpoint) -> int:
    """What a save of ``checkpoint`` writes at least, before any checkpoint is on disk to go by: the tensors of
    its components' states, and the replay buffer's filled rows (:func:`~ssrs_torchrl.ssrs.buffers.dump_filled_rows_only`)."""
    total = 0
    for value in checkpoint.components.values():
        if isinstance(value, BufferDump):
            storage = value.rb.storage
            data = getattr(storage, "_storage", None)
            if len(storage) and data is not None:
                total += int(data.bytes() * len(storage) / max(1, storage.max_size))
        elif callable(getattr(value, "state_dict", None)):
            total += _tensor_bytes(value.state_dict())
    return total


def _two_sizes(free: int, needed: int) -> tuple[str, str]:
    """``free`` and ``needed`` in MiB, with as many decimals as it takes for them to read differently."""
    for digits in (1, 2, 3):
        a, b = f"{free / 2**20:.{digits}f} MiB", f"{needed / 2**20:.{digits}f} MiB"
        if a != b:
            return a, b
    return f"{free:,} bytes", f"{needed:,} bytes"


def check_free_space(directory: Path, last: Path | None, estimate: int | None = None) -> None:
    """Raise :class:`DiskFull`, with the numbers, when the disk holding ``directory`` has less room than
    :func:`needed_bytes` of the ``last`` checkpoint's size, or, before the first one, of ``estimate`` (what
    :func:`state_bytes` says the first save writes; nothing to go by without either)."""
    if last is not None and last.is_dir():
        size, basis = sum(f.stat().st_size for f in last.rglob("*") if f.is_file()), f"the last one, {last.name},"
    elif estimate is not None:
        size, basis = estimate, "this run's state, with no checkpoint yet,"
    else:
        return
    where = next(p for p in (Path(directory), *Path(directory).absolute().parents) if p.exists())
    free, needed = shutil.disk_usage(where).free, needed_bytes(size)
    if free < needed:
        free_text, needed_text = _two_sizes(free, needed)
        raise DiskFull(f"the disk holding {directory} is nearly full: {free_text} free, and the next "
                       f"checkpoint needs about {needed_text} ({basis} takes {size / 2**20:.1f} MiB; half as much "
                       "again is kept for the buffer's growth). Nothing was written and the checkpoints on disk are "
                       "intact: free space (or set checkpoint.save_buffer=false on a new run), then continue with "
                       "resume=<the run directory>.")


def clean_interrupted_saves(directory: Path) -> list[Path]:
    """Remove what torchrl's saves left when killed (``.checkpoint-….stage-*``, ``.archive-*``, and the
    ``.delete-*`` tombstones of its pruning); a
    ``.backup-*`` (the old checkpoint moved aside while a save of the same step was published) is put back
    where its checkpoint is missing, else removed. Run by the session that holds the run directory."""
    cleaned = []
    for path in sorted(Path(directory).glob(".checkpoint-*")) if Path(directory).is_dir() else ():
        name, _, kind = path.name[1:].rpartition(".")
        if not kind.startswith(("stage-", "archive-", "backup-", "delete-")):
            continue
        if kind.startswith("backup-") and not (path.parent / name).exists():
            path.rename(path.parent / name)
            log.warning("%s: put back from %s, left by a save that was interrupted", name, path.name)
            continue
        shutil.rmtree(path) if path.is_dir() else path.unlink()
        log.info("removed %s, left by a save that was interrupted", path.name)
        cleaned.append(path)
    return cleaned


def save_checkpoint(rotation: CheckpointRotation, checkpoint: Checkpoint, *, step: int, metadata: dict) -> Path:
    # the rotation ranks checkpoints by a metric it requires to be finite; one saved before the first
    # evaluation has no score yet (-inf), so it ranks below every evaluated one instead
    metadata = {k: -sys.float_info.max if isinstance(v, float) and not math.isfinite(v) else v for k, v in metadata.items()}
    retire_later_checkpoints(rotation, step)  # else keep_last would prune the save below as the oldest
    set_aside_unrecognised(rotation)  # damaged since the session started: never replaced by this save
    path = rotation.save(checkpoint, step=step, metadata=metadata)
    write_integrity(path)
    return path


def _step(path: Path) -> int:
    return int(path.name.rsplit("-", 1)[-1].split(".", 1)[0])


def _aside(path: Path, label: str) -> Path:
    """Rename ``path`` to ``<label>-<name>`` (``<label>1-<name>``, ... where taken): out of the rotation, kept."""
    target, n = path.with_name(f"{label}-{path.name}"), 1
    while target.exists():
        target, n = path.with_name(f"{label}{n}-{path.name}"), n + 1
    path.rename(target)
    return target


def unrecognised(rotation: CheckpointRotation) -> dict[Path, str]:
    """The ``checkpoint-<step>`` directories the rotation does not list (their manifest is damaged or gone), with
    why: torchrl skips them in silence, and a save at their step would replace them."""
    known = set(rotation.checkpoints())
    found = {}
    for path in sorted(rotation.directory.glob(f"{rotation.prefix}-*")) if rotation.directory.is_dir() else ():
        if path not in known and path.name.removeprefix(f"{rotation.prefix}-").removesuffix(".torchrl").isdigit():
            try:
                Checkpoint.manifest(path)
                found[path] = "another checkpoint of its step is newer"
            except Exception as err:  # noqa: BLE001 - why it cannot be read, for the log
                cause = err.__cause__ or err
                found[path] = f"its manifest.json cannot be read: {type(cause).__name__}: {cause}"
    return found


def set_aside_unrecognised(rotation: CheckpointRotation) -> list[Path]:
    """Name in the log and rename ``unreadable-<name>`` every checkpoint the rotation cannot read
    (:func:`unrecognised`), so no later save overwrites it and no prune deletes it."""
    moved = []
    for path, why in unrecognised(rotation).items():
        target = _aside(path, "unreadable")
        log.warning("checkpoint %s is unreadable (%s); kept as %s", path, why, target.name)
        moved.append(target)
    return moved


def retire_later_checkpoints(rotation: CheckpointRotation, step: int) -> list[Path]:
    """Take the checkpoints of a later step than ``step`` out of the rotation (renamed ``superseded-<name>``).

    They belong to a timeline this run has left (a resume from an earlier checkpoint, a restart into a
    directory that holds a longer run): the rotation keeps the ``keep_last`` highest steps, so left in
    place they would make it delete the checkpoint just written.
    """
    retired = []
    for path in rotation.checkpoints():
        if _step(path) > step:
            target = _aside(path, "superseded")
            log.warning("checkpoint %s is ahead of this run (env step %d): moved to %s", path, step, target.name)
            retired.append(target)
    return retired


def load_latest_good(rotation: CheckpointRotation, checkpoint: Checkpoint, *, rebuild=None) -> Path | None:
    """Restore the newest checkpoint that verifies and loads; a truncated or corrupted one is reported,
    renamed ``unreadable-<name>`` (kept for inspection, out of the rotation, so it can neither be
    resumed from nor make the rotation prune the new saves) and the previous one is tried.

    A load can fail after some components took the checkpoint's state: ``rebuild()`` (returning a fresh
    :class:`Checkpoint` over freshly built components) is then called before the next try, so what is
    restored comes from one checkpoint or none. A checkpoint whose manifest cannot be read (the rotation does
    not even list it) is named and set aside the same way."""
    set_aside_unrecognised(rotation)
    for path in sorted(rotation.checkpoints(), reverse=True):
        refuse_unsafe_files(path)  # not skipped for an older one: the directory is not what this code wrote
        try:
            verify_integrity(path)
            absent = set(ADDED_COMPONENTS) & set(checkpoint.components) - set(checkpoint.manifest(path)["components"])
            checkpoint.load(path, components=set(checkpoint.components) - absent)
            if absent:
                log.info("%s predates %s: %s fresh state", path.name, ", ".join(sorted(absent)),
                         "they keep their" if len(absent) > 1 else "it keeps its")
            return path
        except Exception as err:  # noqa: BLE001 - any failure means this checkpoint is unusable
            if unsafe_cause(err):
                raise unsafe_cause(err, path) from err
            target = _aside(path, "unreadable")
            log.warning("checkpoint %s is unreadable (%s: %s); kept as %s; trying the previous one", path,
                        type(err).__name__, err, target.name)
            if rebuild is not None:
                checkpoint = rebuild()
    return None


def truncate_csv_logs(metrics_dir: Path, last_step: int, history: list[dict] | None = None) -> None:
    """Drop CSV rows logged after the restored step, so a resumed run has no duplicated steps.

    The rows kept are written back as torchrl's CSV logger writes them, ``step,value\n`` (files the
    ``csv`` module rewrote with ``\r\n`` are mended); a last row without its line end is a write cut
    short by a kill and is dropped, as is a row whose step or value cannot be read. An evaluation row so
    lost is written again from the checkpoint's own evaluation ``history`` (every metric of every
    evaluation up to ``last_step``), so each evaluation stays in its CSV exactly once.
    """
    scalars = Path(metrics_dir) / "scalars"
    evaluated = defaultdict(dict)  # csv path -> {step: value} the checkpoint vouches for
    for entry in (history or ()) if scalars.is_dir() else ():  # a CSV logger's run (tensorboard / wandb keep their own)
        if entry["env_steps"] <= last_step:
            for key, value in entry.items():
                if key != "env_steps":  # a key is data: a fixed pattern, a path inside metrics/scalars/
                    path = path_for(scalars, key, "the checkpoint's evaluation history", suffix=".csv")
                    evaluated[path][int(entry["env_steps"])] = value
    for path in set(Path(metrics_dir).rglob("*.csv")) | set(evaluated):
        rows = {}
        for line in (path.read_text() if path.exists() else "").split("\n")[:-1]:  # after the last "\n": unfinished
            step, _, value = line.rstrip("\r").partition(",")
            try:
                keep = int(float(step)) <= last_step
                float(value)  # a value that cannot be read: a damaged row
            except ValueError:
                continue
            if keep:
                rows[int(float(step))] = f"{step},{value}\n"
        for step, value in evaluated.get(path, {}).items():
            rows.setdefault(step, f"{step},{value}\n")
        if rows or path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(path, "".join(rows[k] for k in sorted(rows)))
