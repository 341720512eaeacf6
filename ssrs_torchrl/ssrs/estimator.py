"""The reward set Z and the two-headed SSRS reward estimator.

Z is a fixed-capacity set of reward values collected online; the estimator classifies a transition into
one of its slots. ``q = c·R_Q(s, a) + (1 − c)·R_V(s')`` and a transition decodes to the value of Z at
``argmax q`` when ``max q > λ``, else to the base reward ``r0``.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torch.nn import functional as F

from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory

#: Logit given to unused slots of Z. Finite on purpose: ``-inf`` turns gradients of ``logsumexp`` into NaN.
MASKED_LOGIT = -1e4


class RewardSet(nn.Module):
    """The reward set Z: at most ``capacity`` distinct reward values, always holding ``base_reward``.

    Z grows online from collected rewards (first come, first served) until full; rewards seen after
    that are ignored, since a class that does not exist cannot be predicted. Values and the fill count
    are buffers, so Z round-trips through ``state_dict``.

    Args:
        capacity (int): N_z, the number of slots (≥ 2: the base reward plus at least one other).
        base_reward (float): r0, the "nothing happened" reward (0 on Atari, −1 on FetchReach).

    Keyword Args:
        atol (float): two rewards closer than this are the same class. Defaults to ``1e-6``.

    Examples:
        >>> z = RewardSet(4, base_reward=-1.0)
        >>> z.update(torch.tensor([-1.0, 0.0, -1.0]))  # one value added
        1
        >>> z.values[z.mask]
        tensor([-1.,  0.])
        >>> z.index_of(torch.tensor([0.0, -1.0, 5.0]))
        tensor([ 1,  0, -1])
    """

    def __init__(self, capacity: int, base_reward: float, *, atol: float = 1e-6):
        super().__init__()
        if int(capacity) < 2:
            raise ValueError(
                f"RewardSet capacity={capacity} (N_z) is below 2: Z needs the base reward and at least one "
                "other value."
            )
        self.capacity = int(capacity)
        self.atol = float(atol)
        values = torch.zeros(self.capacity)
        values[0] = float(base_reward)
        self.register_buffer("values", values)
        self.register_buffer("size", torch.ones((), dtype=torch.long))

    @property
    def base_reward(self) -> float:
        return float(self.values[0])

    @property
    def mask(self) -> torch.Tensor:
        """Boolean ``[N_z]`` mask of the filled slots."""
        return torch.arange(self.capacity, device=self.values.device) < self.size

    def __len__(self) -> int:
        return int(self.size)

    def is_full(self) -> bool:
        return len(self) >= self.capacity

    def index_of(self, rewards: torch.Tensor) -> torch.Tensor:
        """Class index of each reward in Z (same shape as ``rewards``), ``-1`` where it is not in Z."""
        r = rewards.reshape(-1, 1).to(self.values.dtype)
        hit = ((r - self.values).abs() <= self.atol) & self.mask
        idx = torch.where(hit.any(-1), hit.float().argmax(-1), torch.full_like(r[:, 0], -1, dtype=torch.long))
        return idx.reshape(rewards.shape)

    def is_base(self, rewards: torch.Tensor) -> torch.Tensor:
        """True where a reward equals r0 (an *unlabelled* transition)."""
        return (rewards - self.values[0]).abs() <= self.atol

    @torch.no_grad()
    def update(self, rewards: torch.Tensor) -> int:
        """Add the distinct rewards not yet in Z, in order of first appearance, until Z is full.

        Returns the number of values added.
        """
        if self.is_full():
            return 0
        flat = rewards.reshape(-1).to(self.values.dtype)
        new = flat[self.index_of(flat) < 0]
        if new.numel() == 0:
            return 0
        uniq, inverse = torch.unique(new, return_inverse=True)
        # order of first appearance, so the slots do not depend on sorting
        first = torch.full((uniq.numel(),), new.numel(), dtype=torch.long)
        first = first.scatter_reduce(0, inverse, torch.arange(new.numel()), reduce="amin")
        uniq = uniq[first.argsort()][: self.capacity - len(self)]
        start = int(self.size)
        self.values[start : start + uniq.numel()] = uniq
        self.size += uniq.numel()
        return uniq.numel()

    def decode(self, probs: torch.Tensor, threshold: float) -> torch.Tensor:
        """α(q, λ): the value of Z at ``argmax q`` where ``max q > λ``, else r0. ``probs``: ``[..., N_z]``."""
        conf, idx = probs.max(-1)
        return torch.where(conf > threshold, self.values[idx], self.values[0])

    def spread(self) -> torch.Tensor:
        """max |z − r0| over the filled slots (1 while Z holds only r0): the unit of reward differences."""
        gap = ((self.values - self.values[0]).abs() * self.mask).max()
        return torch.where(gap > 0, gap, torch.ones_like(gap))

    def expectation(self, probs: torch.Tensor) -> torch.Tensor:
        """E_{p}[z] over the filled slots (unused slots carry no probability)."""
        return (probs * torch.where(self.mask, self.values, 0.0)).sum(-1)

    def extra_repr(self) -> str:
        return f"capacity={self.capacity}, values={self.values[self.mask].tolist()}"


def encode_action(action: torch.Tensor, obs: torch.Tensor, discrete: bool, action_dim: int) -> torch.Tensor:
    """An action as network input: discrete indices (``[...]`` or ``[..., 1]``) one-hot, one-hot or
    continuous actions as floats of the observation's dtype."""
    if discrete and action.ndim < obs.ndim:
        return F.one_hot(action.long(), action_dim).to(obs.dtype)
    if discrete and action.shape[-1] != action_dim:
        return F.one_hot(action.squeeze(-1).long(), action_dim).to(obs.dtype)
    return action.to(obs.dtype)


class EstimatorOutput(NamedTuple):
    """Log-probabilities over Z from one pass of the estimator (each ``[..., N_z]``)."""

    log_rq: torch.Tensor  # log R_Q(s, a)
    log_rv: torch.Tensor  # log R_V(s)
    log_rv_next: torch.Tensor  # log R_V(s')
    log_q: torch.Tensor  # log q = log(c·R_Q(s, a) + (1 − c)·R_V(s'))


class RewardNet(nn.Module):
    """The two heads R_Q(s, a) and R_V(s), each a masked softmax over the reward set.

    Discrete actions (integer indices or one-hot vectors) enter R_Q one-hot; continuous ones raw.
    """

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        reward_set: RewardSet,
        *,
        discrete_actions: bool = False,
        hidden: Sequence[int] = (128, 64, 32),
        dropout: float = 0.2,
        c: float = 0.5,
        network: NetworkFactory = DEFAULT_NETWORK,
    ):
        super().__init__()
        if not 0.0 <= c <= 1.0:
            raise ValueError(f"RewardEstimator c={c} must lie in [0, 1].")
        self.reward_set = reward_set
        self.discrete_actions = discrete_actions
        self.obs_dim, self.action_dim = int(obs_dim), int(action_dim)
        self.c = float(c)
        n_z = reward_set.capacity
        kwargs = dict(out_features=n_z, num_cells=list(hidden), dropout=dropout)
        self.q_head = network(in_features=obs_dim + action_dim, **kwargs)
        self.v_head = network(in_features=obs_dim, **kwargs)

    def _check_obs(self, obs: torch.Tensor) -> None:
        if obs.shape[-1] != self.obs_dim:
            raise ValueError(f"RewardEstimator obs_dim={self.obs_dim}, but the state has shape {tuple(obs.shape)}: expected "
                             f"[..., {self.obs_dim}]. Build the estimator with obs_dim={obs.shape[-1]}, or read the state "
                             "it was built for (its obs_key).")

    def _encode_action(self, action: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        index = self.discrete_actions and (action.ndim < obs.ndim or action.shape[-1] == 1)
        if not index and action.shape[-1] != self.action_dim:
            what = ("an index or a one-hot vector of that many actions" if self.discrete_actions
                    else "that many continuous features")
            raise ValueError(f"RewardEstimator action_dim={self.action_dim}, but the action has shape {tuple(action.shape)}: "
                             f"expected [..., {self.action_dim}] ({what}). Build the estimator with action_dim="
                             f"{action.shape[-1]} (SSRS.from_env reads it from the env's action spec).")
        return encode_action(action, obs, self.discrete_actions, self.action_dim)

    def _log_softmax(self, logits: torch.Tensor) -> torch.Tensor:
        return logits.masked_fill(~self.reward_set.mask, MASKED_LOGIT).log_softmax(-1)

    def log_rv(self, obs: torch.Tensor) -> torch.Tensor:
        self._check_obs(obs)
        return self._log_softmax(self.v_head(obs))

    def log_rq(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        self._check_obs(obs)
        return self._log_softmax(self.q_head(torch.cat([obs, self._encode_action(action, obs)], -1)))

    def combine(self, log_rq: torch.Tensor, log_rv_next: torch.Tensor) -> torch.Tensor:
        """log q in log space: logsumexp(log c + log R_Q, log(1 − c) + log R_V'), stable and never NaN."""
        if self.c in (0.0, 1.0):
            return log_rq if self.c == 1.0 else log_rv_next
        c = torch.tensor(self.c)
        return torch.logaddexp(log_rq + c.log(), log_rv_next + (1 - c).log())

    def forward(self, obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> EstimatorOutput:
        log_rq = self.log_rq(obs, action)
        log_rv = self.log_rv(torch.cat([obs, next_obs]))
        log_rv, log_rv_next = log_rv.chunk(2)  # one pass over s and s'
        return EstimatorOutput(log_rq, log_rv, log_rv_next, self.combine(log_rq, log_rv_next))


class RewardEstimator(TensorDictModule):
    """The SSRS reward estimator as a :class:`~tensordict.nn.TensorDictModule`.

    Reads the state, the action and the next state; writes the log-probabilities of both heads and of
    the confidence q under ``("ssrs", …)``. :meth:`infer` gives the decoded reward α(q, λ) with dropout
    off and no gradient, as relabelling needs. It holds λ (:attr:`threshold`): the loss's confidence
    mask and every relabel read it here, so one value governs them all.

    Args:
        obs_dim (int): state features.
        action_dim (int): action features (number of actions when discrete).
        reward_set (RewardSet): the reward set Z, shared with the loss and the relabel transform.

    Keyword Args:
        obs_key (NestedKey): state entry; the next state is read at ``("next", obs_key)``. Defaults to
            ``"state"``.
        action_key (NestedKey): action entry. Defaults to ``"action"``.
        discrete_actions (bool): actions enter R_Q one-hot. Defaults to ``False``.
        hidden (sequence of int): MLP widths of both heads. Defaults to ``(128, 64, 32)``.
        dropout (float): dropout of both heads in training mode. Defaults to ``0.2``.
        c (float): weight of R_Q in q. Defaults to ``0.5``.
        threshold (float): λ in (0, 1], the confidence above which a non-base value is decoded.
            Defaults to ``0.8``.
        network (NetworkFactory): builds both heads (:mod:`ssrs_torchrl.models`). Defaults to ReLU MLPs.

    Examples:
        >>> from tensordict import TensorDict
        >>> z = RewardSet(3, base_reward=0.0)
        >>> est = RewardEstimator(5, 2, z)
        >>> td = TensorDict({"state": torch.randn(4, 5), "action": torch.randn(4, 2),
        ...                  ("next", "state"): torch.randn(4, 5)}, [4])
        >>> est(td)["ssrs", "log_q"].shape
        torch.Size([4, 3])
    """

    OUT_KEYS = (("ssrs", "log_rq"), ("ssrs", "log_rv"), ("ssrs", "log_rv_next"), ("ssrs", "log_q"))

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        reward_set: RewardSet,
        *,
        obs_key="state",
        action_key="action",
        discrete_actions: bool = False,
        hidden: Sequence[int] = (128, 64, 32),
        dropout: float = 0.2,
        c: float = 0.5,
        threshold: float = 0.8,
        network: NetworkFactory = DEFAULT_NETWORK,
    ):
        net = RewardNet(
            obs_dim, action_dim, reward_set, discrete_actions=discrete_actions, hidden=hidden,
            dropout=dropout, c=c, network=network,
        )
        next_obs_key = ("next", *((obs_key,) if isinstance(obs_key, str) else obs_key))
        super().__init__(net, in_keys=[obs_key, action_key, next_obs_key], out_keys=list(self.OUT_KEYS))
        self.obs_key, self.action_key, self.next_obs_key = obs_key, action_key, next_obs_key
        self.threshold = threshold

    @property
    def threshold(self) -> float:
        """λ in (0, 1]: α(q, λ) is the argmax value of Z where ``max q > λ``, else r0."""
        return self._threshold

    @threshold.setter
    def threshold(self, value: float) -> None:
        if not 0.0 < float(value) <= 1.0:
            raise ValueError(f"RewardEstimator threshold={value} (λ) must lie in (0, 1].")
        self.__dict__["_threshold"] = float(value)

    @property
    def net(self) -> RewardNet:
        return self.module

    @property
    def reward_set(self) -> RewardSet:
        return self.module.reward_set

    @torch.no_grad()
    def infer_log_q(self, obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        """log q per row, computed in eval mode (no dropout) and without gradient."""
        was_training = self.training
        self.eval()
        try:
            return self.net(obs, action, next_obs).log_q
        finally:
            self.train(was_training)

    def infer(self, obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        """α(q, λ) per row, computed in eval mode (no dropout) and without gradient."""
        return self.reward_set.decode(self.infer_log_q(obs, action, next_obs).exp(), self.threshold)
