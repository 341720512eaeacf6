"""Backbones: each ``conf/algo/<name>.yaml`` names its builder in ``_registry_.builder`` (see registry.py)."""
from __future__ import annotations

from ssrs_torchrl.algos.base import Backbone
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory
from ssrs_torchrl.registry import build


def make_backbone(env, cfg, network: NetworkFactory = DEFAULT_NETWORK) -> Backbone:
    """Build the backbone an ``algo/`` config describes, for ``env``, its networks from ``network``
    (:func:`make_network_factory` of the ``model/`` config)."""
    return build(cfg, "algo", env, cfg, network=network)


def make_network_factory(cfg) -> NetworkFactory:
    """The factory a ``model/`` config describes (its yaml names the builder, e.g. ``models.make_mlp``)."""
    return build(cfg, "model", cfg)


__all__ = ["Backbone", "make_backbone", "make_network_factory"]
