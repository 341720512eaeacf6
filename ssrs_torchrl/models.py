"""Networks: the ``model/`` config group says how every network of a run is built.

Each network's *size* belongs to its owner (``algo.hidden_sizes``, ``shaping.hidden``: the paper sets
them per network); its *kind* (layer type, activation, normalisation) is the model group's, shared by
the backbone, the SSRS estimator, SORS's ensemble and RCP. A ``conf/model/<name>.yaml`` names a builder
that turns its config into a :class:`NetworkFactory`; every builder asks that factory for its networks:

.. code-block:: python

    net = network(out_features=n_actions, num_cells=[256, 256])  # input size inferred at first call
    head = network(in_features=obs_dim, out_features=n_z, num_cells=[128, 64], dropout=0.2)

A new kind of network (a CNN over pixels, say) is a module with such a factory and a yaml naming it
(see docs/extending.md).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from torch import nn
from torchrl.modules import MLP

#: the activations ``model.activation`` may name (the torch-free ``schema.MLP`` lists the same names)
ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU, "gelu": nn.GELU, "silu": nn.SiLU}


class NetworkFactory(Protocol):
    def __call__(self, *, out_features: int, num_cells: Sequence[int], in_features: int | None = None,
                 dropout: float | None = None) -> nn.Module: ...


@dataclass(frozen=True)
class MLPFactory:
    """Builds torchrl :class:`~torchrl.modules.MLP` networks of one activation, optionally layer-normed.

    Each hidden layer is ``Linear → Dropout (if any) → LayerNorm (if on) → activation``; the output
    layer is linear. ``in_features=None`` gives lazy first layers (materialised at the first call).

    Examples:
        >>> import torch
        >>> make = MLPFactory(activation="tanh", layer_norm=True)
        >>> net = make(in_features=3, out_features=2, num_cells=[8, 8])
        >>> net(torch.zeros(5, 3)).shape
        torch.Size([5, 2])
        >>> [type(m).__name__ for m in net][:3]
        ['Linear', 'LayerNorm', 'Tanh']
    """

    activation: str = "relu"
    layer_norm: bool = False

    def __post_init__(self):
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"MLPFactory activation={self.activation!r}; choose one of {', '.join(ACTIVATIONS)} "
                             "(model.activation).")

    def __call__(self, *, out_features: int, num_cells: Sequence[int], in_features: int | None = None,
                 dropout: float | None = None) -> nn.Module:
        cells = [int(c) for c in num_cells]
        norm = {}
        if self.layer_norm and cells:
            norm = dict(norm_class=nn.LayerNorm, norm_kwargs=[{"normalized_shape": c} for c in cells])
        return MLP(in_features=in_features, out_features=out_features, num_cells=cells,
                   activation_class=ACTIVATIONS[self.activation], dropout=dropout or None, **norm)


#: what a builder uses when it is given no factory (library use outside a config): ReLU MLPs
DEFAULT_NETWORK = MLPFactory()


def make_mlp(cfg) -> MLPFactory:
    """The builder of ``conf/model/mlp.yaml``."""
    return MLPFactory(activation=cfg.activation, layer_norm=bool(cfg.layer_norm))
