"""The SSRS plug-in: reward set, estimator, its loss and optimiser, the labelled store, the relabel
transform and the φ* controller, driven by the training loop through the :class:`Shaping` interface."""
from __future__ import annotations

import logging

import torch
from tensordict import TensorDictBase
from torchrl._utils import timeit
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.envs.transforms import Transform

from ssrs_torchrl.augment import make_view
from ssrs_torchrl.control import ShapedFractionController
from ssrs_torchrl.diagnostics import landing_metrics, oracle_reward, rank_correlation, steps_to_next_reward
from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.errors import check_finite
from ssrs_torchrl.estimator import RewardEstimator, RewardSet
from ssrs_torchrl.objectives import SSRSLoss
from ssrs_torchrl.optim import make_adam
from ssrs_torchrl.probe import probe_rank_corrs
from ssrs_torchrl.relabel import ADAPTIVE_P_U_MAX, BufferRelabel, SSRSRelabel, adaptive_p_u
from ssrs_torchrl.seeding import stream_seed
from ssrs_torchrl.shaping.base import Shaping, ShapingContext, dump_filled_rows_only

log = logging.getLogger(__name__)

#: what the estimator reads of a transition (its views are made from these): all the labelled store keeps
SOURCE_KEYS = [STATE_KEY, "action", ("next", STATE_KEY), ("next", "reward")]


class SSRSShaping(Shaping):
    """SSRS: reward set, estimator, its loss and optimiser, the labelled store and the buffer transforms.

    * ``transforms()`` — the relabel (sample mode): appended to the replay buffer, it runs at every
      ``sample()``, so each sampled batch carries the shaped reward.
    * ``observe(data)`` — Z grows from the collected rewards; labelled transitions also go to a small
      labelled store (the estimator's keys only, at most the replay buffer's capacity), because a
      sampled batch often holds none.
    * ``update(batch, step)`` — every ``update_every`` backbone steps, one estimator step on the
      sampled batch plus a draw from the labelled store. The weak and strong views are made here, on
      exactly those rows and only at those steps (each part with its own view transforms, as if they
      had run in its buffer). The estimator reads the env reward, never the shaped one.
    * ``after_extend(rb, env_steps, progress)`` — in ``mode=buffer`` (Algorithm 1 literally), every
      ``relabel_every`` env steps a p_u fraction of the stored unlabelled transitions gets a persisted
      shaped reward (:class:`BufferRelabel`) and the backbone reads that key; with ``adaptive_p_u`` the
      authors' p_u schedule replaces the constant.
    * ``evaluate(rollout)`` — estimator accuracy on evaluation transitions, which it never trained on.
    """

    name = "ssrs"

    def __init__(self, cfg, ctx: ShapingContext):
        super().__init__()
        augment_cfg, info, base_reward, seed, buffer_size = ctx.augment, ctx.info, ctx.base_reward, ctx.seed, ctx.buffer_size
        self.reward_set = RewardSet(int(cfg.n_z), base_reward)
        self.estimator = RewardEstimator(
            info.obs_dim, info.action_dim, self.reward_set, obs_key=STATE_KEY,
            discrete_actions=info.discrete_actions, hidden=list(cfg.hidden), dropout=float(cfg.dropout), c=float(cfg.c),
            threshold=float(cfg.threshold), network=ctx.network,  # λ is held here, read by the loss and the relabel
        )
        self.loss = SSRSLoss(
            self.estimator, beta=float(cfg.beta),
            base_supervision=cfg.base_supervision, monotonicity=bool(cfg.monotonicity),
            strong_mask=bool(cfg.strong_mask), labelled_confidence_mask=bool(cfg.labelled_confidence_mask),
            base_weight=float(cfg.base_weight),
        )
        target = cfg.target_shaped_fraction
        # the window is sized for the smallest candidate share, so for the adaptive schedule's largest p_u
        self.controller = ShapedFractionController(None if target is None else float(target),
                                                   p_u=ADAPTIVE_P_U_MAX if cfg.adaptive_p_u else float(cfg.p_u))
        self.optimizer = make_adam(self.estimator.parameters(), lr=float(cfg.lr))
        self.update_every = int(cfg.update_every)
        self._views = [self._make_views(augment_cfg, seed, "main"), self._make_views(augment_cfg, seed, "labelled")]
        self.mode = cfg.mode
        self.adaptive = bool(cfg.adaptive_p_u)
        self.relabel_every = int(cfg.relabel_every)
        # schedules and counters are buffers, so they are in the checkpoint with the rest of the module
        self.register_buffer("next_relabel", torch.tensor(self.relabel_every))
        self.register_buffer("estimator_updates", torch.zeros((), dtype=torch.long))
        self.register_buffer("relabel_passes", torch.zeros((), dtype=torch.long))
        self.register_buffer("rewards_outside_z", torch.zeros((), dtype=torch.long))
        self._outside_values: set[float] = set()
        self._warned_outside = False
        relabel_cls = SSRSRelabel if self.mode == "sample" else BufferRelabel
        self.relabel = relabel_cls(self.estimator, p_u=float(cfg.p_u), controller=self.controller,
                                   seed=stream_seed(seed, "relabel"))
        self.backbone_reward_key = self.relabel.shaped_reward_key
        # never larger than the replay buffer it draws from (it only ever holds rewarded transitions)
        capacity = int(cfg.labelled_capacity) if buffer_size is None else min(int(cfg.labelled_capacity), int(buffer_size))
        self.labelled = dump_filled_rows_only(
            TensorDictReplayBuffer(storage=LazyTensorStorage(capacity), batch_size=int(cfg.labelled_batch_size)))

    @staticmethod
    def _make_views(augment_cfg, seed: int, buffer: str) -> list[Transform]:
        def view(spec, kind):
            kwargs = {k: v for k, v in spec.items() if k != "name"}
            return make_view(spec.name, STATE_KEY, view=kind, seed=stream_seed(seed, f"views/{buffer}/{kind}"), **kwargs)

        return [view(augment_cfg.weak, "weak"), view(augment_cfg.strong, "strong")]

    def transforms(self) -> list[Transform]:
        return [self.relabel] if self.mode == "sample" else []

    def sample_chunk(self, step: int, remaining: int) -> int:
        """The batches up to and including the next estimator step's (at ``step % update_every == 0``):
        the relabel of one big sample then uses the estimator that each of them would have met. With a φ*
        target the controller moves at every decode, so one batch at a time."""
        if self.mode != "sample":
            return remaining  # buffer mode: nothing runs at sample time
        if self.controller.target is not None:
            return 1
        return min(remaining, (-step) % self.update_every + 1)

    def _with_views(self, td: TensorDictBase, which: int) -> TensorDictBase:
        """The weak and strong views of ``td``'s states, by the view transforms of buffer ``which``
        (0: the replay buffer, 1: the labelled store)."""
        for view in self._views[which]:
            td = view.forward(td)
        return td

    def checkpoint_components(self) -> dict:
        """State beside the module's own (Z, estimator): its optimiser and the labelled store."""
        from ssrs_torchrl.checkpointing import BufferDump

        return {"shaping_optimizer": self.optimizer, "labelled_store": BufferDump(self.labelled)}

    def generators(self) -> list[torch.Generator]:
        """Every random generator of the plug-in (views of both buffers, relabelling), for checkpoints."""
        return [v.generator for views in self._views for v in views] + [self.relabel.generator]

    def counters(self) -> dict:
        counts = {"ssrs/estimator_updates": self.estimator_updates, "ssrs/relabel_passes": self.relabel_passes,
                  "ssrs/rewards_outside_z": self.rewards_outside_z}
        return {k: float(v) for k, v in counts.items() if v > 0}

    def observe(self, data: TensorDictBase) -> None:
        if self.mode == "buffer":
            self.relabel.init_keys(data)
        reward = data.get(("next", "reward")).reshape(-1)
        self.reward_set.update(reward)
        outside = self.reward_set.index_of(reward) < 0  # Z was full when this value first came
        if outside.any():
            self._count_outside(reward[outside])
        labelled = ~self.reward_set.is_base(reward) & ~outside
        if labelled.any():
            self.labelled.extend(data.select(*SOURCE_KEYS).reshape(-1)[labelled])

    def _count_outside(self, rewards: torch.Tensor) -> None:
        """Rewards that a full Z cannot hold: kept out of the labelled store, the loss and relabelling
        (the backbone still gets them), counted, and reported once with the N_z that would hold them."""
        self.rewards_outside_z += rewards.numel()
        new = {round(float(r), 6) for r in rewards.unique()} - self._outside_values
        self._outside_values |= new
        if new and not self._warned_outside:
            self._warned_outside = True
            log.warning(
                "the reward set Z is full (N_z=%d: %s) and reward %s is not in it: such transitions are not "
                "used to train the estimator or relabelled (the backbone still gets their reward; ssrs/rewards_outside_z "
                "counts them). Set shaping.n_z to %d or more to include the values seen so far.", self.reward_set.capacity,
                self.reward_set.values[self.reward_set.mask].tolist(), sorted(new),
                self.reward_set.capacity + len(self._outside_values),
            )

    def after_extend(self, rb, env_steps: int, progress: float) -> dict:
        metrics = {}
        if self.adaptive:  # N_r: the labelled rows in the buffer now (not ever: the buffer wraps)
            reward = rb.storage.get(slice(0, len(rb))).get(("next", "reward"))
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

    def _shaped_metrics(self, batch: TensorDictBase) -> dict:
        """How much of the sampled batch is shaped: all rows, and the unlabelled ones (what φ* sets)."""
        shaped = batch.get(("next", "shaped"))
        env_reward = batch.get(("next", "reward_env") if self.mode == "sample" else ("next", "reward"))
        unlabelled = self.reward_set.is_base(env_reward)
        return {
            "ssrs/shaped_fraction": shaped.float().mean(),
            "ssrs/unlabelled_shaped_fraction": (shaped & unlabelled).sum() / unlabelled.sum().clamp_min(1),
            "ssrs/logit_offset": self.controller.offset.clamp(-1e4, 1e4).clone(),
        }

    def update(self, batch: TensorDictBase, step: int) -> dict:
        metrics = self._shaped_metrics(batch)
        if step % self.update_every or len(self.labelled) == 0:
            return metrics
        keys = SOURCE_KEYS + [("next", "reward_env")]  # reward_env exists in sample mode only
        with timeit("estimator_update"):
            est_batch = torch.cat([self._with_views(batch.select(*keys, strict=False), 0),
                                   self._with_views(self._labelled_sample().select(*keys, strict=False), 1)])
            self.estimator.train()
            out = self.loss(est_batch)
            terms = {k: v for k, v in out.items() if k.startswith("loss_")}  # torchrl's rule: L is their sum
            check_finite(terms, "SSRS estimator", step)
            self.optimizer.zero_grad(set_to_none=True)
            loss = sum(terms.values())
            loss.backward()
            self.optimizer.step()
            self.estimator.eval()  # inference mode between steps: relabelling skips the mode round trip
        self.estimator_updates += 1
        metrics.update({f"ssrs/{k}": v.detach() for k, v in out.items()})
        metrics["ssrs/loss"] = loss.detach()
        metrics["ssrs/reward_set_size"] = torch.tensor(float(len(self.reward_set)))
        return metrics

    def _labelled_sample(self) -> TensorDictBase:
        sample = self.labelled.sample()
        if self.mode == "sample":  # the store holds env rewards only: its reward *is* the env reward
            sample.set(("next", "reward_env"), sample.get(("next", "reward")))
        return sample

    scores_probe = True

    @torch.no_grad()
    def evaluate_probe(self, probe: TensorDictBase) -> dict:
        """ρ of P(rewarded) = 1 − q_0 with the dense twin's reward and with the maze's shortest path, on the
        task's probe set (every arm scores the same transitions: :mod:`ssrs_torchrl.probe`)."""
        if len(self.reward_set) < 2:
            return {}
        est = self.estimator
        log_q = est.infer_log_q(probe.get(est.obs_key), probe.get(est.action_key), probe.get(est.next_obs_key))
        return probe_rank_corrs(-log_q[..., 0].exp(), probe, "ssrs")

    @torch.no_grad()
    def evaluate(self, rollout: TensorDictBase) -> dict:
        """α(q, λ) (at the controller's current offset) on held-out evaluation transitions: recall on
        labelled ones, specificity on unlabelled ones, their mean, and where the would-be shaped rewards
        land relative to the next env reward (:mod:`ssrs_torchrl.diagnostics`), and on goal tasks the rank
        correlation of P(rewarded) = 1 − q_0 with the dense twin's reward (``ssrs/oracle_rank_corr``)."""
        rollout = rollout.reshape(-1)
        reward = rollout.get(("next", "reward")).reshape(-1)
        est = self.estimator
        log_q = est.infer_log_q(rollout.get(est.obs_key), rollout.get(est.action_key), rollout.get(est.next_obs_key))
        decoded = self.controller.decode(log_q, self.reward_set, est.threshold, update=False).reshape(-1)
        correct = (decoded - reward).abs() <= self.reward_set.atol
        unlabelled = self.reward_set.is_base(reward)
        labelled = ~unlabelled & (self.reward_set.index_of(reward) >= 0)
        metrics = {"ssrs/heldout_specificity": correct[unlabelled].float().mean()}
        distance = steps_to_next_reward(~unlabelled, rollout.get(("next", "episode_end"), rollout.get(("next", "done"))))
        shaped = ~self.reward_set.is_base(decoded)
        metrics.update({f"ssrs/{k}": v for k, v in landing_metrics(shaped, unlabelled, distance).items()})
        oracle = oracle_reward(rollout)
        if oracle is not None and len(self.reward_set) > 1:  # does P(rewarded) rank transitions as the dense twin does?
            metrics["ssrs/oracle_rank_corr"] = rank_correlation(-log_q[..., 0].exp().reshape(-1), oracle)
        if labelled.any():
            metrics["ssrs/heldout_recall"] = correct[labelled].float().mean()
            metrics["ssrs/heldout_balanced_accuracy"] = (metrics["ssrs/heldout_recall"] + metrics["ssrs/heldout_specificity"]) / 2
        return metrics
