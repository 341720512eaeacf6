"""Backbones: each ``conf/algo/<name>.yaml`` names its builder in ``_registry_.builder`` (see registry.py)."""
from __future__ import annotations

from ssrs_torchrl.algos.base import Backbone
from ssrs_torchrl.registry import build


def make_backbone(env, cfg) -> Backbone:
    """Build the backbone an ``algo/`` config describes, for ``env``."""
    return build(cfg, "algo", env, cfg)


__all__ = ["Backbone", "make_backbone"]
