"""``shaping=placebo``: the control of a shaping that needs no estimator. A random ``fraction`` of the sampled
unlabelled rows (env reward r0) gets the rewarded value, whatever the transition: if SSRS held at φ* = 2 % helps and
this placebo at 2 % helps as much, the gain is not the estimator's (issue 52)."""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl._utils import timeit

from ssrs_torchrl.errors import require_keys
from ssrs_torchrl.seeding import seed_generator, stream_seed
from ssrs_torchrl.ssrs.buffers import BufferTransform
from ssrs_torchrl.train.shaping.base import Shaping, ShapingContext


class PlaceboRelabel(BufferTransform):
    """Replay-buffer transform that gives each sampled unlabelled transition (env reward ``base_reward``), with
    probability ``fraction``, the rewarded value: the largest env reward stored so far (:meth:`observe`); nothing is
    shaped before the first reward. The outputs are :class:`~ssrs_torchrl.ssrs.SSRSRelabel`'s: the shaped reward
    over ``reward_key`` (where the backbone reads it), the env reward under ``reward_env_key``, the shaped rows
    flagged under ``shaped_flag_key``; the stored rewards never change.

    Args:
        base_reward (float): r0, the reward of "nothing happened".

    Keyword Args:
        fraction (float): the share of sampled unlabelled rows shaped, in (0, 1].
        reward_key, reward_env_key, shaped_flag_key (NestedKey): as :class:`~ssrs_torchrl.ssrs.SSRSRelabel`'s.
        seed (int, optional): seed of the transform's own generator.

    Examples:
        >>> from tensordict import TensorDict
        >>> placebo = PlaceboRelabel(0.0, fraction=0.5, seed=0)
        >>> batch = TensorDict({("next", "reward"): torch.zeros(1000, 1)}, [1000])
        >>> bool(placebo(batch.clone())["next", "shaped"].any())  # no reward seen yet: nothing to give
        False
        >>> placebo.observe(torch.tensor([0.0, 1.0]))
        >>> out = placebo(batch)
        >>> round(out["next", "shaped"].float().mean().item(), 1), out["next", "reward"].max().item()
        (0.5, 1.0)
    """

    def __init__(self, base_reward: float, *, fraction: float, reward_key=("next", "reward"),
                 reward_env_key=("next", "reward_env"), shaped_flag_key=("next", "shaped"), seed: int | None = None):
        if not 0.0 < float(fraction) <= 1.0:
            raise ValueError(f"PlaceboRelabel fraction={fraction} must lie in (0, 1] (the share of unlabelled rows shaped).")
        super().__init__(in_keys=[reward_key], out_keys=[reward_key, reward_env_key, shaped_flag_key])
        self.base_reward, self.fraction = float(base_reward), float(fraction)
        self.reward_key, self.reward_env_key, self.shaped_flag_key = reward_key, reward_env_key, shaped_flag_key
        self.register_buffer("rewarded", torch.tensor(float("nan")))  # checkpointed with the plug-in
        self.generator = seed_generator(torch.Generator(), seed)

    def observe(self, reward: torch.Tensor) -> None:
        """Env rewards about to be stored: the largest that is not r0 becomes the rewarded value."""
        others = reward[reward != self.base_reward]
        if others.numel():
            top = others.max().to(self.rewarded.dtype)
            self.rewarded.copy_(top if self.rewarded.isnan() else torch.maximum(self.rewarded, top))

    @timeit("relabel")
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        require_keys(tensordict, [self.reward_key], type(self).__name__,
                     "the env reward the collector writes; the argument reward_key names it")
        reward = tensordict.get(self.reward_key)
        shaped = reward.clone()
        if not self.rewarded.isnan():
            pick = (reward == self.base_reward) & (torch.rand(reward.shape, generator=self.generator) < self.fraction)
            shaped[pick] = self.rewarded.to(reward.dtype)
        tensordict.set(self.reward_env_key, reward)
        tensordict.set(self.reward_key, shaped)
        tensordict.set(self.shaped_flag_key, shaped != reward)
        return tensordict


class PlaceboShaping(Shaping):
    """``shaping=placebo``: :class:`PlaceboRelabel` as the trainer's plug-in (``shaping.fraction``), its generator
    seeded from the run's ``(seed, "placebo")`` stream; logs the shaped share of the sampled unlabelled rows."""

    name = "placebo"

    def __init__(self, cfg, ctx: ShapingContext):
        super().__init__()
        if ctx.base_reward is None:
            raise ValueError("shaping=placebo needs the env's base reward r0 (env.base_reward); a dense twin has none.")
        self.relabel = PlaceboRelabel(ctx.base_reward, fraction=float(cfg.fraction), seed=stream_seed(ctx.seed, "placebo"))

    def transforms(self):
        return [self.relabel]

    def sample_chunk(self, step: int, remaining: int) -> int:
        return remaining  # each row is picked on its own: one big sample is the small ones

    def generators(self) -> list[torch.Generator]:
        return [self.relabel.generator]

    def observe(self, data: TensorDictBase) -> None:
        self.relabel.observe(data.get(("next", "reward")))

    def update(self, batch: TensorDictBase, step: int) -> dict:
        env = batch.get(self.relabel.reward_env_key)
        unlabelled = env == self.relabel.base_reward
        shaped = batch.get(self.relabel.shaped_flag_key)
        return {"placebo/unlabelled_shaped_fraction": (shaped & unlabelled).sum() / unlabelled.sum().clamp_min(1)}
