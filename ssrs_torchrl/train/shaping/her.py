"""HER (Andrychowicz et al. 2017) for the Fetch envs, through torchrl's ``HERReplayBuffer``.

The buffer replaces the desired goal of a ``her_ratio`` fraction of each sampled batch with a goal
achieved later in the same episode and recomputes the reward with the env's own success rule
(gymnasium-robotics' ``compute_reward``). It does so *after* the buffer's transforms, so the flattened
``state`` the networks read is rebuilt from the relabelled goal in :meth:`HERShaping.post_sample`
(normalised with the env's statistics). ``shaping=her_ssrs`` composes the two: HER first, then SSRS's
relabel in ``post_sample`` (as a buffer transform it would shape pre-HER rewards of goals that HER then
replaces): :mod:`ssrs_torchrl.train.shaping.her_ssrs`.
"""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import HERReplayBuffer, LazyTensorStorage
from torchrl.envs.transforms import Compose

from ssrs_torchrl.envs import FETCH_KEYS, STATE_KEY, obs_norm_stats
from ssrs_torchrl.train.shaping.base import Shaping

STRATEGIES = ("future", "final", "episode", "random")


class FetchGoalReward:
    """The env's reward for (achieved goal after the step, desired goal): −1 or 0 on Fetch."""

    def __init__(self, env):
        self.compute_reward = env.base_env._env.unwrapped.compute_reward

    def __call__(self, td: TensorDictBase) -> torch.Tensor:
        achieved = td.get(("next", "achieved_goal"))
        reward = self.compute_reward(achieved.numpy(), td.get("desired_goal").numpy(), None)
        return torch.as_tensor(reward, dtype=achieved.dtype).reshape(*achieved.shape[:-1], 1)


class WrappingHERReplayBuffer(HERReplayBuffer):
    """torchrl's :class:`~torchrl.data.HERReplayBuffer`, able to sample once its storage has wrapped around.

    torchrl 0.14.1 decides whether to rebuild its episode cache by comparing ``(len, storage._last_cursor,
    is_full)`` with ``!=``; once the buffer is full an extend's cursor is a tensor of indices, the tuple
    comparison asks a multi-element tensor for its truth value, and the first sample after a second wrapping
    write raises ("Boolean value of Tensor with more than one value is ambiguous"): a PointMaze HER run died
    just past ``buffer_size`` env steps.
    Here the cursor enters the key as a tuple of ints.

    Examples:
        >>> from tensordict import TensorDict
        >>> rb = WrappingHERReplayBuffer(lambda td: torch.zeros(td.shape[0], 1), storage=LazyTensorStorage(4),
        ...                              batch_size=2)
        >>> td = TensorDict({"achieved_goal": torch.zeros(3, 2), "desired_goal": torch.zeros(3, 2),
        ...                  "next": {"achieved_goal": torch.zeros(3, 2), "reward": torch.zeros(3, 1),
        ...                           "done": torch.ones(3, 1, dtype=torch.bool)}}, [3])
        >>> for _ in range(3):  # 9 rows into 4: the second and third writes wrap; torchrl's buffer raised on the third
        ...     _ = rb.extend(td)
        ...     batch = rb.sample()
        >>> batch.shape
        torch.Size([2])
    """

    def _storage_cache_key(self, storage) -> tuple:
        length, cursor, full = super()._storage_cache_key(storage)
        if isinstance(cursor, torch.Tensor):
            cursor = tuple(cursor.reshape(-1).tolist())
        return length, cursor, full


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
        return WrappingHERReplayBuffer(
            self.reward_fn, her_ratio=self.her_ratio, strategy=self.strategy,
            storage=LazyTensorStorage(int(cfg.buffer_size)), batch_size=int(cfg.batch_size),
            transform=Compose(*transforms) if transforms else None,
        )

    def post_sample(self, batch: TensorDictBase) -> TensorDictBase:
        for prefix in ((), ("next",)):
            raw = torch.cat([batch.get((*prefix, k)) for k in FETCH_KEYS], -1)
            batch.set((*prefix, STATE_KEY), (raw - self.loc) / self.scale)
        return batch
