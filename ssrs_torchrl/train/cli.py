"""The training command and what it needs before and around Hydra: a refusal for each kind of bad input
(exit 2, a message that names the fix), streams that a closed pipe cannot break, no empty run directory
left behind. ``ssrs-train``, ``python -m ssrs_torchrl`` and the checkout's ``train.py`` all run :func:`run`;
they differ only in where Hydra finds ``conf/`` (installed in the package, or beside ``train.py``)."""
from __future__ import annotations

import errno
import logging
import os
import shutil
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from ssrs_torchrl.errors import ConfigError
from ssrs_torchrl.registry import allow_search_paths
from ssrs_torchrl.train.config import (  # no torch: fast
    check_logger_installed,
    check_resolvable,
    prepare_run,
    saved_config_path,
    validate_config,
)
from ssrs_torchrl.train.rundir import RunDirectoryBusy
from ssrs_torchrl.train.stopping import LocalSweep, local_sweep_job

log = logging.getLogger(__name__)
INSTALLED_CONFIG = "pkg://ssrs_torchrl.conf"  # the top-level conf/, which pyproject.toml installs as this package
HYDRA_ONLY = {".hydra", "train.log", ".lock"}  # what Hydra (and the lock) write before a run starts


def run(cfg: DictConfig) -> None:
    """One training run in Hydra's output directory (the task of every entry point), or a refusal: exit 2
    and no empty run directory in a single run; in a sweep only that job fails, the others go on. A job of a
    local sweep that a signal stopped saves and returns, and one that would start after it does not start."""
    hydra_cfg = HydraConfig.get()
    multirun = hydra_cfg.mode == RunMode.MULTIRUN
    sweep = LocalSweep.from_env() if multirun else None
    if sweep is None:
        return _run(cfg, hydra_cfg, multirun)
    if sweep.signum is not None:
        log.warning("not started: the sweep was stopped (signal %d); rerun its command to run this job", sweep.signum)
        remove_if_untouched(hydra_cfg.runtime.output_dir, record=hydra_cfg.output_subdir)
        return
    with local_sweep_job(sweep):
        _run(cfg, hydra_cfg, multirun)


def _run(cfg: DictConfig, hydra_cfg, multirun: bool) -> None:
    output_dir = hydra_cfg.runtime.output_dir
    try:
        overrides = OmegaConf.to_container(hydra_cfg.overrides.task, resolve=False)  # as typed: never resolved
        check_resolvable(cfg)  # total_frames=${nope}: an error line, not a traceback at its first use
        check_seed_or_seeds(cfg, overrides)
        allow_search_paths(hydra_cfg.searchpath)  # the modules a _registry_ entry may name, besides ours
        # resume= / auto-resume / extending a run: which config, which directory, what the history records
        cfg, run_dir, history = prepare_run(cfg, output_dir, overrides=overrides, multirun=multirun)
        validate_config(cfg)  # bad input is refused before torch, envs or networks load
        check_logger_installed(cfg)
        if not cfg.verbose:
            from ssrs_torchrl.quiet import quiet_libraries

            quiet_libraries()
        if cfg.get("seeds"):  # a population: one member run per seed, under run_dir
            from ssrs_torchrl.train.population import train_population

            train_population(cfg, run_dir, history=history)
        else:
            from ssrs_torchrl.train.loop import train

            train(cfg, run_dir, history=history)
    except (ConfigError, OSError) as err:
        message = refusal(err)
        if multirun:  # SystemExit would end the whole sweep (Hydra's run_job catches Exception): fail this job only
            log.error("error: %s", message)
            raise
        if not isinstance(err, RunDirectoryBusy):  # a live run's log and records are its own
            restore_logs()
        remove_if_untouched(output_dir, record=hydra_cfg.output_subdir)
        print(f"error: {message}", file=sys.stderr)
        sys.exit(2)
    except Exception:
        if multirun:  # Hydra holds a failed job's exception until the whole sweep ends: its own train.log says it now
            log.exception("this job failed; the sweep's other jobs go on")
        raise


def check_seed_or_seeds(cfg: DictConfig, overrides) -> None:
    """``seed=`` names one run and ``seeds=`` a population: both at once is refused (in a sweep, an experiment's
    sweeper may be what sets ``seed``)."""
    if cfg.get("seeds") and any(str(o).split("=", 1)[0].lstrip("+~") == "seed" for o in overrides):
        raise ConfigError(f"seed= and seeds={list(cfg.seeds)} are both set: seeds= trains a population of those seeds, "
                          "seed= one run. Drop seed= (where an experiment sweeps seed, add ~hydra.sweeper.params.seed "
                          "to the command).")


def launch(hydra_main: Callable[[], None]) -> None:
    """Start a ``@hydra.main`` command: streams guarded, paths quoted for Hydra, and ``resume=`` and the new
    run directory checked before Hydra starts."""
    guard_streams()  # a closed pipe (`| tee` gone after Ctrl-C) must never cost the checkpoint
    sys.argv[1:] = quote_paths(sys.argv[1:])
    check_resume_argument(sys.argv[1:])  # before Hydra creates (or fails to log into) that directory
    check_run_dir_argument(sys.argv[1:])  # Hydra's own mkdir would raise before our code runs
    check_no_links(sys.argv[1:])  # before Hydra opens train.log and writes .hydra/ there
    _note_logs(sys.argv[1:])
    hydra_main()


#: the overrides that name a directory: their values are quoted for Hydra's parser where it needs it
PATH_KEYS = ("resume", "hydra.run.dir", "hydra.sweep.dir")
_UNQUOTED_BREAKS = set(" \t,=[]()<>'\"")  # characters Hydra's grammar rejects (or reads as a sweep) unquoted


def _unquote(value: str) -> str:
    """A Hydra override value as the path it names: ``'/runs/a b'`` → ``/runs/a b``."""
    if len(value) >= 2 and value[0] == value[-1] and value[0] in "'\"":
        return value[1:-1].replace("\\" + value[0], value[0])
    return value


def quote_paths(argv: list[str]) -> list[str]:
    """Quote the directory overrides whose value Hydra's lexer refuses (a space, a comma, a non-ASCII name).

    >>> quote_paths(["resume=/runs/a b", "seed=1", "hydra.run.dir=/tmp/é"])
    ["resume='/runs/a b'", 'seed=1', "hydra.run.dir='/tmp/é'"]
    """
    out = []
    for arg in argv:
        key, sep, value = arg.partition("=")
        if sep and key in PATH_KEYS and _unquote(value) == value and (
                not value.isascii() or _UNQUOTED_BREAKS & set(value)):
            arg = f"{key}='" + value.replace("'", "\\'") + "'"
        out.append(arg)
    return out


def _argument(argv: list[str], key: str) -> str | None:
    values = [_unquote(a.split("=", 1)[1]) for a in argv if a.startswith(key + "=")]
    return values[-1] if values else None


_LOGS_BEFORE: dict[Path, int | None] = {}  # train.log of the directories the command names: its size before


def _note_logs(argv: list[str]) -> None:
    for key in ("resume", "hydra.run.dir"):
        value = _argument(argv, key)
        if value not in (None, "", "null") and "${" not in value:
            log_file = Path(value) / "train.log"
            _LOGS_BEFORE[log_file] = log_file.stat().st_size if log_file.is_file() else None


def restore_logs() -> None:
    """Undo what a refused session added to the ``train.log`` of a directory it named: the file goes if the
    session created it, else it is cut back to its size before. (Not after a refusal for a live writer.)"""
    for log_file, size in _LOGS_BEFORE.items():
        try:
            if size is None:
                log_file.unlink(missing_ok=True)
            elif log_file.stat().st_size > size:
                os.truncate(log_file, size)
        except OSError:
            pass


def check_no_links(argv: list[str]) -> None:
    """The run directory the command names (``resume=``, ``hydra.run.dir=``, where it exists) holds no symbolic
    link (:func:`~ssrs_torchrl.train.rundir.refuse_symlinks`): refused (exit 2) before Hydra appends to its
    ``train.log`` or writes its ``.hydra/`` record, so a link planted there cannot send a write elsewhere. The
    same for a sweep directory (``hydra.sweep.dir=``) a multirun auto-resumes: Hydra opens each job's log there
    before the job's own check could run."""
    from ssrs_torchrl.train.rundir import refuse_symlinks

    for key in ("resume", "hydra.run.dir", "hydra.sweep.dir"):
        value = _argument(argv, key)
        if value in (None, "", "null") or "${" in value:
            continue
        try:
            refuse_symlinks(value)
        except ConfigError as err:
            print(f"error: {key}={value}: {err}", file=sys.stderr)
            sys.exit(2)


def check_run_dir_argument(argv: list[str]) -> None:
    """A new single run's directory (``hydra.run.dir``, or ``runs/`` here) must be creatable and writable:
    refused (exit 2) where it is not, before Hydra's own mkdir would end in a traceback. Probed with a
    temporary file (deleted), so a read-only file system is found even by root."""
    if "-m" in argv or "--multirun" in argv or _argument(argv, "resume") not in (None, "", "null"):
        return
    target = Path((_argument(argv, "hydra.run.dir") or "runs").split("${", 1)[0] or ".")
    existing = next(p for p in (target, *target.absolute().parents) if p.exists())
    problem = None
    if not existing.is_dir():
        problem = f"{existing} is a file"
    else:
        try:
            fd, probe = tempfile.mkstemp(dir=existing, prefix=".ssrs-probe-")
            os.close(fd)
            os.unlink(probe)
        except OSError as err:
            problem = f"{existing} is not writable ({err.strerror})"
    if problem:
        print(f"error: cannot create the run directory {target}: {problem}. Choose a writable hydra.run.dir=<dir> "
              "(or fix its permissions).", file=sys.stderr)
        sys.exit(2)


def main() -> None:
    """``ssrs-train`` and ``python -m ssrs_torchrl``: ``train.py``'s command on the installed configs (a user's
    own config directories still join through ``hydra.searchpath``)."""
    launch(hydra.main(config_path=INSTALLED_CONFIG, config_name="config", version_base="1.3")(run))


class _Unbreakable:
    """A text stream whose writes and flushes stop, silently, once its reader has gone (EPIPE, EIO): the
    terminal's ``tee`` killed by the same Ctrl-C that asked the run to save must not make the save raise."""

    def __init__(self, stream):
        self._stream, self._broken = stream, False

    def write(self, text):
        if not self._broken:
            try:
                return self._stream.write(text)
            except OSError:  # BrokenPipeError (EPIPE), EIO
                self._broken = True
        return len(text)

    def flush(self):
        if not self._broken:
            try:
                self._stream.flush()
            except OSError:  # BrokenPipeError (EPIPE), EIO
                self._broken = True

    def __getattr__(self, name):
        return getattr(self._stream, name)


def guard_streams() -> None:
    """Make ``sys.stdout`` and ``sys.stderr`` unbreakable (before logging and tqdm take references to them)."""
    if not isinstance(sys.stdout, _Unbreakable):
        sys.stdout = _Unbreakable(sys.stdout)
    if not isinstance(sys.stderr, _Unbreakable):
        sys.stderr = _Unbreakable(sys.stderr)


def check_resume_argument(argv: list[str]) -> None:
    """``resume=<dir>`` names a run directory this process can write: refused (exit 2) before Hydra would
    create a missing one or fail to open its log file in a read-only one."""
    value = _argument(argv, "resume")
    if value in (None, "", "null"):
        return
    run_dir = Path(value)
    saved = saved_config_path(run_dir)  # a run's config.yaml, a population's population.yaml
    problem = None
    if not saved.is_file():
        problem = f"resume={run_dir}: no config.yaml there; pass the directory of an earlier run."
    elif not os.access(run_dir, os.W_OK) or not os.access(saved, os.W_OK):
        problem = (f"resume={run_dir}: the run directory is not writable; a continued run writes its checkpoints, "
                   "metrics and log there. Make it writable (or copy the run elsewhere and resume the copy).")
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        sys.exit(2)


def refusal(err: Exception) -> str:
    """The message a refused command prints: a config error as it is; a file-system error names the path and
    what to do (a full disk names the disk)."""
    if isinstance(err, ConfigError):
        return str(err)
    where = getattr(err, "filename", None) or "the run directory"
    if err.errno == errno.ENOSPC:
        return (f"the disk holding {where} is full ({_free(where)}): the last checkpoint written is intact; free "
                "space, then continue the run with resume=<its directory>.")
    if err.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        return f"cannot write {where} ({os.strerror(err.errno)}): choose a writable hydra.run.dir (or fix its permissions)."
    return f"{type(err).__name__}: {err}"


def _free(path) -> str:
    try:
        usage = shutil.disk_usage(Path(path).parent if not Path(path).is_dir() else path)
        return f"{usage.free / 2**20:.0f} MiB free of {usage.total / 2**30:.1f} GiB"
    except OSError:
        return "free space unknown"


def remove_if_untouched(run_dir, record: str | None = None) -> None:
    """Delete a run directory that holds only what Hydra and the lock wrote before the refusal (``.hydra/``,
    ``train.log``, ``.lock``): a refused command leaves nothing behind. One with anything a run wrote (its
    ``config.yaml`` first of all) is kept, less this session's Hydra ``record`` (``hydra.output_subdir``,
    relative to it): a session that did not run must not look, there, as if it had."""
    run_dir = Path(run_dir)
    try:
        if {p.name for p in run_dir.iterdir()} <= HYDRA_ONLY:
            shutil.rmtree(run_dir)
            cwd = Path.cwd().resolve()
            for parent in run_dir.resolve().parents:  # runs/<env>/<algo>-<shaping>/ made for it alone
                if parent == cwd or cwd not in parent.parents or any(parent.iterdir()):
                    break
                parent.rmdir()
        elif record and run_dir.resolve() in (run_dir / record).resolve().parents:
            shutil.rmtree(run_dir / record)
            if not any((run_dir / record).parent.iterdir()):  # .hydra/ held only this session's record
                (run_dir / record).parent.rmdir()
    except OSError:
        pass
