"""SSRS in any TorchRL loop: one object that owns the reward set Z, the estimator, the labelled store, the weak
and strong views, the loss, its optimiser and its cadence, and hands the replay buffer its transform.

A loop that already has a collector, a replay buffer and a backbone loss adds four lines::

    ssrs = SSRS.from_env(env, base_reward=-1.0)          # r0: the "nothing happened" reward
    for t in ssrs.transforms():
        rb.append_transform(t)                            # sampled batches carry the shaped reward
    ...
    for data in collector:
        ssrs.observe(data)                                # Z grows, rewarded rows go to the labelled store
        rb.extend(data)
        for _ in range(updates):
            batch = rb.sample()
            ...backbone update on batch...
            ssrs.step(batch)                              # an estimator step when one is due

The trainer's plug-in (:class:`ssrs_torchrl.train.shaping.ssrs.SSRSShaping`) is this class, so the loop of
``train.py`` and a user's own loop run the same code.
"""
from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import fields, replace

import torch
from tensordict import NestedKey, TensorDictBase
from torch import nn
from torchrl._utils import timeit
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from ssrs_torchrl.errors import check_finite, require_keys
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory
from ssrs_torchrl.optim import make_adam
from ssrs_torchrl.seeding import stream_seed
from ssrs_torchrl.ssrs.augment import make_view
from ssrs_torchrl.ssrs.buffers import BufferDump, dump_filled_rows_only
from ssrs_torchrl.ssrs.config import MODES, SSRSConfig  # noqa: F401 (MODES: re-exported)
from ssrs_torchrl.ssrs.control import ShapedFractionController
from ssrs_torchrl.ssrs.estimator import RewardEstimator, RewardSet
from ssrs_torchrl.ssrs.objectives import SSRSLoss
from ssrs_torchrl.ssrs.potential import PotentialShaping
from ssrs_torchrl.ssrs.relabel import ADAPTIVE_P_U_MAX, BufferRelabel, SSRSRelabel, adaptive_p_u

log = logging.getLogger(__name__)

#: MODES: ``sample``: the relabel transform shapes each sampled batch; ``buffer``: Algorithm 1, shaped rewards persisted
#: in storage; ``potential``: F = γΦ(s') − Φ(s) from the estimator added to every sampled reward
#: the views SSRS makes of the states when none are named: a little Gaussian noise and the paper's entropy augmentation
DEFAULT_WEAK = {"name": "gaussian", "sigma": 0.1}
DEFAULT_STRONG = {"name": "entropy", "n_chunks": 16}
#: observed rows at which SSRS checks once that r0 is the common reward (early, before a policy that succeeds often
#: makes it rarer), and shaped batches after which it checks that step() is being called
R0_CHECK_ROWS, STEP_CHECK_BATCHES = 256, 100


def _nested(key: NestedKey) -> tuple:
    return (key,) if isinstance(key, str) else tuple(key)


class SSRS(nn.Module):
    """Semi-Supervised Reward Shaping for a TorchRL loop of your own.

    Owns the reward set Z (:class:`RewardSet`), the estimator (:class:`RewardEstimator`), its loss
    (:class:`SSRSLoss`) and Adam optimiser, the store of rewarded transitions, the weak and strong views and
    the replay-buffer transform that shapes sampled rewards (:class:`SSRSRelabel`, or :class:`PotentialShaping`
    with ``mode="potential"``). Your loop calls three things:

    * ``for t in ssrs.transforms(): rb.append_transform(t)`` once: each ``rb.sample()`` then carries the shaped
      reward at ``("next", "reward")`` (where torchrl's losses read it), the env reward at
      ``("next", "reward_env")`` and the flag of the shaped rows at ``("next", "shaped")``.
    * :meth:`observe` on every collected batch, before or after ``rb.extend``: Z grows from new reward values and
      rewarded transitions are kept in the labelled store. Without it nothing is ever shaped.
    * :meth:`step` after every backbone update, with the batch it trained on: it counts the update and, when one is
      due, takes one estimator step on that batch plus a draw from the labelled store (views made on exactly those
      rows). The estimator always trains on the env reward, never on its own labels.

    The cadence is one estimator step every ``update_every`` backbone updates (default 25: once per 50-step
    FetchReach episode at 0.5 updates per env step), or, with ``update_every_env_steps=K``, one step for every K
    env steps :meth:`observe` has seen (the paper's "once per episode" is ``K`` = the episode length), taken at the
    next :meth:`step` calls, at most one per call; steps a batch made due but no :meth:`step` took before the next
    :meth:`observe` are dropped, so a warm-up of collection without updates does not end in a burst.

    Args:
        obs_dim (int): features of the state the estimator reads at ``obs_key``.
        action_dim (int): action features (the number of actions when discrete).
        base_reward (float): r0, the "nothing happened" reward (0 on Atari and PointMaze, −1 on Fetch).

    Keyword Args:
        obs_key (NestedKey): the state entry (one flat vector per transition); the next state is read at
            ``("next", obs_key)``. Defaults to ``"observation"``.
        action_key (NestedKey): the action entry. Defaults to ``"action"``.
        reward_key (NestedKey): the env reward's name under ``"next"``, as torchrl's losses name it
            (``loss.set_keys(reward=...)``); the env reward is kept beside it at ``<leaf>_env`` and the shaped rows
            flagged at ``"shaped"``, both under the same parent. Defaults to ``"reward"``: ``("next", "reward")``.
        discrete_actions (bool): actions are indices or one-hot vectors. Defaults to ``False``.
        config (SSRSConfig, optional): every knob of the method (N_z, λ, β, p_u, φ*, the mode, the cadence, the
            estimator's size and optimiser...), each with its default and range: :class:`SSRSConfig`.
        **knobs: the same knobs as keyword arguments, over ``config``'s (``SSRS(..., p_u=0.2, update_every=5)``).
        weak, strong (str or mapping): the views, an augmentation name of :data:`ssrs_torchrl.ssrs.augment.AUGMENTATIONS`
            or a mapping with ``name`` and its keyword arguments. Defaults to :data:`DEFAULT_WEAK`, :data:`DEFAULT_STRONG`.
        network (NetworkFactory): builds the estimator's heads. Defaults to ReLU MLPs.
        seed (int, optional): seeds the views' and the relabel's own generators (the network's initial weights
            come from torch's global generator, as any module's do).

    Examples:
        >>> from tensordict import TensorDict
        >>> ssrs = SSRS(3, 2, base_reward=0.0, update_every=1, labelled_batch_size=4, seed=0)
        >>> data = TensorDict({"observation": torch.randn(8, 3), "action": torch.randn(8, 2),
        ...     ("next", "observation"): torch.randn(8, 3),
        ...     ("next", "reward"): torch.tensor([[1.0]] + [[0.0]] * 7)}, [8])
        >>> ssrs.observe(data)
        >>> len(ssrs.reward_set), len(ssrs.labelled)
        (2, 1)
        >>> batch = ssrs.transforms()[0](data.clone())  # what rb.sample() does with the transform appended
        >>> metrics = ssrs.step(batch)
        >>> ssrs.estimator_updates, sorted(k for k in metrics if k.startswith("ssrs/loss_"))
        (1, ['ssrs/loss_qv', 'ssrs/loss_r', 'ssrs/loss_s'])
    """

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        base_reward: float,
        *,
        obs_key: NestedKey = "observation",
        action_key: NestedKey = "action",
        reward_key: NestedKey = "reward",
        discrete_actions: bool = False,
        config: SSRSConfig | None = None,
        weak: str | Mapping | None = None,
        strong: str | Mapping | None = None,
        network: NetworkFactory = DEFAULT_NETWORK,
        seed: int | None = None,
        **knobs,
    ):
        super().__init__()
        if base_reward is None:
            raise ValueError("SSRS base_reward is None: SSRS needs r0, the reward of the transitions where nothing "
                             "happened (a sparse reward); a dense reward has none.")
        unknown = sorted(set(knobs) - {f.name for f in fields(SSRSConfig)})
        if unknown:
            raise TypeError(f"SSRS got an unexpected argument {unknown[0]!r}; its knobs are the fields of SSRSConfig: "
                            f"{', '.join(f.name for f in fields(SSRSConfig))}.")
        #: every knob, checked (:class:`SSRSConfig`): ``config`` with the keyword arguments on top
        self.config = cfg = replace(config or SSRSConfig(), **knobs)
        self.obs_key, self.action_key = obs_key, action_key
        self.next_obs_key = ("next", *_nested(obs_key))
        *parent, leaf = _nested(reward_key)
        #: the env reward as collected, where the sample-mode transform keeps it once shaped, the shaped rows' flag
        self.reward_key, self.reward_env_key = ("next", *parent, leaf), ("next", *parent, f"{leaf}_env")
        self.shaped_flag_key = ("next", *parent, "shaped")
        #: what the estimator reads of a transition (its views are made from these): all the labelled store keeps
        self.source_keys = [obs_key, action_key, self.next_obs_key, self.reward_key]
        self.reward_set = RewardSet(int(cfg.n_z), base_reward)
        self.estimator = RewardEstimator(
            obs_dim, action_dim, self.reward_set, obs_key=obs_key, action_key=action_key,
            discrete_actions=discrete_actions, hidden=list(cfg.hidden), dropout=float(cfg.dropout), c=float(cfg.c),
            threshold=float(cfg.threshold), network=network,  # λ is held here, read by the loss and the relabel
        )
        self.loss = SSRSLoss(
            self.estimator, beta=float(cfg.beta), base_supervision=cfg.base_supervision, monotonicity=bool(cfg.monotonicity),
            strong_mask=bool(cfg.strong_mask), labelled_confidence_mask=bool(cfg.labelled_confidence_mask),
            base_weight=float(cfg.base_weight),
        )
        obs_leaf = _nested(obs_key)[-1]
        self.loss.set_keys(weak_state=f"{obs_leaf}_weak", strong_state=f"{obs_leaf}_strong",
                           next_weak_state=("next", f"{obs_leaf}_weak"),
                           next_strong_state=("next", f"{obs_leaf}_strong"), action=action_key,
                           reward=tuple(self.reward_key[1:]), reward_env=tuple(self.reward_env_key[1:]))
        # the window is sized for the smallest candidate share, so for the adaptive schedule's largest p_u
        target = None if cfg.target_shaped_fraction is None else float(cfg.target_shaped_fraction)
        self.controller = ShapedFractionController(target, p_u=ADAPTIVE_P_U_MAX if cfg.adaptive_p_u else float(cfg.p_u))
        self.optimizer = make_adam(self.estimator.parameters(), lr=float(cfg.lr))
        weak, strong = weak if weak is not None else DEFAULT_WEAK, strong if strong is not None else DEFAULT_STRONG
        self._views = [self._make_views(weak, strong, seed, "main"), self._make_views(weak, strong, seed, "labelled")]
        # schedules and counters are buffers, so they are in the checkpoint with the rest of the module
        self.register_buffer("next_relabel", torch.tensor(self.relabel_every))
        self.register_buffer("_estimator_updates", torch.zeros((), dtype=torch.long))
        self.register_buffer("relabel_passes", torch.zeros((), dtype=torch.long))
        self.register_buffer("rewards_outside_z", torch.zeros((), dtype=torch.long))
        # the cadence's own counts (a loop that passes its update count to step() needs only the env-step ones)
        self.register_buffer("backbone_updates", torch.zeros((), dtype=torch.long))
        self.register_buffer("env_steps", torch.zeros((), dtype=torch.long))
        self.register_buffer("estimator_steps_due", torch.zeros((), dtype=torch.long))
        self._outside_values: set[float] = set()
        self._reward_counts: dict[float, int] = {}  # observed rows by reward value (the r0 check)
        self._warned: set[str] = set()  # each mis-wiring warning once
        relabel_seed = None if seed is None else stream_seed(seed, "relabel")
        if cfg.mode == "potential":
            self.relabel = PotentialShaping(self.estimator, gamma=float(cfg.gamma), scale=float(cfg.potential_scale),
                                            reward_key=self.reward_key, shaped_reward_key=self.reward_key,
                                            reward_env_key=self.reward_env_key)
        elif cfg.mode == "sample":
            self.relabel = SSRSRelabel(self.estimator, p_u=float(cfg.p_u), controller=self.controller, seed=relabel_seed,
                                       reward_key=self.reward_key, shaped_reward_key=self.reward_key,
                                       reward_env_key=self.reward_env_key, shaped_flag_key=self.shaped_flag_key)
        else:  # the shaped reward persists beside the env's, which the buffer keeps
            self.relabel = BufferRelabel(self.estimator, p_u=float(cfg.p_u), controller=self.controller, seed=relabel_seed,
                                         reward_key=self.reward_key, shaped_reward_key=(*self.reward_key[:-1], f"{leaf}_shaped"),
                                         shaped_flag_key=self.shaped_flag_key)
        #: the reward the backbone's loss must read: ``("next", reward_key)`` unless ``mode="buffer"``
        self.backbone_reward_key = self.relabel.shaped_reward_key
        self.labelled = dump_filled_rows_only(TensorDictReplayBuffer(
            storage=LazyTensorStorage(int(cfg.labelled_capacity)), batch_size=int(cfg.labelled_batch_size)))

    @property
    def estimator_updates(self) -> int:
        """Estimator steps taken so far (checkpointed)."""
        return int(self._estimator_updates)

    # the knobs the loop reads, from the config (one copy of each)
    mode = property(lambda self: self.config.mode)
    adaptive = property(lambda self: bool(self.config.adaptive_p_u))
    relabel_every = property(lambda self: int(self.config.relabel_every))
    update_every = property(lambda self: int(self.config.update_every))
    update_every_env_steps = property(
        lambda self: None if self.config.update_every_env_steps is None else int(self.config.update_every_env_steps))

    @classmethod
    def from_env(cls, env, base_reward: float, *, obs_key: NestedKey = "observation", action_key: NestedKey | None = None,
                 **kwargs) -> SSRS:
        """An :class:`SSRS` sized from a TorchRL env's specs: ``obs_dim`` from ``env.observation_spec[obs_key]``,
        ``action_dim`` and ``discrete_actions`` from its action spec (one-hot or categorical: discrete), ``reward_key``
        from ``env.reward_key``. ``kwargs`` go to the constructor.

        Examples:
            >>> from torchrl.testing.mocking_classes import ContinuousActionVecMockEnv
            >>> ssrs = SSRS.from_env(ContinuousActionVecMockEnv(), base_reward=0.0)
            >>> ssrs.estimator.net.obs_dim, ssrs.estimator.net.action_dim
            (7, 7)
        """
        from torchrl.data import Categorical, OneHot

        if _nested(obs_key) not in {_nested(k) for k in env.observation_spec.keys(True, True)}:
            raise KeyError(f"SSRS.from_env: the env has no observation {obs_key!r} (argument obs_key); its observations "
                           f"are {sorted(str(k) for k in env.observation_spec.keys(True, True))}. A dict observation "
                           "must first be flattened into one vector (e.g. torchrl's CatTensors).")
        action_key = env.action_key if action_key is None else action_key
        action_spec = env.full_action_spec[action_key]
        discrete = isinstance(action_spec, (OneHot, Categorical))
        action_dim = int(action_spec.space.n) if discrete else int(action_spec.shape[-1])
        obs_dim = int(env.observation_spec[obs_key].shape[-1])
        kwargs.setdefault("reward_key", env.reward_key)
        return cls(obs_dim, action_dim, base_reward, obs_key=obs_key, action_key=action_key, discrete_actions=discrete,
                   **kwargs)

    def _make_views(self, weak, strong, seed: int | None, buffer: str) -> list:
        def view(spec, kind):
            spec = {"name": spec} if isinstance(spec, str) else dict(spec)
            name = spec.pop("name")
            view_seed = None if seed is None else stream_seed(seed, f"views/{buffer}/{kind}")
            return make_view(name, self.obs_key, view=kind, seed=view_seed, **spec)

        return [view(weak, "weak"), view(strong, "strong")]

    # ---- what a loop calls -------------------------------------------------------------------------------------

    def transforms(self, loss=None) -> list:
        """The replay-buffer transforms to append, in order (none in ``mode="buffer"``: call :meth:`after_extend`).
        Pass the backbone's torchrl loss to have its reward key checked (:meth:`check_loss`)."""
        if loss is not None:
            self.check_loss(loss)
        return [] if self.mode == "buffer" else [self.relabel]

    def check_loss(self, loss) -> None:
        """Refuse a torchrl loss that reads another reward than the one SSRS shapes (``loss.set_keys(reward=...)``
        elsewhere, or ``mode="buffer"``'s persisted reward not set): it would train on the env's sparse reward.

        Examples:
            >>> from torchrl.modules import QValueActor
            >>> from torchrl.objectives import DQNLoss
            >>> loss = DQNLoss(QValueActor(nn.Linear(3, 2), in_keys=["observation"], action_space="one-hot"),
            ...                action_space="one-hot")
            >>> ssrs = SSRS(3, 2, base_reward=0.0, mode="buffer")  # the shaped reward persists at reward_shaped
            >>> try:
            ...     ssrs.check_loss(loss)
            ... except ValueError as err:
            ...     print(str(err).split(": ")[1])
            call loss.set_keys(reward='reward_shaped'), or it trains on the unshaped env reward.
            >>> loss.set_keys(reward="reward_shaped"); ssrs.check_loss(loss)
        """
        tensor_keys = getattr(loss, "tensor_keys", None)
        if tensor_keys is None or not hasattr(tensor_keys, "reward"):
            raise TypeError(f"SSRS.check_loss: {type(loss).__name__} has no tensor_keys.reward; pass a torchrl "
                            "LossModule (DDPGLoss, SACLoss, DQNLoss, ...).")
        reads = ("next", *_nested(tensor_keys.reward))
        if reads != tuple(self.backbone_reward_key):
            wanted = self.backbone_reward_key[1:]
            wanted = wanted[0] if len(wanted) == 1 else tuple(wanted)
            raise ValueError(f"the backbone's {type(loss).__name__} reads the reward at {reads}, but SSRS writes the "
                             f"shaped reward to {tuple(self.backbone_reward_key)}: call loss.set_keys(reward={wanted!r}), "
                             "or it trains on the unshaped env reward.")

    def observe(self, data: TensorDictBase) -> None:
        """Call on each collected batch: Z grows from its rewards, its rewarded transitions are kept in the labelled
        store, its env steps count towards ``update_every_env_steps``. In ``mode="buffer"`` it also gives ``data``
        the shaped-reward keys, so call it before ``rb.extend(data)``."""
        require_keys(data, self.source_keys, "SSRS.observe",
                     f"SSRS reads obs_key={self.obs_key!r}, ('next', obs_key), action_key={self.action_key!r} and "
                     f"the reward at {self.reward_key} (reward_key) of each collected transition: pass the collector's "
                     "batch, and build SSRS with the keys your env writes (obs_key=, action_key=, reward_key=)")
        self._check_inputs(data, "SSRS.observe")
        if self.mode == "buffer":
            self.relabel.init_keys(data)
        if getattr(self.relabel, "sampled_batches", 0) >= STEP_CHECK_BATCHES and int(self.backbone_updates) == 0:
            self._warn_once("step", "the replay buffer has shaped %d sampled batches but SSRS.step() was never called: "
                            "the estimator never trains, so nothing is ever shaped. Call ssrs.step(batch) after each "
                            "backbone update, with the batch it trained on.", self.relabel.sampled_batches)
        before = int(self.env_steps)
        self.env_steps += data.numel()
        if self.update_every_env_steps:  # the steps this batch made due; what earlier ones left undone is dropped,
            k = self.update_every_env_steps  # so a warm-up without step() calls does not end in a burst
            self.estimator_steps_due.fill_(int(self.env_steps) // k - before // k)
        reward = data.get(self.reward_key).reshape(-1)
        self._check_base_reward(reward)
        self.reward_set.update(reward)
        outside = self.reward_set.index_of(reward) < 0  # Z was full when this value first came
        if outside.any():
            self._count_outside(reward[outside])
        labelled = ~self.reward_set.is_base(reward) & ~outside
        if labelled.any():
            self.labelled.extend(data.select(*self.source_keys).reshape(-1)[labelled])

    def step(self, batch: TensorDictBase, update: int | None = None) -> dict:
        """Call after each backbone update with the batch it trained on: the shaped share of the batch and, when an
        estimator step is due, that step's losses (``ssrs/loss_*``). ``update``: the loop's own count of backbone
        updates before this one (the trainer's); by default SSRS counts them itself."""
        if update is None:
            update = int(self.backbone_updates)
        self.backbone_updates.fill_(update + 1)
        if int(self.env_steps) == 0 and "observe" not in self._warned:
            env_reward = batch.get(self.reward_env_key, batch.get(self.reward_key, None))
            if env_reward is not None and (~self.reward_set.is_base(env_reward)).any():
                self._warn_once("observe", "SSRS.step() got a batch with rewarded transitions, but SSRS.observe() has "
                                "never been called: Z holds only r0 = %g and the labelled store is empty, so nothing "
                                "trains or is shaped. Call ssrs.observe(data) on every collected batch.",
                                self.reward_set.base_reward)
        metrics = self.shaped_metrics(batch)
        if not self._estimator_step_due(update):
            return metrics
        metrics.update(self.train_estimator(batch, update))
        return metrics

    def _estimator_step_due(self, update: int) -> bool:
        if self.update_every_env_steps:
            if int(self.estimator_steps_due) <= 0:
                return False
            self.estimator_steps_due -= 1
            return True
        return update % self.update_every == 0

    def estimator_batch(self, batch: TensorDictBase) -> TensorDictBase:
        """``batch`` and a draw from the labelled store, each with its weak and strong views: what :class:`SSRSLoss`
        reads. ``batch`` must hold the env reward at ``reward_env_key`` when its reward is shaped."""
        keys = self.source_keys + [self.reward_env_key]  # it exists where a transform shaped the reward
        return torch.cat([self._with_views(batch.select(*keys, strict=False), 0),
                          self._with_views(self._labelled_sample().select(*keys, strict=False), 1)])

    def train_estimator(self, batch: TensorDictBase, update: int | None = None) -> dict:
        """One estimator step now, on ``batch`` plus a draw from the labelled store; ``{}`` while the store is empty
        (no rewarded transition observed yet)."""
        if len(self.labelled) == 0:
            return {}
        require_keys(batch, self.source_keys[:3], "SSRS.train_estimator",
                     f"the estimator reads obs_key={self.obs_key!r}, ('next', obs_key) and action_key={self.action_key!r}: "
                     "pass the batch rb.sample() gave")
        self._check_inputs(batch, "SSRS.step")
        with timeit("estimator_update"):
            est_batch = self.estimator_batch(batch)
            self.estimator.train()
            out = self.loss(est_batch)
            terms = {k: v for k, v in out.items() if k.startswith("loss_")}  # torchrl's rule: L is their sum
            check_finite(terms, "SSRS estimator", self.estimator_updates if update is None else update)
            self.optimizer.zero_grad(set_to_none=True)
            loss = sum(terms.values())
            loss.backward()
            self.optimizer.step()
            self.estimator.eval()  # inference mode between steps: relabelling skips the mode round trip
        self._estimator_updates += 1
        metrics = {f"ssrs/{k}": v.detach() for k, v in out.items()}
        metrics["ssrs/loss"] = loss.detach()
        metrics["ssrs/reward_set_size"] = torch.tensor(float(len(self.reward_set)))
        return metrics

    def after_extend(self, rb, env_steps: int, progress: float) -> dict:
        """Call after ``rb.extend`` where ``mode="buffer"`` (a relabelling pass every ``relabel_every`` env steps) or
        ``adaptive_p_u`` (the schedule reads the buffer); ``progress``: the share of the run done, in [0, 1]."""
        metrics = {}
        if self.adaptive:  # N_r: the labelled rows in the buffer now (not ever: the buffer wraps)
            reward = rb.storage.get(slice(0, len(rb))).get(self.reward_key)
            n_labelled = int((~self.reward_set.is_base(reward) & (self.reward_set.index_of(reward) >= 0)).sum())
            self.relabel.p_u = adaptive_p_u(n_labelled, len(rb), progress)
            metrics["ssrs/p_u"] = self.relabel.p_u
        if self.mode == "buffer" and env_steps >= int(self.next_relabel) and len(self.labelled):
            self.next_relabel.fill_((env_steps // self.relabel_every + 1) * self.relabel_every)  # on schedule, no catch-up burst
            self.relabel_passes += 1
            chosen = self.relabel(rb)
            flags = rb.storage.get(slice(0, len(rb))).get(self.relabel.shaped_flag_key)
            metrics["ssrs/buffer_relabelled"] = float(chosen.numel())
            metrics["ssrs/buffer_shaped_fraction"] = flags.float().mean().item()
        return metrics

    # ---- what it reports ---------------------------------------------------------------------------------------

    def shaped_metrics(self, batch: TensorDictBase) -> dict:
        """How much of a sampled batch is shaped: all rows and the unlabelled ones (what φ* sets); in
        ``mode="potential"``, the mean F, mean |F| and mean Φ(s)."""
        if self.mode == "potential":
            f = batch.get(self.relabel.bonus_key)
            return {"ssrs/potential_bonus": f.mean(), "ssrs/potential_bonus_abs": f.abs().mean(),
                    "ssrs/potential_mean": batch.get(self.relabel.potential_key).mean()}
        require_keys(batch, [self.shaped_flag_key], "SSRS.step",
                     "the flag the relabel transform writes: append ssrs.transforms() to the replay buffer and pass the "
                     "batch rb.sample() gave")
        shaped = batch.get(self.shaped_flag_key)
        env_reward = batch.get(self.reward_env_key if self.mode == "sample" else self.reward_key)
        unlabelled = self.reward_set.is_base(env_reward)
        return {
            "ssrs/shaped_fraction": shaped.float().mean(),
            "ssrs/unlabelled_shaped_fraction": (shaped & unlabelled).sum() / unlabelled.sum().clamp_min(1),
            "ssrs/logit_offset": self.controller.offset.clamp(-1e4, 1e4).clone(),
        }

    def counters(self) -> dict:
        """Running counts, those above 0: estimator steps, buffer relabelling passes, rewards a full Z could not hold."""
        counts = {"ssrs/estimator_updates": self._estimator_updates, "ssrs/relabel_passes": self.relabel_passes,
                  "ssrs/rewards_outside_z": self.rewards_outside_z}
        return {k: float(v) for k, v in counts.items() if v > 0}

    # ---- state -------------------------------------------------------------------------------------------------

    def generators(self) -> list[torch.Generator]:
        """Every random generator SSRS draws from (views of both buffers, then the relabel's), for checkpoints."""
        views = [v.generator for views in self._views for v in views]
        return views + ([self.relabel.generator] if hasattr(self.relabel, "generator") else [])

    def checkpoint_components(self) -> dict:
        """State beside the module's own ``state_dict`` (Z, estimator, controller, counters): its optimiser and the
        labelled store, as :class:`torchrl.checkpoint.Checkpoint` components."""
        return {"shaping_optimizer": self.optimizer, "labelled_store": BufferDump(self.labelled)}

    def _load_from_state_dict(self, state_dict, prefix, *args, **kwargs):
        if prefix + "estimator_updates" in state_dict:  # a checkpoint from before the count became an int property
            state_dict[prefix + "_estimator_updates"] = state_dict.pop(prefix + "estimator_updates")
        # a checkpoint written before the cadence counts existed keeps their fresh values
        for name in ("backbone_updates", "env_steps", "estimator_steps_due"):
            state_dict.setdefault(prefix + name, getattr(self, name).clone())
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    # ---- internals ---------------------------------------------------------------------------------------------

    def _with_views(self, td: TensorDictBase, which: int) -> TensorDictBase:
        """The weak and strong views of ``td``'s states, by the view transforms of buffer ``which``
        (0: the replay buffer, 1: the labelled store)."""
        for view in self._views[which]:
            td = view.forward(td)
        return td

    def _labelled_sample(self) -> TensorDictBase:
        sample = self.labelled.sample()
        if self.mode != "buffer":  # the store holds env rewards only: its reward *is* the env reward
            sample.set(self.reward_env_key, sample.get(self.reward_key))
        return sample

    def _warn_once(self, what: str, message: str, *args) -> None:
        if what not in self._warned:
            self._warned.add(what)
            log.warning(message, *args)

    def _check_inputs(self, td: TensorDictBase, where: str) -> None:
        """What torch would reject deep inside the estimator, as an error that names the argument to change."""
        obs, action = td.get(self.obs_key), td.get(self.action_key)
        dtype = self.reward_set.values.dtype
        if obs.dtype != dtype:
            raise TypeError(f"{where}: the states at {self.obs_key!r} are {obs.dtype}, SSRS's estimator is {dtype}: "
                            f"cast the states (torchrl's DoubleToFloat transform on the env) or the estimator "
                            f"(ssrs.to({obs.dtype})).")
        n = self.estimator.net.action_dim
        index = action.ndim < obs.ndim or (action.shape[-1] == 1 and n != 1)
        if not self.estimator.net.discrete_actions:
            if not (action.is_floating_point() and action.shape[-1] == n and action.ndim == obs.ndim):
                raise ValueError(f"{where}: the actions at {self.action_key!r} are {action.dtype} of shape "
                                 f"{tuple(action.shape)}, but SSRS was built for continuous actions of action_dim={n} "
                                 "features. Discrete actions need discrete_actions=True and action_dim = the number of "
                                 "actions (SSRS.from_env reads both from the env's action spec).")
            return
        if index:
            if action.is_floating_point() and not torch.equal(action, action.round()):
                raise ValueError(f"{where}: discrete_actions=True, but the actions at {self.action_key!r} are floats "
                                 "that are not indices: build SSRS with discrete_actions=False for continuous actions.")
            if action.numel() and not (int(action.min()) >= 0 and int(action.max()) < n):
                raise ValueError(f"{where}: discrete action indices at {self.action_key!r} run from {int(action.min())} "
                                 f"to {int(action.max())}, outside [0, {n}): build SSRS with action_dim = the number of "
                                 "actions (SSRS.from_env reads it from the env's action spec).")
        elif action.shape[-1] == n and not (((action == 0) | (action == 1)).all() and (action.sum(-1) == 1).all()):
            raise ValueError(f"{where}: discrete_actions=True, but the actions at {self.action_key!r} of shape "
                             f"{tuple(action.shape)} are neither indices nor one-hot vectors: build SSRS with "
                             "discrete_actions=False for continuous actions.")

    def _check_base_reward(self, reward: torch.Tensor) -> None:
        """Count the observed rows by reward value; once there are enough, warn if r0 is not the common one."""
        before = sum(self._reward_counts.values())
        if before >= R0_CHECK_ROWS:
            return
        values, counts = torch.unique(reward, return_counts=True)
        for v, c in zip(values.tolist(), counts.tolist()):
            self._reward_counts[v] = self._reward_counts.get(v, 0) + c
        if before + reward.numel() >= R0_CHECK_ROWS and self._r0_is_rare():
            self._warn_base_reward()

    def _base_count(self) -> int:
        r0, atol = self.reward_set.base_reward, self.reward_set.atol
        return sum(c for v, c in self._reward_counts.items() if abs(v - r0) <= atol)

    def _r0_is_rare(self) -> bool:
        total = sum(self._reward_counts.values())
        return total > 0 and self._base_count() < total / 2

    def _warn_base_reward(self) -> None:
        total, base = sum(self._reward_counts.values()), self._base_count()
        common, count = max(self._reward_counts.items(), key=lambda kv: kv[1])
        self._warn_once("base_reward", "SSRS base_reward=%g (r0, the 'nothing happened' reward) is the reward of %d of "
                        "the %d transitions observed; %g is the most common (%d): SSRS shapes sparse rewards, where r0 is "
                        "the common value and the rest are rare. Build SSRS with base_reward=%g.",
                        self.reward_set.base_reward, base, total, common, count, common)

    def _count_outside(self, rewards: torch.Tensor) -> None:
        """Rewards that a full Z cannot hold: kept out of the labelled store, the loss and relabelling
        (the backbone still gets them), counted, and reported once with the N_z that would hold them."""
        self.rewards_outside_z += rewards.numel()
        new = {round(float(r), 6) for r in rewards.unique()} - self._outside_values
        self._outside_values |= new
        if new and self._r0_is_rare():
            self._warn_base_reward()
        elif new and "outside" not in self._warned:
            self._warned.add("outside")
            log.warning(
                "the reward set Z is full (N_z=%d: %s) and reward %s is not in it: such transitions are not "
                "used to train the estimator or relabelled (the backbone still gets their reward; ssrs/rewards_outside_z "
                "counts them). Set n_z (shaping.n_z) to %d or more to include the values seen so far.",
                self.reward_set.capacity, self.reward_set.values[self.reward_set.mask].tolist(), sorted(new),
                self.reward_set.capacity + len(self._outside_values),
            )
