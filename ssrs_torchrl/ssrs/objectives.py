"""SSRSLoss: the semi-supervised objective of the reward estimator, L = L_QV + β·L_s + (1 − β)·L_r."""
from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import NestedKey, TensorDict, TensorDictBase
from torchrl.objectives import LossModule

from ssrs_torchrl.errors import require_keys
from ssrs_torchrl.ssrs.config import BASE_SUPERVISION
from ssrs_torchrl.ssrs.estimator import RewardEstimator


class SSRSLoss(LossModule):
    """The SSRS estimator loss on a batch of labelled and unlabelled transitions.

    * **L_r** (supervised) — cross-entropy between q and the class of the env reward in Z, on the weak
      view. With ``base_supervision="balanced"`` (default) unlabelled rows are supervised as the base
      class r0 too, each class present in the batch weighing equally (positive-unlabelled learning:
      without it the estimator learns that every state is rewarded). ``"uniform"`` weighs every row
      alike; ``"none"`` is the literal paper (labelled rows only) and collapses.
    * **L_s** (consistency, FixMatch) — on unlabelled rows, the stop-gradient argmax of the weak view's
      q is the target of the strong view's log q, masked to rows with ``max q_weak ≥ λ`` (and
      ``max q_strong ≥ λ`` with ``strong_mask=True``, as the paper writes); averaged over all
      unlabelled rows.
    * **L_QV** (monotonicity) — ``δ = (E_{R_Q(s,a)}[z] − E_{R_V(s)}[z]) / spread(Z)``;
      ``mean(min(δ, 0)²)``. Dividing by the spread of Z (max |z − r0|) makes the term unit-free: in raw
      Atari reward units it would dominate L. ``monotonicity=False`` is the paper's SSRS-NST ablation.

    λ (the confidence of the consistency mask) is the estimator's own :attr:`RewardEstimator.threshold`,
    the one relabelling decodes with, so the two can never disagree.

    The env reward is read from ``("next", reward_env)`` when present (the relabel transform writes the
    shaped reward under ``("next", "reward")``), so the estimator never learns from its own labels.

    Args:
        estimator (RewardEstimator): the estimator to train.

    Keyword Args:
        beta (float): β in [0, 1]. Defaults to ``0.5``.
        base_supervision (str): ``"balanced"``, ``"uniform"`` or ``"none"``. Defaults to ``"balanced"``.
        monotonicity (bool): include L_QV. Defaults to ``True``.
        strong_mask (bool): also require ``max q_strong ≥ λ`` in L_s. Defaults to ``False``.
        labelled_confidence_mask (bool): the paper's indicator ``max q ≥ λ`` on L_r. Defaults to ``False``.
        base_weight (float): the weight of unlabelled rows in L_r relative to ``base_supervision``, in
            [0, 1]: 1 keeps it, 0 drops them (the literal paper), values between dial how many
            unlabelled transitions look rewarded to the estimator, so how many get shaped. Defaults to ``1``.

    Returns a TensorDict, following torchrl's convention that the loss to minimise is the sum of every
    ``loss_*`` entry: ``loss_r`` = (1 − β)·L_r, ``loss_s`` = β·L_s, ``loss_qv`` = L_QV (weighted, so
    ``sum(loss_*)`` = L); and, not to be summed, the unweighted ``term_r`` = L_r and ``term_s`` = L_s
    and the diagnostics ``mask_rate``, ``accuracy`` (labelled rows), ``decoded_sq_error`` (the paper's
    ``(r − α(q, λ))²`` on labelled rows) and ``n_labelled``.

    Attributes:
        tensor_keys: ``weak_state``, ``strong_state`` (the views of s), ``next_weak_state``,
            ``next_strong_state`` (of s', read under ``"next"`` when given as leaves), ``action``, and
            the leaf names ``reward`` (default ``"reward"``) and ``reward_env`` (``"reward_env"``), both
            read under ``"next"``. Change them with :meth:`set_keys`.

    Examples:
        >>> from ssrs_torchrl.ssrs.estimator import RewardSet
        >>> est = RewardEstimator(3, 2, RewardSet(2, base_reward=0.0))
        >>> est.reward_set.update(torch.tensor([1.0]))
        1
        >>> loss_fn = SSRSLoss(est)
        >>> s, s2 = torch.randn(4, 3), torch.randn(4, 3)
        >>> td = TensorDict({"state_weak": s, "state_strong": 2 * s, "action": torch.randn(4, 2),
        ...     ("next", "state_weak"): s2, ("next", "state_strong"): 2 * s2,
        ...     ("next", "reward"): torch.tensor([[1.0], [0.0], [0.0], [0.0]])}, [4])
        >>> out = loss_fn(td)
        >>> sum(v for k, v in out.items() if k.startswith("loss_")).backward()
    """

    @dataclass
    class _AcceptedKeys:
        """The entries the loss reads (see the class docstring)."""

        weak_state: NestedKey = "state_weak"
        strong_state: NestedKey = "state_strong"
        next_weak_state: NestedKey = ("next", "state_weak")
        next_strong_state: NestedKey = ("next", "state_strong")
        action: NestedKey = "action"
        reward: NestedKey = "reward"
        reward_env: NestedKey = "reward_env"

    default_keys = _AcceptedKeys
    out_keys = ["loss_r", "loss_s", "loss_qv", "term_r", "term_s", "mask_rate", "accuracy", "decoded_sq_error",
                "n_labelled"]

    def __init__(
        self,
        estimator: RewardEstimator,
        *,
        beta: float = 0.5,
        base_supervision: str = "balanced",
        monotonicity: bool = True,
        strong_mask: bool = False,
        labelled_confidence_mask: bool = False,
        base_weight: float = 1.0,
    ):
        super().__init__()
        if not 0.0 <= base_weight <= 1.0:
            raise ValueError(f"SSRSLoss base_weight={base_weight} must lie in [0, 1].")
        self.base_weight = float(base_weight)
        if not 0.0 <= beta <= 1.0:
            raise ValueError(f"SSRSLoss beta={beta} must lie in [0, 1].")
        if base_supervision not in BASE_SUPERVISION:
            raise ValueError(f"SSRSLoss base_supervision={base_supervision!r}; choose one of {BASE_SUPERVISION}.")
        self.estimator = estimator
        self.beta = float(beta)
        self.base_supervision = base_supervision
        self.monotonicity, self.strong_mask = monotonicity, strong_mask
        self.labelled_confidence_mask = labelled_confidence_mask

    @property
    def in_keys(self) -> list:
        """The entries the loss reads (``repr`` lists them, as torchrl's losses do)."""
        k = self.tensor_keys
        return [k.weak_state, k.strong_state, k.next_weak_state, k.next_strong_state, k.action, ("next", k.reward),
                ("next", k.reward_env)]

    @property
    def threshold(self) -> float:
        """λ, read from the estimator."""
        return self.estimator.threshold

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass

    def _env_reward(self, td: TensorDictBase) -> torch.Tensor:
        env_key = ("next", self.tensor_keys.reward_env)
        return td.get(env_key if env_key in td.keys(True) else ("next", self.tensor_keys.reward)).reshape(-1)

    def _supervised(self, log_q: torch.Tensor, target: torch.Tensor, labelled: torch.Tensor,
                    known: torch.Tensor) -> torch.Tensor:
        ce = -log_q.gather(-1, target.unsqueeze(-1)).squeeze(-1)
        if self.labelled_confidence_mask:
            ce = ce * ((log_q.max(-1).values.exp() >= self.threshold) | ~labelled)
        if self.base_supervision == "none":
            weight = labelled.float()
        elif self.base_supervision == "uniform":
            weight = known.float()
        else:  # each class present in the batch weighs the same
            counts = torch.bincount(target[known], minlength=log_q.shape[-1]).float()
            weight = known / counts[target].clamp_min(1)
        if self.base_weight != 1.0:  # the dial: unlabelled rows count base_weight times as much
            weight = torch.where(labelled, weight, self.base_weight * weight)
        return (weight * ce).sum() / weight.sum().clamp_min(1e-12)

    def _check_inputs(self, td: TensorDictBase) -> None:
        keys = self.tensor_keys
        views = {keys.weak_state: ("weak", "state", "weak_state"), keys.strong_state: ("strong", "state", "strong_state"),
                 keys.next_weak_state: ("weak", "next state", "next_weak_state"),
                 keys.next_strong_state: ("strong", "next state", "next_strong_state")}
        for key, (view, what, name) in views.items():
            maker = "GaussianNoise" if view == "weak" else "EntropyAugmentation"
            require_keys(td, [key], "SSRSLoss",
                         f"the {view} view of the {what}: a view transform of ssrs_torchrl.ssrs.augment writes it "
                         f"(e.g. {maker}), "
                         f"or SSRS.estimator_batch(batch) makes both views; loss.set_keys({name}=...) renames it")
        require_keys(td, [keys.action], "SSRSLoss", "the action; loss.set_keys(action=...) renames it")
        reward = ("next", keys.reward)
        if td.get(("next", keys.reward_env), None) is None:
            require_keys(td, [reward], "SSRSLoss", "the env reward, read at ('next', 'reward_env') where a relabel "
                         "transform shaped ('next', 'reward'); loss.set_keys(reward=..., reward_env=...) renames them")

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        self._check_inputs(tensordict)
        keys = self.tensor_keys
        z = self.estimator.reward_set
        net = self.estimator.net
        tensordict = tensordict.reshape(-1)  # any batch shape: every row is one transition
        reward = self._env_reward(tensordict)
        target = z.index_of(reward)
        # a reward a full Z cannot hold has no class: such rows take no part in any term
        known = target >= 0
        target = target.clamp_min(0)
        unlabelled = z.is_base(reward)
        labelled = ~unlabelled & known
        action = tensordict.get(keys.action)

        # one pass per head over both views (weak and strong rows stacked): half the kernel launches
        s_w, s_s = tensordict.get(keys.weak_state), tensordict.get(keys.strong_state)
        log_rq_w, log_rq_s = net.log_rq(torch.cat([s_w, s_s]), torch.cat([action, action])).chunk(2)
        log_rv_w, log_rv_next_w, log_rv_next_s = net.log_rv(
            torch.cat([s_w, tensordict.get(keys.next_weak_state), tensordict.get(keys.next_strong_state)])
        ).chunk(3)
        log_q_w = net.combine(log_rq_w, log_rv_next_w)
        loss_r = self._supervised(log_q_w, target, labelled, known)

        # FixMatch consistency on unlabelled rows: stop-gradient weak pseudo-label, strong prediction
        strong_log_q = net.combine(log_rq_s, log_rv_next_s)
        conf_w, pseudo = log_q_w.detach().max(-1)
        mask = (conf_w.exp() >= self.threshold) & unlabelled
        if self.strong_mask:
            mask &= strong_log_q.detach().max(-1).values.exp() >= self.threshold
        n_unl = unlabelled.sum().clamp_min(1)
        loss_s = -(strong_log_q.gather(-1, pseudo.unsqueeze(-1)).squeeze(-1) * mask).sum() / n_unl

        if self.monotonicity:
            # δ in units of Z's spread: the paper's δ is in reward units, so with Atari's raw rewards
            # (20, 200, ...) L_QV outweighs the other terms by 10^2-10^4 and drives R_V to r0 everywhere
            delta = (z.expectation(log_rq_w.exp()) - z.expectation(log_rv_w.exp())) / z.spread()
            loss_qv = (delta.clamp_max(0).pow(2) * known).sum() / known.sum().clamp_min(1)
        else:
            loss_qv = torch.zeros((), device=reward.device)

        with torch.no_grad():
            probs = log_q_w.exp()
            n_lab = labelled.sum()
            denom = n_lab.clamp_min(1)
            accuracy = ((probs.argmax(-1) == target) & labelled).sum() / denom
            sq_err = (((reward - z.decode(probs, self.threshold)) ** 2) * labelled).sum() / denom
            mask_rate = mask.sum() / n_unl
        return TensorDict(
            {
                "loss_r": (1 - self.beta) * loss_r, "loss_s": self.beta * loss_s, "loss_qv": loss_qv,
                "term_r": loss_r.detach(), "term_s": loss_s.detach(),
                "mask_rate": mask_rate.float(), "accuracy": accuracy.float(),
                "decoded_sq_error": sq_err.float(), "n_labelled": n_lab.float(),
            },
            [],
        )
