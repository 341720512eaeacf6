"""The SSRS plug-in of the trainer: the :class:`~ssrs_torchrl.ssrs.SSRS` component (Z, estimator, loss and
optimiser, labelled store, views, relabel transform, φ* controller, cadence) built from the ``shaping/`` and
``augment/`` configs and driven through the :class:`Shaping` interface, plus the held-out diagnostics the trainer
logs at each evaluation. A user's own loop uses the same component directly (``docs/own_loop.md``)."""
from __future__ import annotations

import torch
from omegaconf import OmegaConf
from tensordict import TensorDictBase

from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.ssrs.component import SSRS
from ssrs_torchrl.ssrs.config import SSRSConfig
from ssrs_torchrl.ssrs.diagnostics import landing_metrics, oracle_reward, rank_correlation, steps_to_next_reward
from ssrs_torchrl.train.probe import probe_rank_corrs
from ssrs_torchrl.train.shaping.base import Shaping, ShapingContext

#: what the estimator reads of a transition (its views are made from these): all the labelled store keeps


def ssrs_arguments(cfg, ctx: ShapingContext, **overrides) -> dict:
    """The :class:`SSRS` arguments a ``shaping/`` config section and the run's context give: every
    :class:`SSRSConfig` field the section holds, read by name (``overrides`` on top), and the run's keys, views,
    network and seed."""
    # never larger than the replay buffer it draws from (it only ever holds rewarded transitions)
    capacity = int(cfg.labelled_capacity) if ctx.buffer_size is None else min(int(cfg.labelled_capacity), int(ctx.buffer_size))
    views = {}
    for kind in ("weak", "strong"):
        spec = ctx.augment[kind]
        views[kind] = OmegaConf.to_container(spec, resolve=True) if OmegaConf.is_config(spec) else dict(spec)
    return dict(obs_key=STATE_KEY, discrete_actions=ctx.info.discrete_actions,
                config=SSRSConfig.from_section(cfg, labelled_capacity=capacity, **overrides),
                weak=views["weak"], strong=views["strong"], network=ctx.network, seed=ctx.seed)


class SSRSShaping(SSRS, Shaping):
    """``shaping=ssrs``: the :class:`SSRS` component as the trainer's plug-in.

    * ``transforms()`` — the relabel (sample mode), appended to the replay buffer.
    * ``observe(data)`` — Z grows, rewarded transitions go to the labelled store.
    * ``update(batch, step)`` — :meth:`SSRS.step` with the trainer's update count: one estimator step every
      ``update_every`` backbone updates (or every ``update_every_env_steps`` env steps).
    * ``after_extend(rb, env_steps, progress)`` — ``mode=buffer`` passes and the ``adaptive_p_u`` schedule.
    * ``evaluate(rollout)``, ``evaluate_probe(probe)`` — the estimator on held-out transitions.

    Its module attributes (``reward_set``, ``estimator``, ``loss``, ``controller``, the counters) are the
    component's, so checkpoints keep the names they had before the component existed.
    """

    name = "ssrs"

    def __init__(self, cfg, ctx: ShapingContext, **overrides):
        SSRS.__init__(self, ctx.info.obs_dim, ctx.info.action_dim, ctx.base_reward, **ssrs_arguments(cfg, ctx, **overrides))

    def update(self, batch: TensorDictBase, step: int) -> dict:
        return self.step(batch, update=step)

    def sample_chunk(self, step: int, remaining: int) -> int:
        """The batches up to and including the next estimator step's (at ``step % update_every == 0``):
        the relabel of one big sample then uses the estimator that each of them would have met. With a φ*
        target the controller moves at every decode, so one batch at a time; with the env-step cadence, one
        at a time while an estimator step is due."""
        if self.mode == "buffer":
            return remaining  # buffer mode: nothing runs at sample time
        if self.controller.target is not None:
            return 1
        if self.update_every_env_steps:
            return 1 if int(self.estimator_steps_due) > 0 else remaining
        return min(remaining, (-step) % self.update_every + 1)

    scores_probe = True

    @torch.no_grad()
    def evaluate_probe(self, probe: TensorDictBase) -> dict:
        """ρ of P(rewarded) = 1 − q_0 with the dense twin's reward and with the maze's shortest path, on the
        task's probe set (every arm scores the same transitions: :mod:`ssrs_torchrl.train.probe`)."""
        if len(self.reward_set) < 2:
            return {}
        est = self.estimator
        log_q = est.infer_log_q(probe.get(est.obs_key), probe.get(est.action_key), probe.get(est.next_obs_key))
        return probe_rank_corrs(-log_q[..., 0].exp(), probe, "ssrs")

    @torch.no_grad()
    def evaluate(self, rollout: TensorDictBase) -> dict:
        """α(q, λ) (at the controller's current offset) on held-out evaluation transitions: recall on
        labelled ones, specificity on unlabelled ones, their mean, and where the would-be shaped rewards
        land relative to the next env reward (:mod:`ssrs_torchrl.ssrs.diagnostics`), and on goal tasks the rank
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
