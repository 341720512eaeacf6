"""Restore a finished or stopped run from its directory, read-only, for evaluation and analysis.

    run = restore_run("runs/fetch_reach/ddpg-ssrs/seed0_20261213-101500", checkpoint="best")
    run.backbone.eval_policy, run.shaping.estimator, run.rb, run.state.env_steps, run.checkpoint_path

The run's own ``config.yaml`` rebuilds every component (:func:`~ssrs_torchrl.train.loop.make_run`) and
one checkpoint is loaded into them. Unlike ``resume=`` (:func:`~ssrs_torchrl.train.checkpointing.load_latest_good`),
nothing in the run directory is renamed, pruned or written: a checkpoint that fails its integrity check
is reported and skipped (``latest``) or refused (``best``, an explicit path), and stays where it is.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, fields
from pathlib import Path

from omegaconf import DictConfig

from ssrs_torchrl.errors import ConfigError
from ssrs_torchrl.train.loop import RunParts, make_run

log = logging.getLogger(__name__)

CHECKPOINT_CHOICES = ("latest", "best")


class RunRestoreError(ConfigError):
    """A run directory or checkpoint that cannot be restored; the message names it and what to do."""


def load_run_config(run_dir: str | Path) -> DictConfig:
    """The resolved config a run saved in ``<run dir>/config.yaml``, checked as ``resume=`` checks it
    (:func:`~ssrs_torchrl.train.config.check_saved_run`): a damaged or edited file is refused, naming the key."""
    from ssrs_torchrl.train.config import check_saved_run

    try:
        return check_saved_run(run_dir)
    except ConfigError as err:
        raise RunRestoreError(str(err)) from err


def named_checkpoint(which: str | Path, run_dir: Path) -> Path:
    """A checkpoint directory given by path, or by its name under ``<run dir>/checkpoints``."""
    path = Path(which)
    for candidate in (path, run_dir / "checkpoints" / path):
        if candidate.is_dir():
            return candidate
    folder = run_dir / "checkpoints"
    there = sorted(p.name for p in folder.iterdir() if p.is_dir()) if folder.is_dir() else []
    raise RunRestoreError(f"checkpoint={which}: no such checkpoint directory (choose latest, best, or one of "
                          f"{there} under {folder})")


def checkpoint_candidates(rotation, which: str | Path, run_dir: Path) -> list[Path]:
    """The checkpoints to try for ``which``, in order: newest first (``latest``), the rotation's kept
    best (``best``), or the one directory named (a path, or a name under ``<run dir>/checkpoints``)."""
    if which == "latest":
        from ssrs_torchrl.train.checkpointing import unrecognised

        for path, why in unrecognised(rotation).items():  # named, left in place (read-only)
            log.warning("checkpoint %s is unreadable (%s); skipped (left in place)", path, why)
        return sorted(rotation.checkpoints(), reverse=True)
    if which == "best":
        best = rotation.best()
        return [best] if best is not None else []
    return [named_checkpoint(which, run_dir)]


def load_checkpoint_readonly(checkpoint, candidates: list[Path], *, components=None, fall_back: bool = True) -> Path:
    """Load the first candidate that verifies into ``checkpoint``'s components; never touches the files.

    ``fall_back=False`` refuses (rather than skips) a candidate that fails its integrity check.
    """
    from ssrs_torchrl.train.checkpointing import refuse_unsafe_files, unsafe_cause, verify_integrity

    for path in candidates:
        refuse_unsafe_files(path)  # refused, not skipped: see checkpointing.UnsafeCheckpoint
        try:
            verify_integrity(path)
            checkpoint.load(path, components=components)
            return path
        except Exception as err:  # noqa: BLE001 - any failure means this checkpoint is unusable
            if unsafe_cause(err):
                raise unsafe_cause(err, path) from err
            if not fall_back:
                raise RunRestoreError(f"checkpoint {path} is unreadable ({type(err).__name__}: {err})") from err
            log.warning("checkpoint %s is unreadable (%s: %s); trying the previous one (left in place)",
                        path, type(err).__name__, err)
    raise RunRestoreError(
        f"no readable checkpoint among {[str(p) for p in candidates] or 'none found'} (a run stopped before "
        "its first checkpoint has nothing to restore)"
    )


def _sync_eval_normaliser(env, eval_env) -> None:
    """Give the eval env the restored statistics of the training env's observation normaliser.

    The checkpoint holds the training env's normaliser only; the eval env got a copy when it was built.
    """
    from torchrl.envs import ObservationNorm

    source = [t for t in env.transform if isinstance(t, ObservationNorm)]
    target = [t for t in eval_env.transform if isinstance(t, ObservationNorm)]
    for src, dst in zip(source, target):
        dst.loc.data.copy_(src.loc.data)
        dst.scale.data.copy_(src.scale.data)


@dataclass(kw_only=True)  # after RunParts' defaulted fields (probe): built by keyword only
class RestoredRun(RunParts):
    """A :class:`~ssrs_torchrl.train.loop.RunParts` restored from disk, with where it came from."""

    cfg: DictConfig
    run_dir: Path
    checkpoint_path: Path


def restore_run(run_dir: str | Path, *, checkpoint: str | Path = "latest", buffer: bool = True,
                device: str | None = None) -> RestoredRun:
    """Rebuild a run from ``<run dir>/config.yaml`` and load one of its checkpoints, read-only.

    Args:
        run_dir: the run's directory (what ``train.py`` wrote, or Hydra's multirun job folder).

    Keyword Args:
        checkpoint: ``"latest"`` (the newest that verifies; unreadable ones are skipped and left as they
            are), ``"best"`` (the rotation's kept best, ranked by the ``best_eval_return`` it was saved
            with), or a checkpoint directory (a path, or its name under ``<run dir>/checkpoints``).
        buffer: also restore the replay buffer (``False`` is faster for evaluation).
        device: override the saved ``device`` (e.g. ``"cpu"`` for a run trained on a GPU).

    Raises:
        RunRestoreError: no config, no such checkpoint, or none that verifies.
    """
    run_dir = Path(run_dir)
    cfg = load_run_config(run_dir)
    if checkpoint not in CHECKPOINT_CHOICES:
        named_checkpoint(checkpoint, run_dir)  # a wrong name fails before the envs are built
    if device is not None:
        cfg.device = device
    run = make_run(cfg, run_dir)
    candidates = checkpoint_candidates(run.rotation, checkpoint, run_dir)
    components = None
    if not buffer:
        components = [name for name in run.checkpoint.components if name != "replay_buffer"]
    path = load_checkpoint_readonly(run.checkpoint, candidates, components=components,
                                    fall_back=checkpoint == "latest")
    _sync_eval_normaliser(run.env, run.eval_env)
    log.info("restored %s at env step %d", path, run.state.env_steps)
    return RestoredRun(**{f.name: getattr(run, f.name) for f in fields(RunParts)}, cfg=cfg, run_dir=run_dir,
                       checkpoint_path=path)
