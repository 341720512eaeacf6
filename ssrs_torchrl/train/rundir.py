"""One writer per run directory, and nothing a run wrote lost when it has to start over.

:func:`hold` takes an exclusive OS lock (``fcntl.flock``) on ``<run dir>/.lock`` for the life of a run: the
kernel releases it when the process ends, however it ends (SIGKILL included), so a stale lock never blocks a
resume. A second writer (a requeued job racing its predecessor, a sweep relaunched while it runs, a
``resume=`` typed into another terminal) is refused at once, with who holds the directory.
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import re
import socket
import time
from datetime import datetime
from pathlib import Path

from ssrs_torchrl.errors import ConfigError

LOCK = ".lock"


class RunDirectoryBusy(ConfigError):
    """Another process is writing this run directory."""


class UnsafeRunDirectory(ConfigError):
    """A run directory whose content would make this program write outside it (a symbolic link, a name that
    is a path): refused before anything is written."""


#: a name read from a run directory that becomes a path (a metric key ``eval/return`` -> ``<key>.csv``):
#: segments of letters, digits and ``_ . + -``, none starting with a dot (so no ``..``), joined by ``/``
SAFE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+-]*(?:/[A-Za-z0-9_][A-Za-z0-9_.+-]*)*")
MAX_NAME = 200
#: the symbolic links a run directory may hold: W&B's pointers to its newest run (checked to stay inside)
LINKS_ALLOWED = ("wandb/latest-run", "wandb/debug.log", "wandb/debug-internal.log")


def check_name(name, where: str) -> str:
    """``name`` if it may become a path (:data:`SAFE_NAME`, at most :data:`MAX_NAME` characters), else
    :class:`UnsafeRunDirectory` naming ``where`` it was read.

    >>> check_name("eval/return", "history")
    'eval/return'
    >>> check_name("../../.bashrc", "checkpoint-100: run.history")
    Traceback (most recent call last):
    ...
    ssrs_torchrl.train.rundir.UnsafeRunDirectory: checkpoint-100: run.history names '../../.bashrc', ...
    """
    if not (isinstance(name, str) and len(name) <= MAX_NAME and SAFE_NAME.fullmatch(name)):
        raise UnsafeRunDirectory(
            f"{where} names {name!r}, which would become a path: a name read from a run directory is letters, "
            "digits and _ . + - in /-separated parts (none starting with a dot), at most "
            f"{MAX_NAME} characters. Nothing was written; the run directory was edited or comes from someone "
            "else: ask its author for a clean copy (or remove the entry).")
    return name


def slug(name) -> str:
    """``name`` (read from a run's records) as one file name of :data:`SAFE_NAME`'s characters, for what names
    a file after many runs (a report's figures): every other character becomes ``_``, a leading dot goes.

    >>> slug("fetch_reach"), slug("../../x"), slug("a1b2c3d→e4f5a6b")
    ('fetch_reach', '_.._x', 'a1b2c3d_e4f5a6b')
    """
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", str(name)).lstrip(".")[:MAX_NAME] or "_"


def path_for(root: str | Path, name, where: str, suffix: str = "") -> Path:
    """``root / (name + suffix)`` for a ``name`` read from a run directory: :func:`check_name`, and the path
    must resolve inside ``root`` (:class:`UnsafeRunDirectory` otherwise)."""
    root = Path(root)
    path = root / f"{check_name(name, where)}{suffix}"
    if not path.resolve().is_relative_to(root.resolve()):
        raise UnsafeRunDirectory(f"{where} names {name!r}, and {path} resolves outside {root} (through a "
                                 "symbolic link): nothing was written. Replace the link with a real folder.")
    return path


def _link_message(path: Path) -> str:
    try:
        target = os.readlink(path)
    except OSError:
        target = "?"
    return (f"{path} is a symbolic link (to {target}): a run directory holds none, and a write there would land "
            "at the link's target. Nothing was written. Replace the link by the real file or folder (or remove "
            "it), then retry; if the directory comes from someone else, ask its author for a clean copy.")


def _allowed_link(path: Path, root: Path) -> bool:
    """A link of :data:`LINKS_ALLOWED` (in a run dir anywhere under ``root``: a sweep's jobs, a population's
    members) whose target stays inside ``root``."""
    rel = path.relative_to(root).as_posix()
    return (any(rel == a or rel.endswith("/" + a) for a in LINKS_ALLOWED)
            and path.resolve().is_relative_to(root.resolve()))


def refuse_symlinks(run_dir: str | Path) -> None:
    """Raise :class:`UnsafeRunDirectory` naming the first symbolic link found anywhere under ``run_dir`` (not
    followed; W&B's own :data:`LINKS_ALLOWED` aside): run before a session or an evaluation writes anything
    there (Hydra's ``train.log`` included), so no write lands outside the directory. A missing directory
    passes (a new run)."""
    root = Path(run_dir)
    stack = [root] if root.is_dir() else []
    while stack:
        with os.scandir(stack.pop()) as entries:
            for entry in entries:
                path = Path(entry.path)
                if entry.is_symlink():
                    if not _allowed_link(path, root):
                        raise UnsafeRunDirectory(_link_message(path))
                elif entry.is_dir(follow_symlinks=False):
                    stack.append(path)


def open_nofollow(path: str | Path, flags: int = os.O_WRONLY | os.O_CREAT | os.O_TRUNC, mode: int = 0o644) -> int:
    """``os.open`` with ``O_NOFOLLOW``: a symbolic link at ``path`` is :class:`UnsafeRunDirectory` naming it,
    never opened through."""
    try:
        return os.open(path, flags | os.O_NOFOLLOW, mode)
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise UnsafeRunDirectory(_link_message(Path(path))) from None
        raise


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Replace ``path`` with ``data`` (text is UTF-8): written to ``.<name>.tmp`` beside it, opened with
    ``O_NOFOLLOW``, then renamed over it (a rename replaces a link, never writes through one). A kill
    mid-write leaves the old file or the new one."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    fd = open_nofollow(tmp)
    try:
        _write_all(fd, data.encode("utf-8") if isinstance(data, str) else data)
    finally:
        os.close(fd)
    os.replace(tmp, path)


@contextlib.contextmanager
def hold(run_dir: str | Path):
    """Hold ``run_dir`` for this process (creating it); :class:`RunDirectoryBusy` if another one does."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    refuse_symlinks(run_dir)  # before the first write: the lock's record
    fd = open_nofollow(run_dir / LOCK, os.O_RDWR | os.O_CREAT)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunDirectoryBusy(f"{run_dir} is being written by {_holder(fd)}: one run directory has one writer. "
                                   "Wait for it to finish (or stop it), then resume; or choose another directory.") from None
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                 "since": datetime.now().isoformat(timespec="seconds")}).encode())
        yield run_dir
    finally:
        os.close(fd)  # releases the lock (the file stays: its last holder is a record)


def _record(raw: bytes) -> dict | None:
    """A ``.lock``'s record of its last holder (pid, host, since), ``None`` where it is empty or unreadable."""
    try:
        info = json.loads(raw or b"{}")
        return info if {"pid", "host"} <= info.keys() else None
    except (ValueError, AttributeError):
        return None


def _holder(fd: int) -> str:
    try:
        info = _record(os.pread(fd, 4096, 0))
    except OSError:
        info = None
    return f"pid {info['pid']} on {info['host']} since {info.get('since', '?')}" if info else "another process"


def held_now(run_dir: str | Path) -> bool:
    """Whether the process its ``.lock`` names is alive on this host, read without taking the lock (so looking
    never makes a run that starts at that moment refused). Another host's holder is not checkable: ``False``."""
    try:
        info = _record((Path(run_dir) / LOCK).read_bytes())
    except OSError:
        return False
    if info is None or info["host"] != socket.gethostname():
        return False
    try:
        os.kill(int(info["pid"]), 0)
    except (ProcessLookupError, ValueError):
        return False
    except PermissionError:  # alive, another user's
        return True
    return True


def set_aside(run_dir: Path, names=("metrics", "summary.json")) -> Path | None:
    """Move what a run wrote (its metrics, its summary) to ``<run dir>/replaced-<time>/`` before the run starts
    over, so a fresh start never overwrites them; ``None`` if there was nothing to move."""
    present = [run_dir / n for n in names if (run_dir / n).exists()]
    if not present:
        return None
    target = run_dir / f"replaced-{time.strftime('%Y%m%d-%H%M%S')}"
    n = 1
    while target.exists():
        target, n = run_dir / f"replaced-{time.strftime('%Y%m%d-%H%M%S')}-{n}", n + 1
    target.mkdir()
    for path in present:
        path.rename(target / path.name)
    return target
