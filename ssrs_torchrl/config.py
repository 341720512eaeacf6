"""Checks on the composed config, run before any env or network is built."""
from __future__ import annotations

from omegaconf import DictConfig

from ssrs_torchrl.algos import ALGOS
from ssrs_torchrl.augment import AUGMENTATIONS
from ssrs_torchrl.envs import FAMILIES
from ssrs_torchrl.errors import ConfigError

__all__ = ["ConfigError", "validate_config"]


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise ConfigError(message)


def _in(value, lo, hi, *, lo_open=False, hi_open=False) -> bool:
    above = value > lo if lo_open else value >= lo
    below = value < hi if hi_open else value <= hi
    return above and below


def validate_config(cfg: DictConfig) -> None:
    """Raise :class:`ConfigError` on the first value that cannot work."""
    _check(int(cfg.total_frames) > 0, f"total_frames={cfg.total_frames} must be > 0 (env steps to collect).")
    for key in ("frames_per_batch", "batch_size", "buffer_size", "eval_every", "eval_episodes", "threads"):
        _check(int(cfg[key]) > 0, f"{key}={cfg[key]} must be a positive integer.")
    _check(int(cfg.checkpoint.every) >= 0, f"checkpoint.every={cfg.checkpoint.every} must be >= 0 env steps.")
    _check(int(cfg.checkpoint.keep_last) >= 1, f"checkpoint.keep_last={cfg.checkpoint.keep_last} must be >= 1.")
    _check(int(cfg.init_random_frames) >= 0, f"init_random_frames={cfg.init_random_frames} must be >= 0.")
    _check(float(cfg.utd) > 0, f"utd={cfg.utd} must be > 0 (gradient updates per collected env step).")
    _check(cfg.reward_scale in ("clip", "scale", "none"), f"reward_scale={cfg.reward_scale!r}; choose clip, scale or none.")
    _check(str(cfg.device).startswith(("cpu", "cuda", "mps")), f"device={cfg.device!r}: use cpu, cuda or cuda:N.")
    if str(cfg.device).startswith("cuda"):
        import torch

        _check(torch.cuda.is_available(), f"device={cfg.device!r} but CUDA is not available here; set device=cpu.")

    _check(cfg.env.family in FAMILIES, f"env.family={cfg.env.family!r} is unknown; choose one of {list(FAMILIES)}.")
    algo = cfg.algo.name
    _check(algo in ALGOS, f"algo={algo!r} is unknown; choose one of {sorted(ALGOS)}.")
    needs = ALGOS[algo][1]
    _check(
        needs == cfg.env.action_type,
        f"algo={algo} needs {needs} actions but env={cfg.env.name} has {cfg.env.action_type} actions; "
        f"choose an algo for {cfg.env.action_type} actions: "
        f"{sorted(n for n, (_, t) in ALGOS.items() if t == cfg.env.action_type) or 'none yet'}.",
    )

    sh = cfg.shaping
    _check(sh.name in ("none", "ssrs"), f"shaping={sh.name!r} is unknown; choose none or ssrs.")
    if sh.name == "ssrs":
        _check(int(sh.n_z) >= 2, f"shaping.n_z={sh.n_z} is below 2: Z needs r0 and at least one other reward.")
        _check(_in(float(sh.threshold), 0, 1, lo_open=True), f"shaping.threshold={sh.threshold} (λ) must lie in (0, 1].")
        _check(_in(float(sh.p_u), 0, 1), f"shaping.p_u={sh.p_u} must lie in [0, 1].")
        _check(_in(float(sh.beta), 0, 1), f"shaping.beta={sh.beta} must lie in [0, 1].")
        _check(_in(float(sh.c), 0, 1), f"shaping.c={sh.c} must lie in [0, 1].")
        _check(_in(float(sh.dropout), 0, 1, hi_open=True), f"shaping.dropout={sh.dropout} must lie in [0, 1).")
        _check(int(sh.update_every) >= 1, f"shaping.update_every={sh.update_every} must be >= 1.")
        _check(
            sh.base_supervision in ("balanced", "uniform", "none"),
            f"shaping.base_supervision={sh.base_supervision!r}; choose balanced, uniform or none.",
        )
        _check(sh.mode in ("sample", "buffer"), f"shaping.mode={sh.mode!r}; choose sample or buffer.")
        _check(int(sh.relabel_every) >= 1, f"shaping.relabel_every={sh.relabel_every} must be >= 1.")
        for view in ("weak", "strong"):
            name = cfg.augment[view].name
            _check(name in AUGMENTATIONS, f"augment.{view}.name={name!r} is unknown; choose one of {sorted(AUGMENTATIONS)}.")
        for key in ("labelled_capacity", "labelled_batch_size"):
            _check(int(sh[key]) > 0, f"shaping.{key}={sh[key]} must be a positive integer.")


def resolve_resume(cfg: DictConfig, output_dir: str):
    """For ``resume=<run dir>``: the saved config of that run (with ``resume`` set) and that directory;
    otherwise ``cfg`` and Hydra's output directory."""
    if not cfg.resume:
        return cfg, output_dir
    from pathlib import Path

    from omegaconf import OmegaConf

    run_dir = Path(str(cfg.resume))
    saved = run_dir / "config.yaml"
    _check(saved.is_file(), f"resume={cfg.resume}: no config.yaml there; pass the directory of an earlier run.")
    resumed = OmegaConf.load(saved)
    resumed.resume = str(run_dir)
    return resumed, run_dir
