"""Stopping on a signal: a run saves a checkpoint before it exits, and a local sweep stops as a whole.

:class:`StopRequested` turns SIGTERM, SIGINT and SIGUSR2 into a flag the training loop checks, so the run
saves before it exits ``128 + signum``.

A local sweep (``hydra/launcher=local``: joblib's loky workers, or the sweep's own process at ``n_jobs=1``)
needs more than each job saving. A job that exits looks like a crashed worker to joblib, which then kills the
other workers, mid-save; and a ``kill`` of the sweep's process alone leaves its workers training on, orphaned.
So in a local sweep :class:`StopLocalSweep` (a Hydra callback, named in ``conf/config.yaml``) and
:func:`local_sweep_job` (around each job) stop it the way one run stops:

- the sweep's process passes the signal on to every running job, and no job starts after it;
- each running job saves its checkpoint and *returns*, so no worker dies;
- the command exits ``128 + signum``; rerun it to continue (its jobs resume their directories).

A second signal to the sweep's process stops it at once, as before (each job keeps its last periodic
checkpoint). Jobs of the submitit and Ray launchers run under their launcher's own signal handling.
"""
from __future__ import annotations

import atexit
import contextlib
import logging
import os
import shutil
import signal
import tempfile
import threading
from pathlib import Path

from hydra.experimental.callback import Callback

log = logging.getLogger(__name__)
STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGUSR2)
CONTROL = "SSRS_LOCAL_SWEEP"  # the sweep's control directory; its loky workers inherit the variable


def _restore(previous: dict) -> None:
    for sig, handler in previous.items():
        signal.signal(sig, handler)


class StopRequested:
    """Turn SIGTERM, SIGINT and SIGUSR2 into a flag the loop checks, so it can checkpoint before exiting.

    After the checkpoint, :meth:`hand_over` gives the signal to the handler that was installed before
    (a launcher's: submitit requeues the job on SIGUSR2, its pre-emption and time-out signal) and then
    exits with ``128 + signum`` if that handler returned. A signal already flagged by an enclosing
    ``StopRequested`` (one that arrived while a sweep job started up) counts for this one too. Signals can
    only be trapped in the main thread; elsewhere the previous handlers stay in place.

    Example::

        with StopRequested() as stop:
            for batch in collector:
                ...
                if stop:
                    save()
                    stop.hand_over()  # SystemExit(128 + signum)
    """

    SIGNALS = STOP_SIGNALS

    def __init__(self):
        self.signum: int | None = None
        self._previous = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in self.SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handle)
                outer = getattr(self._previous[sig], "__self__", None)
                if isinstance(outer, StopRequested) and outer.signum is not None and self.signum is None:
                    self.signum = outer.signum
        return self

    def _handle(self, signum, frame):
        self.signum = signum

    def __bool__(self) -> bool:
        return self.signum is not None

    def hand_over(self) -> None:
        """Restore the previous handlers, call the one for the received signal, then exit ``128 + signum``."""
        signum = self.signum
        previous = self._previous.get(signum)
        self.__exit__()
        if callable(previous) and previous is not signal.default_int_handler:
            previous(signum, None)  # submitit: requeue and exit; its SIGTERM handler only logs and returns
        raise SystemExit(128 + signum)

    def __exit__(self, *exc):
        previous, self._previous = self._previous, {}
        _restore(previous)
        outer = getattr(previous.get(self.signum), "__self__", None)
        if isinstance(outer, StopRequested) and outer.signum is None:
            # a signal this block caught and never handed over (its save raised first): the enclosing stop
            # (a sweep job's) still learns of it, so the sweep starts no other job
            outer.signum = self.signum
        return False


class LocalSweep:
    """One local sweep's control directory: ``stop`` holds the signal that stopped the sweep (the first one
    wins), and each running job has a ``job-<pid>`` file, so the sweep's process knows whom to pass it to."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    @classmethod
    def from_env(cls) -> LocalSweep | None:
        """The sweep this process runs a job of, if it is a local one."""
        path = os.environ.get(CONTROL)
        return cls(path) if path and os.path.isdir(path) else None

    def stop(self, signum: int) -> None:
        draft = self.path / f".stop-{os.getpid()}"
        draft.write_text(str(int(signum)))
        with contextlib.suppress(FileExistsError):
            os.link(draft, self.path / "stop")  # atomic and exclusive: readers never see it half written
        draft.unlink()

    @property
    def signum(self) -> int | None:
        try:
            return int((self.path / "stop").read_text())
        except (OSError, ValueError):
            return None

    @contextlib.contextmanager
    def job(self):
        """Mark this process as running one of the sweep's jobs while the block runs."""
        mark = self.path / f"job-{os.getpid()}"
        mark.touch()
        try:
            yield
        finally:
            mark.unlink(missing_ok=True)

    def running_jobs(self) -> list[int]:
        return [int(p.name.removeprefix("job-")) for p in self.path.glob("job-*")]


@contextlib.contextmanager
def local_sweep_job(sweep: LocalSweep):
    """Run one job of a local sweep: a stop signal makes it save (the trainer does) and return, not exit.

    Yields its :class:`StopRequested`, installed before anything heavy starts, so a signal that arrives while
    the job starts up still stops it. A signal to the job alone stops the sweep too: no job starts after it."""
    with sweep.job():
        with StopRequested() as stop:
            try:
                yield stop
            except SystemExit as err:
                if stop.signum is None or err.code != 128 + stop.signum:
                    raise
                # returning, not exiting: joblib takes a worker that exits for a crash, and kills the others mid-save
            finally:
                if stop.signum is not None:
                    sweep.stop(stop.signum)
        if stop.signum is not None and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            # a joblib worker of a stopped sweep (the sweep's own process keeps its handler): a Ctrl-C reaches it
            # twice, from the terminal and passed on by the sweep's process, and the second copy may come after
            # this job saved and returned, where it would be a KeyboardInterrupt inside joblib (exit -2, not 130)
            signal.signal(signal.SIGINT, signal.SIG_IGN)


class StopLocalSweep(Callback):
    """Hydra callback: a signal to a local (joblib) sweep's process stops the sweep as a whole (module docstring).

    Does nothing under another launcher. Named in ``conf/config.yaml``'s ``hydra.callbacks``."""

    def __init__(self):
        self._sweep: LocalSweep | None = None
        self._signalled = False
        self._previous = {}

    def __getstate__(self):  # Hydra sends its callbacks to every job: a job needs none of the sweep's state
        return {}

    def __setstate__(self, state):
        self.__init__()

    def on_multirun_start(self, config, **kwargs) -> None:
        if "joblib" not in str(config.hydra.launcher.get("_target_", "")):
            return  # submitit and Ray run their jobs under their own signal handling
        self._sweep = LocalSweep(tempfile.mkdtemp(prefix="ssrs-sweep-"))
        atexit.register(shutil.rmtree, self._sweep.path, True)  # also when a failed job ends the sweep early
        os.environ[CONTROL] = str(self._sweep.path)
        for sig in STOP_SIGNALS:
            self._previous[sig] = signal.signal(sig, self._handle)

    def _handle(self, signum, frame) -> None:
        if self._signalled:  # the second signal: stop at once
            _restore(self._previous)
            signal.raise_signal(signum)
            return
        self._signalled = True
        self._sweep.stop(signum)
        log.warning("signal %d: the running jobs save a checkpoint and stop, and no other job starts; rerun the "
                    "command to continue (signal again to stop at once)", signum)
        for pid in self._sweep.running_jobs():
            if pid != os.getpid():  # at n_jobs=1 the job runs here, and has the signal already
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signum)

    def on_multirun_end(self, config, **kwargs) -> None:
        if self._sweep is None:
            return
        signum = self._sweep.signum
        _restore(self._previous)
        os.environ.pop(CONTROL, None)
        shutil.rmtree(self._sweep.path, ignore_errors=True)
        if signum is not None:
            log.warning("the sweep stopped on signal %d: rerun the same command to continue it (its jobs resume "
                        "their directories)", signum)
            raise SystemExit(128 + signum)
