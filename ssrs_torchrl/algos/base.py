"""What every backbone builder returns: one object the training loop can drive without knowing the algo."""
from __future__ import annotations

from dataclasses import dataclass, field

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.objectives import LossModule


@dataclass
class Backbone:
    """An RL backbone: its loss, policies, optimiser and target-network updater.

    ``update(batch)`` runs one gradient step on the sum of the loss's ``loss_*`` terms (torchrl's
    losses detach what each term must not move, so one backward pass is correct) and returns the
    terms as floats.
    """

    loss: LossModule
    explore_policy: TensorDictModuleBase
    eval_policy: TensorDictModuleBase
    optimizer: torch.optim.Optimizer
    target_updater: object | None = None
    exploration_module: object | None = None
    max_grad_norm: float | None = None
    extras: dict = field(default_factory=dict)

    def update(self, batch: TensorDictBase) -> dict[str, torch.Tensor]:
        out = self.loss(batch)
        terms = {k: v for k, v in out.items() if k.startswith("loss_")}
        total = sum(terms.values())
        self.optimizer.zero_grad(set_to_none=True)
        total.backward()
        if self.max_grad_norm:
            torch.nn.utils.clip_grad_norm_(self.loss.parameters(), self.max_grad_norm)
        self.optimizer.step()
        if self.target_updater is not None:
            self.target_updater.step()
        return {f"train/{k}": v.detach() for k, v in terms.items()}

    def step_exploration(self, frames: int) -> None:
        if self.exploration_module is not None and hasattr(self.exploration_module, "step"):
            self.exploration_module.step(frames)
