"""The registry is the config tree: every method a config can name declares itself in its own yaml.

A backbone (``conf/algo/``), a shaping (``conf/shaping/``) or an env (``conf/env/``) carries a
``_registry_`` node:

.. code-block:: yaml

    name: rcp
    _registry_:
      builder: ssrs_torchrl.baselines.rcp:make_rcp   # "module:function", imported only to build
      schema: ssrs_torchrl.schema:SSRS               # optional: types and ranges of this section's keys
      requires:                                      # optional: what it works with
        actions: [continuous, discrete]              #   env action types
        families: [fetch]                            #   env families
        shapings: [none]                             #   (a backbone) the shapings it runs with
      why: "RCP learns from env returns ..."         # optional: said when a requirement fails

so adding a method is its module and its yaml, nothing else: the builders, the validation and the
requirement checks all read this node. Reading it needs no torch, so a bad choice is refused in a
second. (Hydra itself lists the options of a group when a name is unknown.)
"""
from __future__ import annotations

from importlib import import_module

from omegaconf import DictConfig

from ssrs_torchrl.errors import ConfigError

#: the view transforms ``augment.weak.name`` / ``augment.strong.name`` may name (``augment.AUGMENTATIONS``)
AUGMENTATION_NAMES = ("cutout", "entropy", "gaussian", "smooth", "translate")
SECTIONS = ("env", "algo", "shaping", "model")


def load(path: str):
    """The object named by ``"package.module:attribute"``."""
    module, _, attribute = str(path).partition(":")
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
    return load(entry(node, section).builder)(*args, **kwargs)


def validate_sections(cfg: DictConfig) -> None:
    """Each section's schema (where its yaml names one), then its declared requirements against the env
    and the other sections."""
    for section in SECTIONS:
        meta = entry(cfg[section], section)
        if meta.get("schema"):
            schema = load(meta.schema)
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
