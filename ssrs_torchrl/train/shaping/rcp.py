"""RCP (Kumar, Peng and Levine 2019): reward-conditioned policies trained by weighted maximum likelihood.

The policy π(a | s, c) is conditioned on a target c: the return-to-go (``variant=R``, RCP-R) or the
advantage R_t − V(s_t) with a learned value function (``variant=A``, RCP-A). Episodes enter the replay
buffer when they end, with their discounted return-to-go (:class:`EpisodeAssembler`), so every stored
transition carries its own target. The loss is −mean(w · log π(a_t | s_t, c_t)) with exponential weights
w = min(exp((c_t − b) / β), w_max), b the batch-mean return-to-go for RCP-R and 0 for RCP-A. At
collection the target is drawn *above* the recent returns (advantages): c = μ + u·σ, u ~ U[0, 1], once
per episode; for RCP-R it then decreases by the reward collected so far. Evaluation conditions on μ + σ.
"""
from __future__ import annotations

from collections import deque

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import (
    InteractionType,
    NormalParamExtractor,
    TensorDictModule,
    TensorDictModuleBase,
    TensorDictSequential,
)
from torch import nn
from torchrl.modules import OneHotCategorical, ProbabilisticActor, TanhNormal
from torchrl.objectives import LossModule
from torchrl.objectives.value.functional import reward2go

from ssrs_torchrl.algos.base import Backbone
from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory
from ssrs_torchrl.optim import make_adam

TARGET_KEY = "rcp_target"
RTG_KEY = "rcp_return_to_go"
VARIANTS = ("R", "A")


class EpisodeAssembler:
    """Holds collected transitions until their episode ends, then releases the whole episode with its
    discounted return-to-go under ``rcp_return_to_go`` (vectorised: torchrl's ``reward2go``)."""

    def __init__(self, gamma: float):
        self.gamma = float(gamma)
        self._partial: TensorDictBase | None = None
        self.returns: deque = deque(maxlen=50)  # undiscounted returns of the latest episodes

    def __call__(self, data: TensorDictBase) -> TensorDictBase | None:
        data = data.reshape(-1) if self._partial is None else torch.cat([self._partial, data.reshape(-1)])
        done = data["next", "done"].reshape(-1)
        if not done.any():
            self._partial = data
            return None
        last = int(done.nonzero()[-1]) + 1
        complete, rest = data[:last], data[last:]
        self._partial = rest if len(rest) else None
        reward, done_c = complete["next", "reward"], complete["next", "done"]
        complete.set(RTG_KEY, reward2go(reward, done_c, self.gamma, time_dim=-2))
        self.returns.extend(complete["next", "episode_reward"][done_c.squeeze(-1)].reshape(-1).tolist())
        return complete

    def stats(self) -> tuple[float, float]:
        if not self.returns:
            return 0.0, 1.0
        r = torch.tensor(list(self.returns))
        return float(r.mean()), float(r.std(correction=0)) if len(r) > 1 else 1.0


class TargetConditioner(TensorDictModuleBase):
    """Writes the collection-time target c into the tensordict before the policy reads it.

    A new target μ + u·σ is drawn when an episode starts (``step_count == 0``); for RCP-R the target
    then falls by the reward collected so far (``episode_reward``). With ``deterministic`` (evaluation)
    u = 1.
    """

    in_keys = ["step_count", "episode_reward"]
    out_keys = [TARGET_KEY]

    def __init__(self, variant: str, scale: float):
        super().__init__()
        self.variant, self.scale = variant, float(scale)
        self.register_buffer("mu", torch.zeros(()))
        self.register_buffer("sigma", torch.ones(()))
        self.register_buffer("start_target", torch.zeros(()))
        self.deterministic = False

    def set_stats(self, mu: float, sigma: float) -> None:
        self.mu.fill_(mu)
        self.sigma.fill_(max(sigma, 1e-3))

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        step = td.get("step_count", torch.zeros(td.batch_size + (1,), dtype=torch.long))
        if bool((step == 0).any()):
            u = 1.0 if self.deterministic else float(torch.rand(()))  # global RNG: seeded and checkpointed
            self.start_target.fill_(float(self.mu + u * self.sigma))
        target = self.start_target.expand(td.batch_size + (1,)).clone()
        if self.variant == "R":
            target = target - td.get("episode_reward", torch.zeros_like(target))
        td.set(TARGET_KEY, target / self.scale)
        return td


class _Concat(nn.Module):
    def forward(self, state: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        return torch.cat([state, target], -1)


def _policy_input() -> TensorDictModule:
    """The conditioned policy's input: [state, c]."""
    return TensorDictModule(_Concat(), in_keys=[STATE_KEY, TARGET_KEY], out_keys=["policy_in"])


class RCPLoss(LossModule):
    """Weighted maximum likelihood of stored actions given state and target (plus V regression for RCP-A)."""

    def __init__(self, actor: ProbabilisticActor, value: nn.Module | None, *, variant: str, beta: float,
                 max_weight: float, scale: float):
        super().__init__()
        self.actor, self.value = actor, value
        self.variant, self.beta, self.max_weight, self.scale = variant, float(beta), float(max_weight), float(scale)
        self.register_buffer("target_mean", torch.zeros(()))  # of the last batch's targets (RCP-A collection)
        self.register_buffer("target_std", torch.ones(()))

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass

    def targets_and_weights(self, td: TensorDictBase) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
        """(conditioning target c, weight w, value prediction or None), all ``[B, 1]``, from return-to-go."""
        rtg = td.get(RTG_KEY)
        if self.variant == "R":
            target, baseline, v = rtg, rtg.mean(), None
        else:
            v = self.value(td.get(STATE_KEY))
            target, baseline = rtg - v.detach(), 0.0
        weight = torch.exp((target - baseline) / self.beta).clamp(max=self.max_weight)
        return target, weight, v

    def forward(self, td: TensorDictBase) -> TensorDict:
        target, weight, v = self.targets_and_weights(td)
        self.target_mean.fill_(float(target.mean()))
        self.target_std.fill_(float(target.std(correction=0)) if target.numel() > 1 else 1.0)
        td = td.clone(False)
        td.set(TARGET_KEY, target / self.scale)
        dist = self.actor.get_dist(td)
        action = td.get("action")
        if isinstance(dist, TanhNormal):
            action = action.clamp(-1 + 1e-5, 1 - 1e-5)  # random warm-up actions may sit on the bounds
        log_prob = dist.log_prob(action).reshape(weight.shape)
        out = {"loss_actor": -(weight.detach() * log_prob).mean(), "weight_mean": weight.mean().detach()}
        if v is not None:
            out["loss_value"] = (v - td.get(RTG_KEY)).pow(2).mean()
        return TensorDict(out, [])


def make_rcp(env, cfg, *, network: NetworkFactory = DEFAULT_NETWORK) -> Backbone:
    """RCP-R / RCP-A for discrete (categorical) or continuous (tanh-Gaussian) actions."""
    if cfg.variant not in VARIANTS:
        raise ValueError(f"algo.variant={cfg.variant!r}; choose R (return-conditioned) or A (advantage-conditioned).")
    action_spec = env.action_spec_unbatched
    obs_dim = env.observation_spec[STATE_KEY].shape[-1]
    hidden = list(cfg.hidden_sizes)
    discrete = hasattr(action_spec, "space") and hasattr(action_spec.space, "n")
    if discrete:
        net = network(in_features=obs_dim + 1, out_features=action_spec.space.n, num_cells=hidden)
        actor = ProbabilisticActor(
            TensorDictSequential(_policy_input(), TensorDictModule(net, in_keys=["policy_in"], out_keys=["logits"])),
            in_keys=["logits"], spec=action_spec, distribution_class=OneHotCategorical,
            default_interaction_type=InteractionType.RANDOM,
        )
    else:
        net = nn.Sequential(
            network(in_features=obs_dim + 1, out_features=2 * action_spec.shape[-1], num_cells=hidden),
            NormalParamExtractor(scale_mapping="biased_softplus_1.0", scale_lb=1e-3),
        )
        actor = ProbabilisticActor(
            TensorDictSequential(_policy_input(), TensorDictModule(net, in_keys=["policy_in"], out_keys=["loc", "scale"])),
            in_keys=["loc", "scale"], spec=action_spec, distribution_class=TanhNormal,
            distribution_kwargs={"low": action_spec.space.low, "high": action_spec.space.high},
            default_interaction_type=InteractionType.RANDOM,
        )
    value = network(in_features=obs_dim, out_features=1, num_cells=hidden) if cfg.variant == "A" else None
    conditioner = TargetConditioner(cfg.variant, float(cfg.target_scale))
    loss = RCPLoss(actor, value, variant=cfg.variant, beta=float(cfg.beta), max_weight=float(cfg.max_weight),
                   scale=float(cfg.target_scale))
    policy = TensorDictSequential(conditioner, actor)
    return Backbone(
        loss=loss,
        explore_policy=policy,
        eval_policy=_EvalPolicy(policy, conditioner),
        optimizer=make_adam(loss.parameters(), lr=float(cfg.lr)),
        max_grad_norm=float(cfg.max_grad_norm),
        prepare=RCPData(EpisodeAssembler(float(cfg.gamma)), conditioner, loss),
    )


class RCPData:
    """What RCP does to collected data: whole episodes with return-to-go go to the buffer, and the
    collection target follows the recent returns (RCP-R) or the recent advantages (RCP-A)."""

    def __init__(self, assembler: EpisodeAssembler, conditioner: TargetConditioner, loss: RCPLoss):
        self.assembler, self.conditioner, self.loss = assembler, conditioner, loss

    def __call__(self, data: TensorDictBase) -> TensorDictBase | None:
        episodes = self.assembler(data)
        if self.conditioner.variant == "R":
            self.conditioner.set_stats(*self.assembler.stats())
        else:
            self.conditioner.set_stats(float(self.loss.target_mean), float(self.loss.target_std))
        return episodes


class _EvalPolicy(TensorDictModuleBase):
    """The policy with the target fixed at μ + σ (u = 1)."""

    in_keys, out_keys = [STATE_KEY], ["action"]

    def __init__(self, policy, conditioner: TargetConditioner):
        super().__init__()
        self.policy, self.conditioner = policy, conditioner

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        self.conditioner.deterministic = True
        try:
            return self.policy(td)
        finally:
            self.conditioner.deterministic = False
