"""The registry is the config tree: every method a config can name declares itself in its own yaml.

A backbone (``conf/algo/``), a shaping (``conf/shaping/``) or an env (``conf/env/``) carries a
``_registry_`` node:

.. code-block:: yaml

    name: rcp
    _registry_:
      builder: ssrs_torchrl.train.shaping.rcp:make_rcp   # "module:function", imported only to build
      schema: ssrs_torchrl.schema:SSRS               # optional: types and ranges of this section's keys
      requires:                                      # optional: what it works with
        actions: [continuous, discrete]              #   env action types
        families: [fetch]                            #   env families
        shapings: [none]                             #   (a backbone) the shapings it runs with
      why: "RCP learns from env returns ..."         # optional: said when a requirement fails

so adding a method is its module and its yaml, nothing else: the builders, the validation and the
requirement checks all read this node. Reading it needs no torch, so a bad choice is refused in a
second. (Hydra itself lists the options of a group when a name is unknown.)

A run's ``config.yaml`` (someone else's, perhaps) names these too, so what they may name is an allowlist,
checked before anything is imported (:func:`check_allowed`): this package's own modules, and the modules
beside a config directory the user passed on the command line (``hydra.searchpath=[file:///ext/conf]``
allows ``/ext/conf/*.py`` and ``/ext/*.py`` and packages there; ``pkg://mypkg.conf`` allows ``mypkg``).
"""
from __future__ import annotations

from importlib import import_module
from importlib.machinery import PathFinder
from pathlib import Path

from omegaconf import DictConfig

from ssrs_torchrl.errors import ConfigError

#: the view transforms ``augment.weak.name`` / ``augment.strong.name`` may name (``augment.AUGMENTATIONS``)
AUGMENTATION_NAMES = ("cutout", "entropy", "gaussian", "smooth", "translate")
SECTIONS = ("env", "algo", "shaping", "model")


PROJECT = "ssrs_torchrl"
#: modules saved runs' configs name that have moved since (the loop's wing, train/): old package -> new one
MOVED = {"ssrs_torchrl.shaping": "ssrs_torchrl.train.shaping", "ssrs_torchrl.baselines": "ssrs_torchrl.train.shaping"}
_trusted = {"roots": (), "packages": (), "searchpaths": ()}  # from the command line's: allow_search_paths


def allow_search_paths(searchpaths) -> None:
    """Trust the modules of the config search paths the user passed (Hydra's ``hydra.searchpath``, or
    ``evaluate``'s ``searchpath=``): those beside a ``file://`` config directory, and a ``pkg://`` one's package.

    >>> allow_search_paths(["file:///ext/conf", "pkg://mypkg.conf"]); _trusted["packages"]
    ('mypkg',)
    >>> allow_search_paths([])
    """
    roots, packages, kept = [], [], []
    for entry in map(str, searchpaths or ()):
        scheme, sep, rest = entry.partition("://")
        if sep and scheme == "pkg":
            packages.append(rest.split(".", 1)[0].split("/", 1)[0])
            kept.append(entry)
        elif not sep or scheme == "file":
            conf = Path(rest if sep else entry).expanduser().resolve()
            roots += [conf, conf.parent]
            kept.append(f"file://{conf}")
    _trusted.update(roots=tuple(roots), packages=tuple(packages), searchpaths=tuple(kept))


def trusted_search_paths() -> tuple[str, ...]:
    """The search paths :func:`allow_search_paths` was given (``file://`` ones made absolute)."""
    return _trusted["searchpaths"]


def check_allowed(path: str, where: str, untrusted: Path | None = None) -> None:
    """Refuse a ``_registry_`` entry that names a module outside the allowlist (module docstring), without
    importing anything (the top-level name is located on ``sys.path``, not imported). A namespace package (a
    bare folder that happens to lie on ``sys.path``, a run directory in the current one) is never trusted, nor
    is a module whose file lies inside ``untrusted`` (the run directory the entry was read from).

    >>> check_allowed("ssrs_torchrl.schema:RUN", "algo._registry_.schema")
    >>> check_allowed("subprocess:run", "algo._registry_.builder")
    Traceback (most recent call last):
    ...
    ssrs_torchrl.errors.ConfigError: algo._registry_.builder='subprocess:run' names a module outside ...
    """
    module, sep, attribute = str(path).partition(":")
    if not sep or not attribute.isidentifier() or not all(part.isidentifier() for part in module.split(".")):
        raise ConfigError(f"{where}={path!r}: a _registry_ builder or schema is 'package.module:attribute'.")
    top = module.split(".")[0]
    if top == PROJECT or top in _trusted["packages"]:
        return
    spec = PathFinder.find_spec(top)  # searches sys.path; imports (and runs) nothing
    namespace = spec is not None and spec.origin in (None, "namespace")  # a folder without __init__.py
    origin = (list(spec.submodule_search_locations or ()) or [spec.origin]) if spec and not namespace else []
    inside = bool(origin and origin[0] and untrusted is not None
                  and Path(origin[0]).resolve().is_relative_to(Path(untrusted).resolve()))
    if origin and origin[0] and not inside and Path(origin[0]).resolve().parent in _trusted["roots"]:
        return
    beside = sorted({str(r) for r in _trusted["roots"][::2]})
    raise ConfigError(
        f"{where}={path!r} names a module outside {PROJECT} and the config directories passed on the command line "
        f"({', '.join(beside) or 'none'}); nothing was imported. A run directory or config cannot choose the code "
        "that runs: a method of your own is trusted when you pass its config directory, "
        "hydra.searchpath=[file:///path/to/conf] (evaluate: searchpath=/path/to/conf), its module beside it.")


def load(path: str, where: str = "_registry_"):
    """The object named by ``"package.module:attribute"``, once :func:`check_allowed` allows it; a module that
    has moved is read where it lives now (:data:`MOVED`), so a saved run's config still loads.

    >>> load("ssrs_torchrl.shaping.ssrs:SSRSShaping") is load("ssrs_torchrl.train.shaping.ssrs:SSRSShaping")
    True
    """
    check_allowed(path, where)
    module, _, attribute = str(path).partition(":")
    old = next((o for o in MOVED if module == o or module.startswith(f"{o}.")), None)
    module = MOVED[old] + module[len(old):] if old else module
    try:
        return getattr(import_module(module), attribute)
    except (ImportError, AttributeError) as err:
        raise ConfigError(f"cannot load {path!r} ({err}); a _registry_ builder or schema is 'package.module:attribute'.") from err


def entry(node: DictConfig, section: str) -> DictConfig:
    """The ``_registry_`` node of a config section, refused with the fix if it has none."""
    meta = node.get("_registry_") if isinstance(node, DictConfig) else None
    if meta is None or "builder" not in meta:
        raise ConfigError(f"{section}={node.get('name')!r} has no _registry_.builder in its yaml: add "
                          "`_registry_: {builder: 'package.module:function'}` (see docs/extending.md).")
    return meta


def build(node: DictConfig, section: str, *args, **kwargs):
    """Call the builder the section's yaml names with ``*args, **kwargs``."""
    return load(entry(node, section).builder, f"{section}._registry_.builder")(*args, **kwargs)


def check_entries(cfg: DictConfig, untrusted: Path | None = None) -> None:
    """:func:`check_allowed` on every section's ``_registry_.builder`` and ``.schema``, importing nothing
    (``untrusted``: the run directory the config was read from)."""
    for section in SECTIONS:
        node = cfg.get(section)
        meta = node.get("_registry_") if isinstance(node, DictConfig) else None
        for key in ("builder", "schema"):
            if isinstance(meta, DictConfig) and meta.get(key):
                check_allowed(meta[key], f"{section}._registry_.{key}", untrusted)


def check_env_id(env_id, where: str, untrusted: Path | None = None) -> None:
    """An env id read from a run directory is a gymnasium id (``FetchReach-v4``, ``ALE/Seaquest-v5``); one with
    a ``module:`` prefix, which gymnasium imports to make the env, is refused unless that module is trusted as a
    ``_registry_`` builder's module is (:func:`check_allowed`), checked without importing anything."""
    if not isinstance(env_id, str):
        raise ConfigError(f"{where}={env_id!r}: an env id is a string (a registered gymnasium id).")
    module, sep, name = env_id.rpartition(":")
    if not sep:
        return
    try:
        check_allowed(f"{module}:_", where, untrusted)
    except ConfigError:
        raise ConfigError(
            f"{where}={env_id!r} names a module, {module!r}, that gymnasium would import to make the env; nothing "
            f"was imported. A run directory cannot choose the code that runs: use the registered id ({name!r}) "
            "where the env is registered by a module you trust, or pass the config directory beside that module "
            "on the command line (hydra.searchpath=[file:///path/to/conf]; evaluate: searchpath=/path/to/conf)."
        ) from None


def validate_sections(cfg: DictConfig) -> None:
    """Every section's builder and schema against the allowlist (before any is imported), then each
    section's schema (where its yaml names one), then its declared requirements against the env and the
    other sections."""
    check_entries(cfg)
    for section in SECTIONS:
        meta = entry(cfg[section], section)
        if meta.get("schema"):
            schema = load(meta.schema, f"{section}._registry_.schema")
            schema.validate(cfg[section], f"{section}.")
            for check in schema.checks:
                check(cfg)
    for section in ("algo", "shaping"):
        _check_requires(cfg, section)


def _check_requires(cfg: DictConfig, section: str) -> None:
    node = cfg[section]
    meta = entry(node, section)
    needs = meta.get("requires") or {}
    why = f" ({meta.why})" if meta.get("why") else ""
    name, env = node.name, cfg.env
    actions = list(needs.get("actions", ("continuous", "discrete")))
    if env.action_type not in actions:
        raise ConfigError(f"{section}={name} needs {' or '.join(actions)} actions but env={env.name} has "
                          f"{env.action_type} actions{why}; choose {'an algo' if section == 'algo' else 'a shaping'} "
                          f"for {env.action_type} actions.")
    families = list(needs.get("families", (env.family,)))
    if env.family not in families:
        raise ConfigError(f"{section}={name} needs an env of the {' or '.join(families)} family, not env={env.name} "
                          f"({env.family}){why}.")
    if needs.get("sparse_reward") and env.get("base_reward") is None:
        twin = f": use env={env.sparse_twin}, the sparse task it is the twin of" if env.get("sparse_twin") else ""
        raise ConfigError(f"{section}={name} needs a sparse reward with a base value r0, but env={env.name} is dense "
                          f"(env.base_reward=null){why}{twin}.")
    shapings = needs.get("shapings")
    if shapings is not None and cfg.shaping.name not in shapings:
        raise ConfigError(f"{section}={name} runs with shaping={' or '.join(shapings)} only (got shaping="
                          f"{cfg.shaping.name}){why}.")
