"""The SSRS relabelling: shapes the rewards of sampled batches (:class:`SSRSRelabel`) or of the stored
transitions (:class:`BufferRelabel`) with the reward estimator.

Both share their argument names and what they mean: ``reward_key`` is the env reward they read,
``shaped_reward_key`` where the shaped reward goes, ``shaped_flag_key`` the flag of the rows whose
reward changed; λ is the estimator's (:attr:`RewardEstimator.threshold`), the one its loss uses.
"""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl._utils import timeit

from ssrs_torchrl.errors import require_keys
from ssrs_torchrl.seeding import seed_generator
from ssrs_torchrl.ssrs.buffers import BufferTransform
from ssrs_torchrl.ssrs.control import ShapedFractionController
from ssrs_torchrl.ssrs.estimator import RewardEstimator


class SSRSRelabel(BufferTransform):
    """Replay-buffer transform that shapes a ``p_u`` fraction of the sampled unlabelled rewards.

    At every ``sample()`` each unlabelled transition (env reward equal to r0) is picked with
    probability ``p_u`` and its reward replaced by the estimator's decoded reward α(q, λ); labelled
    transitions keep their true reward. The sampled batch is a copy, so the stored env rewards are
    never changed. The shaped reward goes to ``shaped_reward_key`` (by default over the env reward,
    where the backbone's loss reads it), the env reward is kept under ``reward_env_key`` and the rows
    whose reward changed are flagged under ``shaped_flag_key``.

    The estimator is held as a plain reference, not a submodule: appending this transform to a buffer
    must neither switch the live estimator to eval mode nor put its weights in the buffer's
    ``state_dict``. Inference runs in eval mode (no dropout) and under ``torch.no_grad()`` so the
    backbone's loss never reaches the estimator.

    Args:
        estimator (RewardEstimator): the reward estimator (its reward set gives r0 and Z).

    Keyword Args:
        p_u (float): shaping probability of an unlabelled transition, in [0, 1]. Defaults to ``0.1``.
        reward_key (NestedKey): the env reward, as sampled. Defaults to ``("next", "reward")``.
        shaped_reward_key (NestedKey): where the shaped reward goes. Defaults to ``("next", "reward")``.
        reward_env_key (NestedKey): where the env reward is kept. Defaults to ``("next", "reward_env")``.
        shaped_flag_key (NestedKey): boolean flag of the shaped rows. Defaults to ``("next", "shaped")``.
        controller (ShapedFractionController, optional): decodes α(q, λ), and with a target holds the
            shaped share of unlabelled rows. Defaults to the plain rule (no offset).
        seed (int, optional): seed of the transform's own generator.

    Examples:
        >>> from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
        >>> from ssrs_torchrl.ssrs.estimator import RewardEstimator, RewardSet
        >>> est = RewardEstimator(3, 2, RewardSet(2, base_reward=-1.0), threshold=0.8)
        >>> rb = TensorDictReplayBuffer(storage=LazyTensorStorage(100), batch_size=8)
        >>> _ = rb.append_transform(SSRSRelabel(est, p_u=0.5, seed=0))
        >>> # rb.sample() now returns ("next", "reward") shaped, ("next", "reward_env") and ("next", "shaped")

    """

    ENV_ERR = (
        "SSRSRelabel shapes rewards of sampled replay-buffer batches and cannot be attached to an env: "
        "append it to a replay buffer with `rb.append_transform(...)`."
    )

    def __init__(
        self,
        estimator: RewardEstimator,
        *,
        p_u: float = 0.1,
        reward_key=("next", "reward"),
        shaped_reward_key=("next", "reward"),
        reward_env_key=("next", "reward_env"),
        shaped_flag_key=("next", "shaped"),
        controller: ShapedFractionController | None = None,
        seed: int | None = None,
    ):
        if not 0.0 <= p_u <= 1.0:
            raise ValueError(f"SSRSRelabel p_u={p_u} must lie in [0, 1].")
        super().__init__(in_keys=[reward_key], out_keys=[shaped_reward_key, reward_env_key, shaped_flag_key])
        self.__dict__["_estimator"] = estimator  # unregistered on purpose, see the class docstring
        self.__dict__["_controller"] = controller or ShapedFractionController()  # the plug-in owns and saves it
        self.p_u = float(p_u)
        self.reward_key, self.shaped_reward_key = reward_key, shaped_reward_key
        self.reward_env_key, self.shaped_flag_key = reward_env_key, shaped_flag_key
        self.sampled_batches = 0  # batches shaped so far (SSRS warns when its step() is never called beside them)
        self.generator = seed_generator(torch.Generator(), seed)

    @property
    def estimator(self) -> RewardEstimator:
        return self.__dict__["_estimator"]

    @property
    def controller(self) -> ShapedFractionController:
        return self.__dict__["_controller"]

    @property
    def threshold(self) -> float:
        """λ, the estimator's."""
        return self.estimator.threshold

    @timeit("relabel")
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        require_keys(tensordict, [self.reward_key], type(self).__name__,
                     "the env reward the collector writes; the argument reward_key names it")
        reward = tensordict.get(self.reward_key)
        self.sampled_batches += 1
        z = self.estimator.reward_set
        unlabelled = z.is_base(reward)
        pick = torch.rand(reward.shape, generator=self.generator).to(reward.device) < self.p_u
        rows = (unlabelled & pick).reshape(-1).nonzero().squeeze(-1)
        shaped_reward = reward.clone()
        # while Z holds only r0, α(q, λ) is r0 for every row: nothing to infer (a φ* controller starts at the first reward)
        if rows.numel() and len(z) > 1:
            # infer on the picked rows only (with p_u = 0.1 a tenth of the work), gathering just the three
            # entries the estimator reads, not the whole batch
            est = self.estimator
            require_keys(tensordict, [est.obs_key, est.action_key, est.next_obs_key], type(self).__name__,
                         f"the estimator reads obs_key={est.obs_key!r}, action_key={est.action_key!r} and ('next', obs_key): "
                         "build the RewardEstimator (or SSRS) with the keys the replay buffer stores")
            n = reward.shape[: tensordict.batch_dims].numel()
            obs, action, next_obs = (tensordict.get(k).reshape(n, -1)[rows] if tensordict.get(k).ndim > tensordict.batch_dims
                                     else tensordict.get(k).reshape(n)[rows]
                                     for k in (est.obs_key, est.action_key, est.next_obs_key))
            with torch.inference_mode():
                # an estimator already in eval mode (the SSRS plug-in keeps it so between its steps) needs
                # no train/eval round trip over its modules
                log_q = est.net(obs, action, next_obs).log_q if not est.training else est.infer_log_q(obs, action, next_obs)
                decoded = self.controller.decode(log_q, z, est.threshold, p_u=self.p_u)
            shaped_reward.view(-1)[rows] = decoded.to(reward.dtype)
        tensordict.set(self.reward_env_key, reward)
        tensordict.set(self.shaped_reward_key, shaped_reward)
        tensordict.set(self.shaped_flag_key, shaped_reward != reward)
        return tensordict

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(threshold={self.threshold}, p_u={self.p_u}, "
            f"reward_key={self.reward_key}, shaped_reward_key={self.shaped_reward_key})"
        )


#: the most the authors' p_u schedule gives
ADAPTIVE_P_U_MAX = 0.1


def adaptive_p_u(n_labelled: int, n_stored: int, progress: float) -> float:
    """The authors' schedule: 0.01 while fewer than 50 labelled transitions exist, then
    ``min(10·N_r/|D|, 0.1)`` in the first third of training and ``min(8·N_r/|D|, 0.1)`` after."""
    if n_labelled < 50 or n_stored == 0:
        return 0.01
    factor = 10.0 if progress < 1 / 3 else 8.0
    return min(factor * n_labelled / n_stored, ADAPTIVE_P_U_MAX)


class BufferRelabel:
    """Algorithm 1 literally: shape a ``p_u`` fraction of the *stored* unlabelled transitions.

    Each call draws exactly ``round(p_u · N_unlabelled)`` stored unlabelled rows, decodes α(q, λ) for
    them with the current estimator (vectorised, ``chunk_size`` rows at a time) and writes the result
    to ``shaped_reward_key`` in storage; every other unlabelled row's shaped value is reset to r0, so a
    new call with a newer estimator replaces the old labels. Labelled rows and the env reward are never
    touched; the shaped reward of a labelled row always equals its env reward. The backbone's loss reads
    ``shaped_reward_key`` (see :meth:`Backbone.use_reward_key`).

    Use :meth:`init_keys` on collected data before ``rb.extend`` so the keys exist in storage.

    Args:
        estimator (RewardEstimator): the reward estimator.

    Keyword Args:
        p_u (float): fraction of stored unlabelled transitions shaped per call, in [0, 1]. Defaults to ``0.1``.
        reward_key (NestedKey): the env reward, as stored. Defaults to ``("next", "reward")``.
        shaped_reward_key (NestedKey): the persisted shaped reward. Defaults to ``("next", "reward_shaped")``.
        shaped_flag_key (NestedKey): flag of the rows whose shaped reward differs from the env's.
            Defaults to ``("next", "shaped")``.
        controller (ShapedFractionController, optional): decodes α(q, λ) (see :class:`SSRSRelabel`).
        chunk_size (int): rows per inference pass. Defaults to ``65536``.
        seed (int, optional): seed of the row draw.
    """

    def __init__(self, estimator: RewardEstimator, *, p_u: float = 0.1, reward_key=("next", "reward"),
                 shaped_reward_key=("next", "reward_shaped"), shaped_flag_key=("next", "shaped"),
                 controller: ShapedFractionController | None = None, chunk_size: int = 65536,
                 seed: int | None = None):
        if not 0.0 <= p_u <= 1.0:
            raise ValueError(f"BufferRelabel p_u={p_u} must lie in [0, 1].")
        self.estimator, self.p_u = estimator, float(p_u)
        self.controller = controller or ShapedFractionController()
        self.reward_key, self.shaped_reward_key, self.shaped_flag_key = reward_key, shaped_reward_key, shaped_flag_key
        self.chunk_size = int(chunk_size)
        self.generator = seed_generator(torch.Generator(), seed)

    def init_keys(self, data: TensorDictBase) -> TensorDictBase:
        """Give freshly collected data its shaped reward (= env reward) and flag (False)."""
        reward = data.get(self.reward_key)
        data.set(self.shaped_reward_key, reward.clone())
        data.set(self.shaped_flag_key, torch.zeros_like(reward, dtype=torch.bool))
        return data

    @torch.no_grad()
    def __call__(self, rb) -> torch.Tensor:
        """Relabel the buffer in place; returns the storage indices that were drawn."""
        n = len(rb)
        stored = rb.storage.get(slice(0, n))
        reward = stored.get(self.reward_key)
        z = self.estimator.reward_set
        unlabelled = z.is_base(reward).reshape(-1).nonzero().squeeze(-1)
        k = round(self.p_u * unlabelled.numel())
        chosen = unlabelled[torch.randperm(unlabelled.numel(), generator=self.generator)[:k].to(unlabelled.device)]
        shaped = torch.full((unlabelled.numel(), *reward.shape[1:]), z.base_reward, dtype=reward.dtype)
        rb.set_at_(self.shaped_reward_key, shaped, unlabelled)  # forget the previous call's labels
        rb.set_at_(self.shaped_flag_key, torch.zeros_like(shaped, dtype=torch.bool), unlabelled)
        est = self.estimator
        for start in range(0, k, self.chunk_size):
            idx = chosen[start : start + self.chunk_size]
            rows = stored[idx]
            log_q = est.infer_log_q(rows.get(est.obs_key), rows.get(est.action_key), rows.get(est.next_obs_key))
            value = self.controller.decode(log_q, z, est.threshold, p_u=self.p_u)
            value = value.reshape(-1, *reward.shape[1:]).to(reward.dtype)
            rb.set_at_(self.shaped_reward_key, value, idx)
            rb.set_at_(self.shaped_flag_key, ~z.is_base(value), idx)
        return chosen

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(threshold={self.estimator.threshold}, p_u={self.p_u}, "
                f"shaped_reward_key={self.shaped_reward_key})")
