"""Config schemas: the type and range of every key of a section, and the checks that span keys.

Torch-free, so bad input is refused in about a second. A method's yaml names its schema in
``_registry_.schema`` (``"module:attribute"``); a section with a schema is *closed*: a key it does not
list is a typo and is refused with the list of known keys. Values come from the yaml (the defaults
live there, once); the schema says what a value may be.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from omegaconf import DictConfig, ListConfig, OmegaConf

from ssrs_torchrl.rules import _MISSING, PROBABILITY, Rule, check  # noqa: F401 (re-exported: the schemas' vocabulary)
from ssrs_torchrl.ssrs.config import SSRSConfig


@dataclass(frozen=True)
class Schema:
    """The rules of one section; ``extra``: keys it also allows unchecked (nested groups, free lists);
    ``checks``: functions of the whole config for what spans keys (each raises :class:`ConfigError`)."""

    rules: tuple[Rule, ...]
    extra: frozenset = frozenset()
    checks: tuple[Callable[[DictConfig], None], ...] = ()

    def validate(self, node: DictConfig, prefix: str = "") -> None:
        known = {r.key.split(".")[0] for r in self.rules} | set(self.extra) | ({"name", "_registry_"} if prefix else set())
        unknown = sorted(set(node.keys()) - known)
        check(not unknown, f"unknown config key {prefix}{unknown[0] if unknown else ''}; the keys of "
              f"{prefix.rstrip('.') or 'the top level'} are {', '.join(sorted(known - {'_registry_'}))}.")
        for rule in self.rules:
            rule.check(node, prefix)


RUN = Schema(
    rules=(
        Rule("seed", int), Rule("total_frames", int, lo=0, lo_open=True), Rule("init_random_frames", int, lo=0),
        Rule("frames_per_batch", int, lo=1), Rule("utd", float, lo=0, lo_open=True), Rule("batch_size", int, lo=1),
        Rule("buffer_size", int, lo=1), Rule("eval_every", int, lo=1), Rule("eval_episodes", int, lo=1),
        Rule("eval_envs", int, lo=1), Rule("eval_exploration", str, choices=("deterministic", "random")),
        Rule("reward_scale", str, choices=("clip", "scale", "none")),
        Rule("reward_scale_factor", float, lo=0, lo_open=True), Rule("threads", int, lo=1), Rule("progress", bool),
        Rule("verbose", bool), Rule("device", str), Rule("seeds", list, lo=0, nullable=True, optional=True),
        Rule("population.vmap", bool, optional=True),
    ),
    extra=frozenset({"env", "algo", "shaping", "augment", "model", "logger", "checkpoint", "resume"}),
)


def check_seeds(cfg: DictConfig) -> None:
    """A population's ``seeds`` name each seed once (two members in one directory would be one run twice)."""
    seeds = list(cfg.get("seeds") or ())
    check(len(set(seeds)) == len(seeds), f"seeds={seeds} names a seed twice: give each seed once.")
#: the logger backends (``conf/logger/``) and the ``logger.options`` each takes (W&B's go to ``wandb.init``):
#: no option names a directory (files go under the run directory) or a service to start (torchrl's
#: ``service_backend`` / Ray options launch processes)
LOGGER_OPTIONS = {"": (), "csv": (), "tensorboard": (), "wandb": ("project", "entity", "group", "name", "tags", "notes",
                                                                  "job_type", "mode")}
WANDB_MODES = ("offline", "online", "disabled")


def _plain(value) -> bool:
    """A string, number or bool, or a list of them: an option value that names nothing to run."""
    if isinstance(value, (list, ListConfig)):
        return all(_plain(v) for v in value)
    return value is None or isinstance(value, (str, int, float, bool))


def check_logger(logger) -> None:
    """The ``logger`` section: a backend of :data:`LOGGER_OPTIONS` and only its options, plain values (refused
    before torchrl's ``get_logger`` sees them: a saved config may come from someone else)."""
    if logger is None:
        return
    check(isinstance(logger, DictConfig), f"logger={logger!r} is not allowed: it is a section (logger=csv).")
    unknown = sorted(set(logger.keys()) - {"backend", "options", "name"})
    check(not unknown, f"unknown config key logger.{unknown[0] if unknown else ''}; the keys of logger are backend "
                       "and options.")
    backend = logger.get("backend")
    check(backend in LOGGER_OPTIONS, f"logger.backend={backend!r} is not allowed: it must be one of "
          f"{', '.join(repr(b) for b in LOGGER_OPTIONS)} (logger=none, csv, tensorboard or wandb).")
    options = logger.get("options") or {}
    check(isinstance(options, DictConfig) or options == {}, f"logger.options={options!r} is not allowed: a mapping.")
    allowed = LOGGER_OPTIONS[backend]
    for key in options:
        check(key in allowed, f"logger.options.{key} is not allowed with logger.backend={backend!r}: "
              + (f"its options are {', '.join(allowed)}" if allowed else "it takes none")
              + " (a directory option, a service backend or Ray options would send files or processes outside the "
              "run, and logs go under <run dir>/metrics).")
        check(_plain(options[key]), f"logger.options.{key}={options[key]!r} is not allowed: a string or a list of them.")
    if "mode" in options:
        check(options.mode in WANDB_MODES, f"logger.options.mode={options.mode!r} is not allowed: one of "
              f"{', '.join(WANDB_MODES)}.")


CHECKPOINT = Schema(rules=(Rule("every", int, lo=0), Rule("keep_last", int, lo=1), Rule("save_buffer", bool),
                           Rule("auto_resume", bool, nullable=True)))


# --- ALE semantics (conf/env/<game>.yaml: sticky_actions, frame_skip) ------------------------------------
#: the (sticky_actions, frame_skip) of the ids ale-py 0.12 registers, ``ALE/<Game>-v5`` and ``<Game>-v4`` (same
#: emulator, same episode cap; v4 has no ``-ram`` id, so a v4 run is ``ALE/<Game>-v5`` given v4's two values)
ALE_SEMANTICS = {(0.25, 4): "v5", (0.0, (2, 5)): "v4"}


def frame_skip_of(value) -> int | tuple[int, int]:
    """``env.frame_skip`` as ALE's ``frameskip`` takes it: an int, or a ``(low, high)`` tuple (a list in yaml)."""
    if isinstance(value, (list, tuple, ListConfig)):
        low, high = value
        return int(low), int(high)
    return int(value)


def mean_frame_skip(value) -> int | float:
    """Emulator frames per env step on average: the int itself, or the mean of a range's draws ``low .. high - 1``."""
    skip = frame_skip_of(value)
    return skip if isinstance(skip, int) else (skip[0] + skip[1] - 1) / 2


def ale_semantics(env) -> dict | None:
    """What an Atari env config plays (``None`` for a config without ``sticky_actions`` and ``frame_skip``):
    its id, ``v5`` / ``v4`` (:data:`ALE_SEMANTICS`, else ``custom``), the two keys, and the mean frame skip by
    which emulator frames are counted (``frames_exact``: false where the skip is drawn each step)."""
    if not env or "sticky_actions" not in env or "frame_skip" not in env:
        return None
    sticky, skip = float(env["sticky_actions"]), frame_skip_of(env["frame_skip"])
    return {"id": str(env.get("id")), "semantics": ALE_SEMANTICS.get((sticky, skip), "custom"), "sticky_actions": sticky,
            "frame_skip": list(skip) if isinstance(skip, tuple) else skip, "mean_frame_skip": mean_frame_skip(skip),
            "frames_exact": isinstance(skip, int)}


def ale_label(semantics: dict) -> str:
    """``v5 (sticky 0.25, skip 4)``, ``v4 (sticky 0, skip 2–4)``: the table label of :func:`ale_semantics`."""
    skip = semantics["frame_skip"]
    skip = f"{skip[0]}–{skip[1] - 1}" if isinstance(skip, list) else str(skip)
    name = "" if semantics["semantics"] == "custom" else semantics["semantics"] + " "
    return f"{name}(sticky {semantics['sticky_actions']:g}, skip {skip})"


def _ale_keys(cfg: DictConfig) -> None:
    """An Atari env's sticky-action probability and frame skip, as ALE accepts them (it refuses the rest only once
    the env is built)."""
    env = cfg.env
    if env.family != "atari":
        return
    Rule("sticky_actions", float, **PROBABILITY).check(env, "env.")
    value = OmegaConf.select(env, "frame_skip", default=_MISSING)
    check(value is not _MISSING, "env.frame_skip is missing; set it to the emulator frames per env step (v5: 4).")

    def count(v):
        return isinstance(v, int) and not isinstance(v, bool) and v >= 1

    ranged = isinstance(value, (list, ListConfig)) and len(value) == 2 and all(map(count, value)) and value[0] < value[1]
    check(count(value) or ranged,
          f"env.frame_skip={value!r} is not allowed: set an int >= 1 (frames per env step; v5: 4) or a range [low, high] "
          "of ints with 1 <= low < high, which ALE draws from at every step with high exclusive (env.frame_skip=[2, 5] "
          "is 2, 3 or 4 frames: the v4 semantics).")


ENV = Schema(
    rules=(Rule("family", str), Rule("action_type", str, choices=("continuous", "discrete")),
           Rule("base_reward", float, nullable=True), Rule("eval_max_steps", int, lo=1)),
    extra=frozenset({"id", "n_z", "reward_scale", "normalize_obs", "norm_init_steps", "frame_skip", "sticky_actions",
                     "continuing_task", "reset_target", "dense_twin", "sparse_twin"}),
    checks=(_ale_keys,),
)


def _target_within_p_u(cfg: DictConfig) -> None:
    s = cfg.shaping
    if s.target_shaped_fraction is not None and not s.adaptive_p_u:
        check(s.target_shaped_fraction <= s.p_u,
              f"shaping.target_shaped_fraction={s.target_shaped_fraction} exceeds shaping.p_u={s.p_u}: only a p_u "
              f"share of the unlabelled rows is ever a candidate for shaping; set shaping.p_u={s.target_shaped_fraction} "
              "or more.")


def _target_can_be_held(cfg: DictConfig) -> None:
    """A φ* whose quantile needs the candidates of more than MAX_WINDOW_BATCHES sampled batches is refused (only
    a dialled config imports the controller, and torch with it, here)."""
    s = cfg.shaping
    if not s.target_shaped_fraction or s.mode != "sample" or s.adaptive_p_u or not s.p_u:
        return  # buffer mode decodes a p_u share of the whole buffer at once: any φ* has rows enough
    from ssrs_torchrl.ssrs.control import MAX_WINDOW_BATCHES, MIN_SHAPED_IN_WINDOW, controller_window
    per_batch = int(cfg.batch_size) * s.p_u
    lowest = MIN_SHAPED_IN_WINDOW / (MAX_WINDOW_BATCHES * int(cfg.batch_size))
    scale = 10 ** (1 - math.floor(math.log10(lowest)))
    lowest = math.ceil(lowest * scale) / scale  # two significant digits, rounded up: the value it names is held
    check(controller_window(s.target_shaped_fraction, s.p_u) <= MAX_WINDOW_BATCHES * per_batch,
          f"shaping.target_shaped_fraction={s.target_shaped_fraction} cannot be held at batch_size={cfg.batch_size} and "
          f"shaping.p_u={s.p_u}: a batch brings about {per_batch:g} candidate rows, and the quantile for so small a share "
          f"needs the candidates of more than {MAX_WINDOW_BATCHES} batches. Set shaping.target_shaped_fraction={lowest:g} "
          "or more, raise batch_size, or use shaping.mode=buffer.")


def _views_exist(cfg: DictConfig) -> None:
    from ssrs_torchrl.registry import AUGMENTATION_NAMES

    for view in ("weak", "strong"):
        Rule(f"{view}.name", str, choices=AUGMENTATION_NAMES).check(cfg.augment, "augment.")


#: ``shaping=ssrs``: every SSRSConfig field but the potential's, in sample or buffer mode (the potential is its own
#: method, ``shaping=ssrs_potential``, below)
SSRS = Schema(
    rules=SSRSConfig.rules(exclude=("gamma", "potential_scale"), mode={"choices": ("sample", "buffer")}),
    extra=frozenset(),
    checks=(_target_within_p_u, _target_can_be_held, _views_exist),
)
def _potential_shapes_every_sample(cfg: DictConfig) -> None:
    s = cfg.shaping
    check(s.mode == "sample" and s.target_shaped_fraction is None and not s.adaptive_p_u,
          "shaping=ssrs_potential adds F to every sampled transition: shaping.mode=buffer, shaping.target_shaped_fraction "
          "and shaping.adaptive_p_u do not apply to it (leave them at sample / null / false, or use shaping=ssrs).")
    check(cfg.reward_scale == "none",
          f"shaping=ssrs_potential adds F to the env reward, and reward_scale={cfg.reward_scale} would rescale r + F "
          "(the sign of every shaped reward under clip): set reward_scale=none.")


SSRS_POTENTIAL = Schema(
    rules=SSRS.rules + (SSRSConfig.rule("gamma"), SSRSConfig.rule("potential_scale")),
    checks=(_potential_shapes_every_sample, _views_exist),
)
SORS = Schema(
    rules=(Rule("ensemble", int, lo=1), Rule("trajectories", int, lo=2), Rule("update_every", int, lo=1),
           Rule("updates", int, lo=1), Rule("pairs", int, lo=1), Rule("lr", float, lo=0, lo_open=True),
           Rule("ties", str, choices=("half", "skip")), Rule("hidden", list, lo=1)),
)
HER = Schema(rules=(Rule("her_ratio", float, lo=0, hi=1),
                    Rule("strategy", str, choices=("future", "final", "episode", "random"))))
def _her_ssrs_shapes_at_sample(cfg: DictConfig) -> None:
    check(cfg.shaping.mode == "sample",
          "shaping=her_ssrs shapes each sampled batch after HER relabels its goals: shaping.mode=buffer would shape "
          "stored rewards of goals that HER then replaces (leave shaping.mode=sample).")


HER_SSRS = Schema(rules=SSRS.rules + HER.rules, checks=SSRS.checks + (_her_ssrs_shapes_at_sample,))
PLACEBO = Schema(rules=(Rule("fraction", float, lo=0, lo_open=True, hi=1),))
MLP = Schema(rules=(Rule("activation", str, choices=("relu", "tanh", "elu", "gelu", "silu")), Rule("layer_norm", bool)))


# --- backbones (conf/algo/): the keys each builder reads -------------------------------------------------
_HIDDEN = Rule("hidden_sizes", list, lo=1)
_GAMMA = Rule("gamma", float, lo=0, hi=1)
_TAU = Rule("tau", float, lo=0, hi=1, lo_open=True)
_LOSS = Rule("loss_function", str, choices=("l1", "l2", "smooth_l1"))
_GRAD_NORM = Rule("max_grad_norm", float, lo=0, lo_open=True)


def _lr(key: str = "lr") -> Rule:
    return Rule(key, float, lo=0, lo_open=True)


_EPSILON = (Rule("eps_init", float, **PROBABILITY), Rule("eps_end", float, **PROBABILITY), Rule("eps_steps", int, lo=1),
            Rule("target_update_interval", int, lo=1))


def _support_covers_something(cfg: DictConfig) -> None:
    a = cfg.algo
    check(a.v_min < a.v_max, f"algo.v_min={a.v_min} must be below algo.v_max={a.v_max}: they bound C51's support.")


DDPG = Schema(rules=(_HIDDEN, _GAMMA, _TAU, _lr("lr_actor"), _lr("lr_critic"), Rule("exploration_noise", float, lo=0), _LOSS))
SAC = Schema(rules=(_HIDDEN, _GAMMA, _TAU, _lr("lr_actor"), _lr("lr_critic"), _lr("lr_alpha"),
                    Rule("alpha_init", float, lo=0, lo_open=True), _LOSS))
DISCRETE_SAC = Schema(rules=SAC.rules + (Rule("target_entropy_weight", float, lo=0, hi=1), _GRAD_NORM))
DQN = Schema(rules=(_HIDDEN, _GAMMA, _lr(), _LOSS, Rule("double_dqn", bool), *_EPSILON, _GRAD_NORM))
C51 = Schema(rules=(_HIDDEN, Rule("num_atoms", int, lo=2), Rule("v_min", float), Rule("v_max", float), _GAMMA, _lr(),
                    *_EPSILON, _GRAD_NORM), checks=(_support_covers_something,))
RCP = Schema(rules=(Rule("variant", str, choices=("R", "A")), _HIDDEN, _GAMMA, _lr(), Rule("beta", float, lo=0, lo_open=True),
                    Rule("max_weight", float, lo=0, lo_open=True), Rule("target_scale", float, lo=0, lo_open=True),
                    _GRAD_NORM))
