"""One writer per run directory, and nothing a run wrote lost when it has to start over.

:func:`hold` takes an exclusive OS lock (``fcntl.flock``) on ``<run dir>/.lock`` for the life of a run: the
kernel releases it when the process ends, however it ends (SIGKILL included), so a stale lock never blocks a
resume. A second writer (a requeued job racing its predecessor, a sweep relaunched while it runs, a
``resume=`` typed into another terminal) is refused at once, with who holds the directory.
"""
from __future__ import annotations

import contextlib
import fcntl
import json
import os
import socket
import time
from datetime import datetime
from pathlib import Path

from ssrs_torchrl.errors import ConfigError

LOCK = ".lock"


class RunDirectoryBusy(ConfigError):
    """Another process is writing this run directory."""


@contextlib.contextmanager
def hold(run_dir: str | Path):
    """Hold ``run_dir`` for this process (creating it); :class:`RunDirectoryBusy` if another one does."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    fd = os.open(run_dir / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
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
