"""HER (Andrychowicz et al. 2017) for the Fetch envs, through torchrl's ``HERReplayBuffer``.

The buffer replaces the desired goal of a ``her_ratio`` fraction of each sampled batch with a goal
achieved later in the same episode and recomputes the reward with the env's own success rule
(gymnasium-robotics' ``compute_reward``). It does so *after* the buffer's transforms, so the flattened
``state`` the networks read is rebuilt from the relabelled goal in :meth:`HERShaping.post_sample`
(normalised with the env's statistics). SSRS and HER are alternatives (``shaping=her`` or
``shaping=ssrs``): combined, the SSRS relabel transform would shape pre-HER rewards of goals that HER
then replaces.
"""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import HERReplayBuffer, LazyTensorStorage
from torchrl.envs.transforms import Compose

from ssrs_torchrl.envs import FETCH_KEYS, STATE_KEY, obs_norm_stats
from ssrs_torchrl.shaping.base import Shaping

STRATEGIES = ("future", "final", "episode", "random")


class FetchGoalReward:
    """The env's reward for (achieved goal after the step, desired goal): −1 or 0 on Fetch."""

    def __init__(self, env):
        self.compute_reward = env.base_env._env.unwrapped.compute_reward

    def __call__(self, td: TensorDictBase) -> torch.Tensor:
        achieved = td.get(("next", "achieved_goal"))
        reward = self.compute_reward(achieved.numpy(), td.get("desired_goal").numpy(), None)
        return torch.as_tensor(reward, dtype=achieved.dtype).reshape(*achieved.shape[:-1], 1)


class HERShaping(Shaping):
    """``shaping=her``: hindsight goal relabelling in the replay buffer."""

    name = "her"

    def __init__(self, cfg, ctx):
        super().__init__()
        env = ctx.env
        if cfg.strategy not in STRATEGIES:
            raise ValueError(f"shaping.strategy={cfg.strategy!r}; choose one of {STRATEGIES}.")
        self.her_ratio, self.strategy = float(cfg.her_ratio), cfg.strategy
        self.reward_fn = FetchGoalReward(env)
        stats = obs_norm_stats(env)
        self.register_buffer("loc", stats["loc"] if stats else torch.zeros(()))
        self.register_buffer("scale", stats["scale"] if stats else torch.ones(()))

    def make_replay_buffer(self, cfg, transforms):
        return HERReplayBuffer(
            self.reward_fn, her_ratio=self.her_ratio, strategy=self.strategy,
            storage=LazyTensorStorage(int(cfg.buffer_size)), batch_size=int(cfg.batch_size),
            transform=Compose(*transforms) if transforms else None,
        )

    def post_sample(self, batch: TensorDictBase) -> TensorDictBase:
        for prefix in ((), ("next",)):
            raw = torch.cat([batch.get((*prefix, k)) for k in FETCH_KEYS], -1)
            batch.set((*prefix, STATE_KEY), (raw - self.loc) / self.scale)
        return batch
