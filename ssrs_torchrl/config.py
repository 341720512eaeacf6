"""Checks on the composed config, run before any env or network is built (and before torch is imported)."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from omegaconf import DictConfig, OmegaConf

from ssrs_torchrl.errors import ConfigError
from ssrs_torchrl.registry import ALGO_ACTIONS, AUGMENTATION_NAMES, FAMILIES, SHAPINGS

__all__ = ["ConfigError", "RULES", "validate_config"]

# ``${ssrs.or:${resume},<default>}``: the value unless it is null or empty. (``oc.select`` returns a
# present null as it is, which broke Hydra's default run directory.)
if not OmegaConf.has_resolver("ssrs.or"):
    OmegaConf.register_new_resolver("ssrs.or", lambda value, default: default if value in (None, "") else value)


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise ConfigError(message)


@dataclass(frozen=True)
class Rule:
    """One config key: its type and allowed range or choices (``when``: only checked if it holds)."""

    key: str
    kind: type
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple = ()
    when: Callable[[DictConfig], bool] | None = None
    nullable: bool = False  # ``null`` is allowed too (the feature is off)

    def allowed(self) -> str:
        if self.choices:
            return "one of " + ", ".join(map(str, self.choices))
        if self.lo is None and self.hi is None:
            return f"any {self.kind.__name__}"
        if self.hi is None:
            return f"an {self.kind.__name__} {'>' if self.lo_open else '>='} {self.lo:g}"
        left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
        return f"a {self.kind.__name__} in {left}{self.lo:g}, {self.hi:g}{right}"

    def check(self, cfg: DictConfig) -> None:
        if self.when is not None and not self.when(cfg):
            return
        value = OmegaConf.select(cfg, self.key, default=_MISSING)
        _check(value is not _MISSING, f"{self.key} is missing; it must be {self.allowed()}.")
        if value is None and self.nullable:
            return
        fail = f"{self.key}={value!r} is not allowed: it must be {self.allowed()}{' or null' if self.nullable else ''}."
        if self.kind is bool:
            _check(isinstance(value, bool), fail)
        elif self.kind in (int, float):
            ok_type = isinstance(value, (int, float)) and not isinstance(value, bool)
            _check(ok_type and (self.kind is float or float(value).is_integer()), fail)
            above = self.lo is None or (value > self.lo if self.lo_open else value >= self.lo)
            below = self.hi is None or (value < self.hi if self.hi_open else value <= self.hi)
            _check(above and below, fail)
        if self.choices:
            _check(value in self.choices, fail)


_MISSING = object()
_SSRS = lambda cfg: cfg.shaping.name == "ssrs"  # noqa: E731
_SORS = lambda cfg: cfg.shaping.name == "sors"  # noqa: E731
_HER = lambda cfg: cfg.shaping.name == "her"  # noqa: E731
_PROB = dict(lo=0.0, hi=1.0)

RULES = (
    Rule("seed", int), Rule("total_frames", int, lo=0, lo_open=True), Rule("init_random_frames", int, lo=0),
    Rule("frames_per_batch", int, lo=1), Rule("utd", float, lo=0, lo_open=True), Rule("batch_size", int, lo=1),
    Rule("buffer_size", int, lo=1), Rule("eval_every", int, lo=1), Rule("eval_episodes", int, lo=1),
    Rule("reward_scale", str, choices=("clip", "scale", "none")), Rule("reward_scale_factor", float, lo=0, lo_open=True),
    Rule("threads", int, lo=1), Rule("progress", bool), Rule("verbose", bool),
    Rule("checkpoint.every", int, lo=0), Rule("checkpoint.keep_last", int, lo=1), Rule("checkpoint.save_buffer", bool),
    Rule("checkpoint.auto_resume", bool, when=lambda cfg: cfg.checkpoint.get("auto_resume") is not None),  # null: auto
    Rule("env.family", str, choices=FAMILIES), Rule("env.action_type", str, choices=("continuous", "discrete")),
    Rule("env.base_reward", float), Rule("env.eval_max_steps", int, lo=1),
    Rule("algo.name", str, choices=tuple(sorted(ALGO_ACTIONS))),
    Rule("shaping.name", str, choices=SHAPINGS),
    Rule("shaping.ensemble", int, lo=1, when=_SORS), Rule("shaping.trajectories", int, lo=2, when=_SORS),
    Rule("shaping.update_every", int, lo=1, when=_SORS), Rule("shaping.updates", int, lo=1, when=_SORS),
    Rule("shaping.pairs", int, lo=1, when=_SORS), Rule("shaping.lr", float, lo=0, lo_open=True, when=_SORS),
    Rule("shaping.ties", str, choices=("half", "skip"), when=_SORS),
    Rule("shaping.her_ratio", float, lo=0, hi=1, when=_HER),
    Rule("shaping.strategy", str, choices=("future", "final", "episode", "random"), when=_HER),
    Rule("shaping.n_z", int, lo=2, when=_SSRS), Rule("shaping.threshold", float, lo=0, hi=1, lo_open=True, when=_SSRS),
    Rule("shaping.p_u", float, **_PROB, when=_SSRS), Rule("shaping.beta", float, **_PROB, when=_SSRS),
    Rule("shaping.c", float, **_PROB, when=_SSRS), Rule("shaping.dropout", float, lo=0, hi=1, hi_open=True, when=_SSRS),
    Rule("shaping.update_every", int, lo=1, when=_SSRS), Rule("shaping.lr", float, lo=0, lo_open=True, when=_SSRS),
    Rule("shaping.base_supervision", str, choices=("balanced", "uniform", "none"), when=_SSRS),
    Rule("shaping.mode", str, choices=("sample", "buffer"), when=_SSRS),
    Rule("shaping.relabel_every", int, lo=1, when=_SSRS), Rule("shaping.adaptive_p_u", bool, when=_SSRS),
    Rule("shaping.monotonicity", bool, when=_SSRS), Rule("shaping.strong_mask", bool, when=_SSRS),
    Rule("shaping.labelled_confidence_mask", bool, when=_SSRS), Rule("shaping.base_weight", float, **_PROB, when=_SSRS),
    Rule("shaping.target_shaped_fraction", float, **_PROB, nullable=True, when=_SSRS),
    Rule("shaping.controller_rate", float, lo=0, hi=1, lo_open=True, when=_SSRS),
    Rule("shaping.labelled_capacity", int, lo=1, when=_SSRS), Rule("shaping.labelled_batch_size", int, lo=1, when=_SSRS),
    Rule("augment.weak.name", str, choices=AUGMENTATION_NAMES, when=_SSRS),
    Rule("augment.strong.name", str, choices=AUGMENTATION_NAMES, when=_SSRS),
)
#: sections whose keys are all known: anything else there is a typo
CLOSED = {"": {"env", "algo", "shaping", "augment", "logger", "checkpoint", "device", "resume"}, "checkpoint": {"auto_resume"},
          "shaping": {"hidden"}}


def _check_unknown_keys(cfg: DictConfig) -> None:
    for section, extra in CLOSED.items():
        node = cfg if not section else cfg[section]
        if section == "shaping" and cfg.shaping.name == "none":
            continue
        prefix = f"{section}." if section else ""
        known = extra | {r.key[len(prefix):] for r in RULES if r.key.startswith(prefix) and "." not in r.key[len(prefix):]
                         and (r.when is None or r.when(cfg))}
        unknown = sorted(set(node.keys()) - known)
        if unknown:
            raise ConfigError(f"unknown config key {prefix}{unknown[0]}; the keys of {section or 'the top level'} are "
                              f"{', '.join(sorted(known))}.")


def validate_config(cfg: DictConfig) -> None:
    """Raise :class:`ConfigError` on the first unknown key or value of the wrong type or out of range,
    naming the key and what it allows; then the checks that span several keys."""
    _check_unknown_keys(cfg)
    for rule in RULES:
        rule.check(cfg)
    _check(str(cfg.device).startswith(("cpu", "cuda", "mps")), f"device={cfg.device!r}: use cpu, cuda or cuda:N.")
    if str(cfg.device).startswith("cuda"):
        import torch

        _check(torch.cuda.is_available(), f"device={cfg.device!r} but CUDA is not available here; set device=cpu.")
    _check(cfg.shaping.name != "her" or cfg.env.family == "fetch",
           f"shaping=her relabels goals and needs a goal-conditioned env (fetch_*), not env={cfg.env.name}.")
    if cfg.shaping.name == "ssrs" and cfg.shaping.target_shaped_fraction is not None and not cfg.shaping.adaptive_p_u:
        target, p_u = cfg.shaping.target_shaped_fraction, cfg.shaping.p_u
        _check(target <= p_u, f"shaping.target_shaped_fraction={target} exceeds shaping.p_u={p_u}: only a p_u share of "
               f"the unlabelled rows is ever a candidate for shaping; set shaping.p_u={target} or more.")
    algo, needs = cfg.algo.name, ALGO_ACTIONS[cfg.algo.name]
    _check(algo != "rcp" or cfg.shaping.name == "none",
           f"algo=rcp learns from env returns stored with each episode; it is a baseline to SSRS, not a backbone "
           f"for it: use shaping=none (got shaping={cfg.shaping.name}).")
    _check(
        needs in ("any", cfg.env.action_type),
        f"algo={algo} needs {needs} actions but env={cfg.env.name} has {cfg.env.action_type} actions; "
        f"choose an algo for {cfg.env.action_type} actions: "
        f"{sorted(n for n, t in ALGO_ACTIONS.items() if t in ('any', cfg.env.action_type))}.",
    )


#: what may change when a run is continued: its budget and what is only logged, evaluated or checkpointed
#: (``checkpoint`` and ``logger`` with everything under them); anything else would change the run itself
MAY_CHANGE_ON_RESUME = ("total_frames", "eval_every", "eval_episodes", "checkpoint", "logger", "progress", "verbose")
HISTORY = "config_history.yaml"


def _may_change(key: str) -> bool:
    return any(key == k or key.startswith(k + ".") for k in MAY_CHANGE_ON_RESUME)


def _flat(node, prefix: str = "") -> dict:
    if not isinstance(node, dict):
        return {prefix: node}
    out = {}
    for key, value in node.items():
        out.update(_flat(value, f"{prefix}.{key}" if prefix else str(key)))
    return out


def _value(cfg: DictConfig, key: str):
    value = OmegaConf.select(cfg, key)
    return OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value


def _refuse(where: str, keys: list[str]) -> None:
    allowed = ", ".join(k + (".*" if k in ("checkpoint", "logger") else "") for k in MAY_CHANGE_ON_RESUME)
    raise ConfigError(f"{where}: {', '.join(keys)} cannot change when a run is continued (its checkpoints were made "
                      f"with the saved config); only these may: {allowed}. Start a new run to change the others.")


def prepare_run(cfg: DictConfig, output_dir: str, *, overrides=(), multirun: bool = False):
    """Decide, before torch loads, which config this session runs, in which directory, and what it records.

    - ``resume=<run dir>``: that run's saved config; the command line's ``overrides`` of the keys in
      :data:`MAY_CHANGE_ON_RESUME` apply on top (``total_frames=`` extends the run), any other is refused.
    - otherwise, when ``output_dir`` already holds a run (its ``config.yaml``) and ``checkpoint.auto_resume``
      is on (null: on in multirun, off in a single run), that run is resumed. A requeued or rerun job
      composes the same config; one that differs from the saved config outside those keys is refused,
      so a different cell never continues another's checkpoints. With auto-resume off the directory is
      refused rather than mixed with a second run.

    Returns ``(cfg, run_dir, entry)``: ``entry`` is this session's record for the run's config history
    (written by the trainer once the run starts, see :func:`append_config_history`).
    """
    from datetime import datetime
    from pathlib import Path

    overrides = [str(o) for o in overrides]
    entry = {"time": datetime.now().isoformat(timespec="seconds"), "session": "start", "overrides": overrides}
    if cfg.resume:
        run_dir = Path(str(cfg.resume))
        saved = run_dir / "config.yaml"
        _check(saved.is_file(), f"resume={cfg.resume}: no config.yaml there; pass the directory of an earlier run.")
        from hydra.core.override_parser.overrides_parser import OverridesParser

        parsed = OverridesParser.create().parse_overrides(overrides)
        parsed = [o for o in parsed if o.key_or_group != "resume"]
        refused = [o.input_line for o in parsed if o.is_delete() or not _may_change(o.key_or_group)]
        if refused:
            _refuse(f"resume={cfg.resume}", refused)
        new = {o.key_or_group: _value(cfg, o.key_or_group) for o in parsed}
        session = "resume"
    else:
        run_dir = Path(output_dir)
        saved = run_dir / "config.yaml"
        if not saved.is_file():
            return cfg, run_dir, entry
        auto = cfg.checkpoint.get("auto_resume")
        if not (multirun if auto is None else auto):
            raise ConfigError(f"{run_dir} already holds a run (config.yaml): continue it with resume={run_dir} (or "
                              f"checkpoint.auto_resume=true), or choose another hydra.run.dir.")
        now = _flat(OmegaConf.to_container(cfg, resolve=True))
        before = _flat(OmegaConf.to_container(OmegaConf.load(saved), resolve=True))
        differ = sorted(k for k in now.keys() | before.keys()
                        if k != "resume" and now.get(k, _MISSING) != before.get(k, _MISSING))
        refused = [f"{k} ({before.get(k, '<absent>')} -> {now.get(k, '<absent>')})" for k in differ if not _may_change(k)]
        if refused:
            _refuse(f"{run_dir} already holds a different run (auto-resume); choose another output directory, or", refused)
        new = {key: now[key] for key in differ if key in now}
        session = "auto-resume"
    resumed = OmegaConf.load(saved)
    changed = {}
    for key, value in new.items():
        old = _value(resumed, key)
        if old != value:
            changed[key] = {"from": old, "to": value}
            OmegaConf.update(resumed, key, value, merge=False, force_add=True)
    resumed.resume = str(run_dir)
    return resumed, run_dir, {**entry, "session": session, "changed": changed}


def resolve_resume(cfg: DictConfig, output_dir: str):
    """``(cfg, run_dir)`` of :func:`prepare_run` (no overrides, single run)."""
    cfg, run_dir, _ = prepare_run(cfg, output_dir)
    return cfg, run_dir


def append_config_history(run_dir, entry: dict) -> None:
    """Append one session's record (start / resume / auto-resume, its overrides, what changed) to
    ``<run dir>/config_history.yaml``."""
    from pathlib import Path

    path = Path(run_dir) / HISTORY
    history = OmegaConf.to_container(OmegaConf.load(path)) if path.is_file() else []
    history.append(entry)
    tmp = path.with_suffix(".tmp")
    OmegaConf.save(OmegaConf.create(history), tmp)
    tmp.replace(path)
