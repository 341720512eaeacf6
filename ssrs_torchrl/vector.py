"""Copies of one gym env side by side whose idle copies cost nothing: torchrl's partial steps on a vector env.

torchrl marks the sub-envs a step is for with a boolean ``"_step"`` entry (a :class:`~torchrl.envs.SerialEnv`
steps only those); a :class:`~torchrl.envs.GymWrapper` of a gymnasium vector env ignores it and steps every
copy. :func:`~ssrs_torchrl.train.loop.play_first_episodes` leaves the copies whose counted episode is over (and
those with no episode to play) out of each step, so on these two classes an evaluation's emulator steps are
those of its counted episodes only.
"""
from __future__ import annotations

from copy import deepcopy

import gymnasium as gym
import numpy as np
from gymnasium.vector.utils import concatenate, iterate
from torchrl.envs import GymWrapper


class PartialStepVectorEnv(gym.vector.SyncVectorEnv):
    """A ``SyncVectorEnv`` with auto-reset off whose :attr:`step_mask` (set before a step; ``None``: all)
    says which copies step: the others stand still, their observation and done flags as they were and
    reward 0, and their envs are not called.

    Examples:
        >>> env = PartialStepVectorEnv([lambda: gym.make("CartPole-v1")] * 2)
        >>> obs, _ = env.reset(seed=[0, 1])
        >>> env.step_mask = np.array([True, False])
        >>> after, reward, *_ = env.step(np.array([1, 1]))
        >>> bool((after[1] == obs[1]).all()), reward.tolist()
        (True, [1.0, 0.0])
    """

    def __init__(self, env_fns, **kwargs):
        super().__init__(env_fns, autoreset_mode=gym.vector.AutoresetMode.DISABLED, **kwargs)
        self.step_mask: np.ndarray | None = None

    def step(self, actions):
        if self.step_mask is None or self.step_mask.all():
            return super().step(actions)
        infos = {}
        for i, (action, env) in enumerate(zip(iterate(self.action_space, actions), self.envs, strict=True)):
            if not self.step_mask[i]:
                self._rewards[i] = 0.0
                continue
            assert not self._autoreset_envs[i], "a copy whose episode ended steps only after a reset"
            (self._env_obs[i], self._rewards[i], self._terminations[i], self._truncations[i],
             info) = env.step(action)
            infos = self._add_info(infos, info, i)
        self._observations = concatenate(self.single_observation_space, self._env_obs, self._observations)
        self._autoreset_envs = np.logical_or(self._terminations, self._truncations)
        return (deepcopy(self._observations) if self.copy else self._observations, np.copy(self._rewards),
                np.copy(self._terminations), np.copy(self._truncations), infos)


class PartialStepGymWrapper(GymWrapper):
    """A :class:`~torchrl.envs.GymWrapper` of a :class:`PartialStepVectorEnv` that hands torchrl's
    ``"_step"`` mask to it, so a partial step steps only the copies it names. (A partial reset, after some copies
    ended, torchrl already hands on as gymnasium's ``reset_mask``: with auto-reset off it resets only those.)"""

    def _step(self, tensordict):
        mask = tensordict.get("_step", None)
        self._env.step_mask = None if mask is None else mask.reshape(-1).cpu().numpy()
        try:
            return super()._step(tensordict)
        finally:
            self._env.step_mask = None
