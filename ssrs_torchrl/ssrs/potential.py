"""Potential-based shaping (Ng, Harada & Russell 1999) with the SSRS estimator's R_V head as the potential.

F(s, s') = γ Φ(s') − Φ(s) is added to every sampled transition's env reward, with Φ(s) the expected reward
above r0 under R_V(s) (times ``scale``) and Φ = 0 after ``terminated`` (not after a time-limit truncation,
where the episode did not end for the agent). Such an F leaves the optimal policy of the task unchanged, which
SSRS's relabelling does not, and it uses the estimator's *ranking* of every state, where relabelling uses only
its rare confident positives.
"""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl._utils import timeit

from ssrs_torchrl.errors import require_keys
from ssrs_torchrl.ssrs.buffers import BufferTransform
from ssrs_torchrl.ssrs.estimator import RewardEstimator


def state_potential(estimator: RewardEstimator, states: torch.Tensor, scale: float = 1.0) -> torch.Tensor:
    """Φ(s) = scale · (E_{R_V(s)}[z] − r0), one value per row (0 for every state while Z holds only r0)."""
    z = estimator.reward_set
    return scale * (z.expectation(estimator.net.log_rv(states).exp()) - z.base_reward)


potential = state_potential  # its former name, kept for saved code; in the package, ``ssrs.potential`` is this module


class PotentialShaping(BufferTransform):
    """Replay-buffer transform: adds F = γΦ(s') − Φ(s) (Φ(s') = 0 where ``terminated``) to the sampled reward.

    Keys mean what :class:`~ssrs_torchrl.ssrs.relabel.SSRSRelabel`'s do: the env reward is read at ``reward_key``
    and kept at ``reward_env_key``, the shaped one written to ``shaped_reward_key``; F itself goes to
    ``bonus_key``. The estimator is a plain reference (the buffer must not own it) and runs without
    gradient, in the mode the plug-in keeps it in between its steps (eval: no dropout).

    Args:
        estimator (RewardEstimator): the reward estimator; its R_V head gives Φ.

    Keyword Args:
        gamma (float): the backbone's discount γ, in [0, 1].
        scale (float): multiplier of Φ. Defaults to ``1.0``.

    Examples:
        >>> from tensordict import TensorDict
        >>> from ssrs_torchrl.ssrs.estimator import RewardSet
        >>> est = RewardEstimator(3, 2, RewardSet(2, base_reward=0.0)).eval()
        >>> td = TensorDict({"state": torch.randn(4, 3), "action": torch.randn(4, 2),
        ...                  ("next", "state"): torch.randn(4, 3), ("next", "reward"): torch.zeros(4, 1),
        ...                  ("next", "terminated"): torch.zeros(4, 1, dtype=torch.bool)}, [4])
        >>> PotentialShaping(est, gamma=0.99)(td)["next", "reward"]  # Z = {r0}: Φ = 0, so F = 0
        tensor([[0.],
                [0.],
                [0.],
                [0.]])
    """

    ENV_ERR = "PotentialShaping shapes sampled replay-buffer rewards and cannot be attached to an env."

    def __init__(self, estimator: RewardEstimator, *, gamma: float, scale: float = 1.0, reward_key=("next", "reward"),
                 shaped_reward_key=("next", "reward"), reward_env_key=("next", "reward_env"),
                 bonus_key=("next", "potential_bonus"), terminated_key=("next", "terminated")):
        if not 0.0 <= gamma <= 1.0:
            raise ValueError(f"PotentialShaping gamma={gamma} must lie in [0, 1].")
        super().__init__(in_keys=[estimator.obs_key, estimator.next_obs_key, reward_key, terminated_key],
                         out_keys=[shaped_reward_key, reward_env_key, bonus_key, "potential"])
        self.__dict__["_estimator"] = estimator  # a reference: the buffer must not own (or eval()) the live estimator
        self.gamma, self.scale = float(gamma), float(scale)
        self.reward_key, self.shaped_reward_key, self.reward_env_key = reward_key, shaped_reward_key, reward_env_key
        self.bonus_key, self.terminated_key = bonus_key, terminated_key
        self.potential_key = "potential"
        self.sampled_batches = 0  # batches shaped so far (SSRS warns when its step() is never called beside them)

    @property
    def estimator(self) -> RewardEstimator:
        return self.__dict__["_estimator"]

    def bonus(self, state: torch.Tensor, next_state: torch.Tensor, terminated: torch.Tensor,
              with_potential: bool = False):
        """F per row: γΦ(s')·(1 − terminated) − Φ(s), with Φ of s and s' in one pass (and Φ(s) with ``with_potential``)."""
        with torch.inference_mode():
            phi, phi_next = state_potential(self.estimator, torch.cat([state, next_state]), self.scale).chunk(2)
        f = self.gamma * phi_next * ~terminated.reshape(phi_next.shape) - phi
        return (f, phi) if with_potential else f

    @timeit("relabel")
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        est = self.estimator
        require_keys(tensordict, [self.reward_key, est.obs_key, est.next_obs_key, self.terminated_key], "PotentialShaping",
                     f"it reads the env reward (reward_key), the state and the next state (the estimator's "
                     f"obs_key={est.obs_key!r}) and ('next', 'terminated') (terminated_key)")
        reward = tensordict.get(self.reward_key)
        self.sampled_batches += 1
        f, phi = self.bonus(tensordict.get(est.obs_key), tensordict.get(est.next_obs_key),
                            tensordict.get(self.terminated_key), with_potential=True)
        f = f.reshape(reward.shape).to(reward.dtype)
        tensordict.set(self.reward_env_key, reward)
        tensordict.set(self.bonus_key, f)
        tensordict.set(self.potential_key, phi.reshape(reward.shape).to(reward.dtype))  # Φ(s): its scale against Q's
        tensordict.set(self.shaped_reward_key, reward + f)
        return tensordict

    def __repr__(self) -> str:
        return f"{type(self).__name__}(gamma={self.gamma}, scale={self.scale}, shaped_reward_key={self.shaped_reward_key})"
