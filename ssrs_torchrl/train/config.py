"""Checks on the composed config, run before any env or network is built (and before torch is imported)."""
from __future__ import annotations

import os
from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf

from ssrs_torchrl.errors import ConfigError
from ssrs_torchrl.registry import check_entries, check_env_id, validate_sections
from ssrs_torchrl.schema import CHECKPOINT, RUN, check_logger, check_seeds
from ssrs_torchrl.schema import check as _check

__all__ = ["ConfigError", "validate_config"]

_MISSING = object()

# ``${ssrs.or:${resume},<default>}``: the value unless it is null or empty. (``oc.select`` returns a
# present null as it is, which broke Hydra's default run directory.)
if not OmegaConf.has_resolver("ssrs.or"):
    OmegaConf.register_new_resolver("ssrs.or", lambda value, default: default if value in (None, "") else value)
# ``${ssrs.pid:}``: this process's id, in each session's Hydra record, so that a refused writer started in the
# same second as the live run removes its own record, not the run's
if not OmegaConf.has_resolver("ssrs.pid"):
    OmegaConf.register_new_resolver("ssrs.pid", lambda: str(os.getpid()))


def seed_label(seed, seeds=None) -> str:
    """A run's seed in its directory name: ``seed3``; a population's seeds (``seeds=``): ``seeds0-3`` for a
    range, ``seeds5,1`` otherwise.

    >>> seed_label(3), seed_label(0, [0, 1, 2, 3]), seed_label(0, [5, 1])
    ('seed3', 'seeds0-3', 'seeds5,1')
    """
    if not seeds:
        return f"seed{seed}"
    seeds = [int(s) for s in seeds]
    if len(seeds) > 1 and seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"seeds{seeds[0]}-{seeds[-1]}"
    return "seeds" + ",".join(map(str, seeds))


# ``${ssrs.seed_label:${seed},${seeds}}``: the run directory's seed part (:func:`seed_label`)
if not OmegaConf.has_resolver("ssrs.seed_label"):
    OmegaConf.register_new_resolver("ssrs.seed_label", seed_label)


def validate_config(cfg: DictConfig) -> None:
    """Raise :class:`ConfigError` on the first unknown key or value of the wrong type or out of range,
    naming the key and what it allows; then each method's requirements (``_registry_.requires`` in its
    yaml) and the checks that span keys. Torch is imported only to ask whether CUDA is there."""
    RUN.validate(cfg)
    check_seeds(cfg)
    CHECKPOINT.validate(cfg.checkpoint, "checkpoint.")
    check_logger(cfg.get("logger"))
    validate_sections(cfg)
    _check(str(cfg.device).startswith(("cpu", "cuda", "mps")), f"device={cfg.device!r}: use cpu, cuda or cuda:N.")
    if str(cfg.device).startswith("cuda"):
        import torch

        _check(torch.cuda.is_available(), f"device={cfg.device!r} but CUDA is not available here; set device=cpu.")


#: the package each logger backend needs beyond torchrl (``pip install "ssrs_torchrl[<backend>]"``)
LOGGER_PACKAGES = {"tensorboard": "tensorboard", "wandb": "wandb"}


def check_logger_installed(cfg: DictConfig) -> None:
    """Refuse a logger backend whose package is not installed here, before anything is built (located, not
    imported)."""
    from importlib.util import find_spec

    backend = OmegaConf.select(cfg, "logger.backend")
    package = LOGGER_PACKAGES.get(backend)
    _check(package is None or find_spec(package) is not None,
           f"logger={backend}: the {package} package is not installed here; pip install \"ssrs_torchrl[{backend}]\" "
           "(or choose logger=csv; a resumed run may switch logger too, its metrics so far stay as they are).")


#: what may change when a run is continued: its budget and what is only logged, evaluated or checkpointed
#: (``checkpoint`` and ``logger`` with everything under them); anything else would change the run itself
MAY_CHANGE_ON_RESUME = ("total_frames", "eval_every", "eval_episodes", "eval_envs", "checkpoint", "logger", "progress",
                        "verbose")
HISTORY = "config_history.yaml"
POPULATION_CONFIG = "population.yaml"  # a population's directory: its config (``seeds``); members in seed<k>/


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


#: the top-level keys and config groups added to the project after its first runs were saved: a saved config
#: may lack only these (each is filled with a default that does what the code did without it, and recorded);
#: any other missing key means a damaged file, which is refused rather than filled from today's defaults
ADDED_SINCE_FIRST_RUNS = ("model", "checkpoint", "verbose", "reward_scale", "reward_scale_factor", "eval_envs",
                          "eval_exploration", "seeds", "population")
#: of those, the ones whose composed value may differ from what every run before the key did (an experiment
#: sets ``eval_exploration: random``): a saved config lacking one gets this value, not the session's
BEFORE_ADDED = {"eval_exploration": "deterministic", "seeds": None}
#: the config groups: a command-line ``env=<name>`` names the option, compared with the saved section's name
GROUPS = ("env", "algo", "shaping", "augment", "model", "logger")


def load_saved_config(path) -> DictConfig:
    """A run's saved ``config.yaml``, or a :class:`ConfigError` naming the file and what is wrong with it.

    A saved config holds resolved values (it is written with ``resolve=True``): an interpolation in it is
    damage or an edit, refused before anything resolves it."""
    try:
        saved = OmegaConf.load(path)
    except Exception as err:  # noqa: BLE001 - a YAML error, a binary file, a permission error: all unreadable
        raise ConfigError(f"{path} is unreadable ({type(err).__name__}: {str(err).splitlines()[0]}); it is the "
                          "run's own record of its config: restore it (config_history.yaml lists each session's "
                          "overrides) or start a new run.") from err
    if not isinstance(saved, DictConfig):
        raise ConfigError(f"{path} holds no config mapping; restore it or start a new run.")
    found = _interpolations(saved)
    _check(not found, f"{path}: {found[0] if found else ''} is an interpolation; a saved config holds plain values "
                      "(the file was edited or damaged). Restore it or start a new run; nothing was changed.")
    try:  # before anything reads, composes or imports what it names
        check_entries(saved, untrusted=Path(path).parent)
        if isinstance(saved.get("env"), DictConfig) and "id" in saved.env:
            check_env_id(saved.env.id, "env.id", untrusted=Path(path).parent)
        check_logger(saved.get("logger"))
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from err
    return saved


def _interpolations(node, prefix: str = "") -> list[str]:
    """The keys of ``node`` whose value is an interpolation (``${...}``), read without resolving anything."""
    keys = node.keys() if isinstance(node, DictConfig) else range(len(node))
    found = []
    for key in keys:
        name = f"{prefix}{key}"
        if OmegaConf.is_interpolation(node, key):
            found.append(f"{name}={node._get_node(key)._value()}")
            continue
        child = node._get_node(key)
        if isinstance(child, (DictConfig, ListConfig)) and not child._is_none() and not child._is_missing():
            found += _interpolations(child, f"{name}.")
    return found


def check_resolvable(cfg: DictConfig) -> None:
    """Refuse a composed config with an interpolation that cannot be resolved (``total_frames=${nope}`` on the
    command line), naming the key, before anything reads it."""
    for found in _interpolations(cfg):
        key = found.split("=", 1)[0]
        try:
            _value(cfg, key)
        except Exception as err:  # noqa: BLE001 - an unknown key, a resolver that fails: unresolvable either way
            raise ConfigError(f"{found} cannot be resolved ({type(err).__name__}: {str(err).splitlines()[0]}): give "
                              f"{key} a plain value (quote a literal ${{...}} as '\\${{...}}').") from err


def _compose(overrides: list[str]) -> DictConfig:
    """This checkout's config with ``overrides``: inside a Hydra app on its search path (the user's
    ``hydra.searchpath`` included), elsewhere on the installed configs."""
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    from ssrs_torchrl.registry import trusted_search_paths

    if GlobalHydra.instance().is_initialized():
        return compose("config", overrides=overrides)
    paths = trusted_search_paths()  # evaluate's searchpath=
    if paths:
        quoted = ",".join("'" + p.replace("'", "\\'") + "'" for p in paths)
        overrides = [*overrides, f"hydra.searchpath=[{quoted}]"]
    with initialize_config_module("ssrs_torchrl.conf", version_base="1.3"):
        return compose("config", overrides=overrides)


def composed_like(saved: DictConfig, path) -> DictConfig:
    """The config this checkout composes for a saved run's group options (``env=<its env.name>``, ...)."""
    options = [f"{g}={saved[g].name}" for g in GROUPS
               if isinstance(saved.get(g), DictConfig) and isinstance(saved[g].get("name"), str)]
    try:
        return _compose(options)
    except Exception as err:  # noqa: BLE001 - an option this checkout does not have, a broken yaml of ours
        raise ConfigError(f"{path} names {' '.join(options)}, which this checkout cannot compose ({type(err).__name__}: "
                          f"{str(err).splitlines()[0]}); a method of your own needs its hydra.searchpath=... on the "
                          "command line.") from err


def check_registry(saved: DictConfig, composed: DictConfig, path) -> None:
    """Refuse a saved config whose ``_registry_`` builds a section with other code than this checkout's yaml
    for the same option: compared as any key the run cannot change, by what the entry names. An entry
    written where the code used to live (``ssrs_torchrl.shaping.ssrs:SSRSShaping``, moved to train/) names the same
    object and is the same run; one the run predates (a ``schema`` added since) is absent, not changed.
    Only differing entries are imported, and only once the allowlist admits them."""
    from ssrs_torchrl.registry import SECTIONS, load

    changed = []
    for section in SECTIONS:
        if not (isinstance(saved.get(section), DictConfig) and isinstance(composed.get(section), DictConfig)):
            continue
        before, now = saved[section].get("_registry_") or {}, composed[section].get("_registry_") or {}
        for key in ("builder", "schema"):
            old, new = before.get(key), now.get(key)
            where = f"{section}._registry_.{key}"
            if old is None or old == new:
                continue
            try:
                same = new is not None and load(old, where) is load(new, where)
            except ConfigError as err:
                if "names a module outside" in str(err):
                    raise
                same = False
            if not same:
                changed.append(f"{where} ({old} -> {new if new is not None else '<absent>'})")
    _check(not changed, f"{path}: {', '.join(changed)}: a run's builders are what its options' yaml says in this "
                        "checkout, and cannot change when it is continued or evaluated. Restore the file (or start a "
                        "new run); nothing was changed.")


def check_saved_run(run_dir) -> DictConfig:
    """A run's saved config, checked as ``resume=`` checks it (readable, no interpolation, the builders of this
    checkout, every key the run had, its schema), with the keys added since filled: what ``evaluate`` runs.

    Raises :class:`ConfigError` naming the file and the key."""
    from pathlib import Path

    path = Path(run_dir) / "config.yaml"
    _check(path.is_file(), f"{run_dir}: no config.yaml there; pass the directory of a run made by train.py.")
    saved = load_saved_config(path)
    composed = composed_like(saved, path)
    _check_saved(saved, composed, path)
    check_registry(saved, composed, path)
    _fill_added_keys(saved, composed)
    return saved


def _check_saved(saved: DictConfig, cfg: DictConfig, path) -> None:
    """Refuse a saved config that lacks a key the run had (anything but :data:`ADDED_SINCE_FIRST_RUNS`) or
    fails its schema, naming the file and the key."""
    missing = [k for k in cfg if k not in saved and k not in ADDED_SINCE_FIRST_RUNS and k != "resume"]
    _check(not missing, f"{path} lacks {', '.join(missing)}: the file is damaged (cut short or edited). Restore "
                        "it or start a new run; nothing was changed.")
    probe = saved.copy()
    for key in ADDED_SINCE_FIRST_RUNS:
        if key not in probe and key in cfg:
            probe[key] = cfg[key]
    try:
        validate_config(probe)
    except ConfigError as err:
        raise ConfigError(f"{path} fails its schema: {err} Restore the file or start a new run; nothing was "
                          "changed.") from err


def _same_as_saved(override, cfg: DictConfig, saved: DictConfig) -> bool:
    """Whether a command-line override only repeats the saved run's value (``env=fetch_reach`` for a FetchReach
    run): a group by the option's name, a key by its value."""
    key = override.key_or_group
    if override.is_delete() or override.is_add() or OmegaConf.select(cfg, key, default=_MISSING) is _MISSING:
        return False  # +experiment=..., a group the config does not hold as a key: never a repeat
    if key in GROUPS:
        return OmegaConf.select(saved, f"{key}.name") == OmegaConf.select(cfg, f"{key}.name") is not None
    try:
        return _value(cfg, key) == _value(saved, key)
    except Exception:  # noqa: BLE001 - an unresolvable saved value is not the same
        return False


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
        saved = saved_config_path(run_dir)
        _check(saved.is_file(), f"resume={cfg.resume}: no config.yaml there; pass the directory of an earlier run.")
        from hydra.core.override_parser.overrides_parser import OverridesParser

        parsed = OverridesParser.create().parse_overrides(overrides)
        parsed = [o for o in parsed if o.key_or_group != "resume"]
        resumed = load_saved_config(saved)
        parsed = [o for o in parsed if _may_change(o.key_or_group) or not _same_as_saved(o, cfg, resumed)]
        refused = [o.input_line for o in parsed if o.is_delete() or not _may_change(o.key_or_group)]
        if refused:
            _refuse(f"resume={cfg.resume}", refused)
        new = {o.key_or_group: _value(cfg, o.key_or_group) for o in parsed}
        session = "resume"
    else:
        run_dir = Path(output_dir)
        saved = saved_config_path(run_dir)
        if not saved.is_file():
            return cfg, run_dir, entry
        auto = cfg.checkpoint.get("auto_resume")
        if not (multirun if auto is None else auto):
            raise ConfigError(f"{run_dir} already holds a run (config.yaml): continue it with resume={run_dir} (or "
                              f"checkpoint.auto_resume=true), or choose another hydra.run.dir.")
        now = _flat(OmegaConf.to_container(cfg, resolve=True))
        resumed = load_saved_config(saved)
        before = _flat(OmegaConf.to_container(resumed, resolve=True))
        differ = sorted(k for k in before  # keys added since: below
                        if k != "resume" and "_registry_" not in k.split(".") and now.get(k, _MISSING) != before[k])
        refused = [f"{k} ({before.get(k, '<absent>')} -> {now.get(k, '<absent>')})" for k in differ if not _may_change(k)]
        if refused:
            _refuse(f"{run_dir} already holds a different run (auto-resume); choose another output directory, or", refused)
        check_registry(resumed, cfg, saved)  # by the code each entry names, not by where it lived
        new = {key: now[key] for key in differ if key in now}
        session = "auto-resume"
    _check_saved(resumed, cfg, saved)
    read_config_history(run_dir)  # a damaged record is refused now, not after config.yaml was rewritten
    if session == "resume":  # (auto-resume compared them with the rest of the config above)
        check_registry(resumed, composed_like(resumed, saved), saved)
    changed = {}
    for key, value in new.items():
        old = _value(resumed, key)
        if old != value:
            changed[key] = {"from": old, "to": value}
            OmegaConf.update(resumed, key, value, merge=False, force_add=True)
    added = _fill_added_keys(resumed, cfg)
    resumed.resume = str(run_dir)
    return resumed, run_dir, {**entry, "session": session, "changed": changed, **({"added": added} if added else {})}


def saved_config_path(run_dir) -> Path:
    """The config a directory's run saved: a population's ``population.yaml`` (its members each have a
    ``config.yaml`` of their own, one level down), else the run's ``config.yaml``."""
    population = Path(run_dir) / POPULATION_CONFIG
    return population if population.is_file() else Path(run_dir) / "config.yaml"


def _fill_added_keys(resumed: DictConfig, cfg: DictConfig) -> dict:
    """Give a saved config the top-level keys and config groups this version added since the run started
    (the ``model/`` group, say), at this session's composed values, and return them for the run's history.
    Only whole sections: inside a saved section (an ``algo`` the run chose) this session's composition may
    be another option's. A group is only ever added with a default that does what the code did without it
    (``model=mlp`` builds the ReLU MLPs every network was), so an old run continues as it was."""
    added = {k: BEFORE_ADDED.get(k, OmegaConf.to_container(v, resolve=True) if OmegaConf.is_config(v) else v)
             for k, v in cfg.items() if k in ADDED_SINCE_FIRST_RUNS and k not in resumed}
    for key, value in added.items():
        resumed[key] = value
    return added


def save_run_config(cfg: DictConfig, run_dir) -> None:
    """Write ``<run dir>/config.yaml`` (resolved) atomically: a kill mid-write leaves the old file or the new one,
    never a run that cannot resume; the draft is opened without following a link (:func:`rundir.write_atomic`)."""
    from ssrs_torchrl.train.rundir import write_atomic

    write_atomic(Path(run_dir) / "config.yaml", OmegaConf.to_yaml(cfg, resolve=True))


def read_config_history(run_dir) -> list:
    """The sessions ``<run dir>/config_history.yaml`` records (``[]`` where there is none yet), read as plain
    YAML; a damaged file (no list of mappings, a YAML tag, an interpolation) is a :class:`ConfigError` naming it,
    raised before the session writes anything."""
    path = Path(run_dir) / HISTORY
    if not path.is_file():
        return []
    fix = (f"{path} is damaged ({{why}}): it is the run's record of its sessions, and nothing was written. Move it "
           "aside (the run's config.yaml and checkpoints are intact), then retry; a new record starts.")
    try:
        history = OmegaConf.load(path)
    except Exception as err:  # noqa: BLE001 - a YAML error, a tag, a binary file: all unreadable
        raise ConfigError(fix.format(why=f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}")) from err
    if isinstance(history, DictConfig) and not history:
        return []  # an empty file
    _check(isinstance(history, ListConfig), fix.format(why="it holds no list of sessions"))
    found = _interpolations(history)
    _check(not found, fix.format(why=f"{found[0] if found else ''} is an interpolation"))
    _check(all(isinstance(e, DictConfig) for e in history), fix.format(why="an entry is not a mapping"))
    return OmegaConf.to_container(history)


def append_config_history(run_dir, entry: dict, past: list | None = None) -> None:
    """Append one session's record (start / resume / auto-resume, its overrides, what changed) to
    ``<run dir>/config_history.yaml`` (``past``: its entries as :func:`read_config_history` read them), atomically."""
    from ssrs_torchrl.train.rundir import write_atomic

    history = read_config_history(run_dir) if past is None else list(past)
    history.append(entry)
    write_atomic(Path(run_dir) / HISTORY, OmegaConf.to_yaml(OmegaConf.create(history)))
