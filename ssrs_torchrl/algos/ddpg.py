"""DDPG (continuous actions): deterministic tanh actor, Gaussian exploration, soft target updates."""
from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.modules import AdditiveGaussianModule, TanhModule, ValueOperator
from torchrl.objectives import DDPGLoss, ValueEstimators
from torchrl.objectives.utils import distance_loss
from torchrl.objectives.value import TD0Estimator

from ssrs_torchrl.algos.base import Backbone, ForeachSoftUpdate, LeanLoss, bound_copy
from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory
from ssrs_torchrl.optim import make_adam


def make_ddpg(env, cfg, *, network: NetworkFactory = DEFAULT_NETWORK) -> Backbone:
    action_spec = env.action_spec_unbatched
    hidden = list(cfg.hidden_sizes)
    actor = TensorDictSequential(
        TensorDictModule(
            network(out_features=action_spec.shape[-1], num_cells=hidden),
            in_keys=[STATE_KEY], out_keys=["param"],
        ),
        TanhModule(in_keys=["param"], out_keys=["action"], spec=action_spec),
    )
    critic = ValueOperator(
        network(out_features=1, num_cells=hidden), in_keys=[STATE_KEY, "action"]
    )
    with torch.no_grad():  # materialise lazy layers
        td = env.fake_tensordict()
        critic(actor(td))
    noise = AdditiveGaussianModule(
        spec=action_spec, sigma_init=1.0, sigma_end=1.0, mean=0.0, std=float(cfg.exploration_noise)
    )
    loss = LeanDDPGLoss(actor, critic, loss_function=cfg.loss_function, delay_actor=True, delay_value=True)
    loss.make_value_estimator(ValueEstimators.TD0, gamma=float(cfg.gamma))
    optimizer = make_adam(
        [
            {"params": loss.actor_network_params.flatten_keys().values(), "lr": float(cfg.lr_actor)},
            {"params": loss.value_network_params.flatten_keys().values(), "lr": float(cfg.lr_critic)},
        ]
    )
    return Backbone(
        loss=loss,
        explore_policy=TensorDictSequential(actor, noise),
        collect_policy=TensorDictModule(GaussianExplorer(actor, noise, action_spec), in_keys=[STATE_KEY],
                                        out_keys=["action"]),
        eval_policy=actor,
        optimizer=optimizer,
        target_updater=ForeachSoftUpdate(loss, tau=float(cfg.tau)),
        exploration_module=noise,
        derived_keys=("param",),  # the pre-tanh actor output
    )


class LeanDDPGLoss(LeanLoss, DDPGLoss):
    """torchrl's :class:`~torchrl.objectives.DDPGLoss`, the same terms and gradients, with its networks run as
    plain modules on the batch's tensors.

    ``DDPGLoss`` swaps each parameter set (live, detached, target) into its network with ``to_module``
    and runs the TensorDict wrappers around every call: ~1 ms of a ~6 ms update on FetchReach
    (``benchmarks/perf.py``). Here the detached critic and both target networks are copies of the
    networks bound once to the loss's own parameter tensors (:func:`~ssrs_torchrl.algos.base.bound_copy`;
    the state dict stays ``DDPGLoss``'s). The TD(0) target is the loss's own value estimator, given the
    next value.

    The lean path needs what :func:`make_ddpg` builds: an actor ``TensorDictModule(net, [state] → [p])``
    followed by a ``TanhModule(p → action)``, a critic reading ``[state, action]``, a TD(0) estimator and
    no n-step ``steps_to_next_obs``; for anything else it runs ``DDPGLoss.forward``.

    Examples:
        >>> from torchrl.modules import MLP
        >>> from torchrl.data import Bounded
        >>> spec = Bounded(-1.0, 1.0, shape=(2,))
        >>> actor = TensorDictSequential(TensorDictModule(MLP(out_features=2, num_cells=[8]), ["state"], ["p"]),
        ...                              TanhModule(in_keys=["p"], out_keys=["action"], spec=spec))
        >>> critic = ValueOperator(MLP(out_features=1, num_cells=[8]), in_keys=["state", "action"])
        >>> td = TensorDict({"state": torch.randn(4, 3), "action": torch.rand(4, 2),
        ...                  "next": {"state": torch.randn(4, 3), "reward": torch.randn(4, 1),
        ...                           "done": torch.zeros(4, 1, dtype=torch.bool),
        ...                           "terminated": torch.zeros(4, 1, dtype=torch.bool)}}, [4])
        >>> _ = critic(actor(td.clone()))  # materialise the lazy layers
        >>> loss = LeanDDPGLoss(actor, critic, delay_actor=True, delay_value=True)
        >>> loss.make_value_estimator(ValueEstimators.TD0, gamma=0.98)
        >>> out = loss(td)
        >>> out["loss_actor"].shape, out["target_value"].shape
        (torch.Size([]), torch.Size([4]))
    """

    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        parts = self._lean_parts()
        if (parts is None or type(self.value_estimator) is not TD0Estimator
                or tensordict.get("steps_to_next_obs", None) is not None):
            return super().forward(tensordict)
        state_key, net, tanh, critic, frozen_critic, target_net, target_critic = parts
        weights = self._maybe_get_priority_weight(tensordict)
        state, action = tensordict.get(state_key), tensordict.get("action")
        nxt = tensordict.get("next")
        with torch.no_grad():
            next_state = nxt.get(state_key)
            next_value = target_critic(next_state, _squash(tanh, target_net(next_state)))
            target = self.value_estimator.value_estimate(tensordict, next_value=next_value).squeeze(-1)
        pred = critic(state, action).squeeze(-1)
        loss_value = self._reduce_loss(distance_loss(pred, target, loss_function=self.loss_function),
                                       tensordict=tensordict, weights=weights)
        td_error = (pred - target).pow(2).detach()
        tensordict.set(self.tensor_keys.priority, td_error, inplace=True)
        # the actor's term moves the actor only: the critic it goes through holds detached parameters
        q = frozen_critic(state, _squash(tanh, net(state))).squeeze(-1)
        loss_actor = self._reduce_loss(-q, tensordict=tensordict, weights=weights)
        pred = pred.detach()  # DDPGLoss's metadata, as it reports it
        return TensorDict({"loss_actor": loss_actor, "loss_value": loss_value, "td_error": td_error,
                           "pred_value": pred, "target_value": target, "target_value_max": target.max(),
                           "pred_value_max": pred.max()}, batch_size=[])

    def _bind(self):
        actor, critic = self.actor_network, self.value_network
        steps = getattr(actor, "module", ())
        if not (isinstance(actor, TensorDictSequential) and len(steps) == 2
                and type(steps[0]) is TensorDictModule and isinstance(steps[1], TanhModule)
                and len(steps[0].in_keys) == 1 and list(steps[0].out_keys) == list(steps[1].in_keys)
                and list(steps[1].out_keys) == ["action"] and type(critic) in (TensorDictModule, ValueOperator)
                and list(critic.in_keys) == [steps[0].in_keys[0], "action"]):
            return None

        target_actor = bound_copy(actor, self.target_actor_network_params)
        return (steps[0].in_keys[0], steps[0].module, steps[1], critic.module,
                bound_copy(critic, self.value_network_params.detach()).module, target_actor.module[0].module,
                bound_copy(critic, self.target_value_network_params).module)


class GaussianExplorer(torch.nn.Module):
    """DDPG's exploration policy as one module: the actor's action plus the ``AdditiveGaussianModule``'s noise,
    clamped onto the action box. The same draws as ``TensorDictSequential(actor, noise)`` in ``RANDOM`` mode
    (one ``torch.normal`` on the module's own mean, std and annealed sigma, then ``Bounded.project``'s clamp),
    without its TensorDict passes and spec checks on every env step: 0.31 ms per PointMaze step against 0.46 ms
    (as the collector calls it, wrapped in a ``TensorDictModule``; the module itself 0.22 ms).

    Examples:
        >>> from torchrl.data import Bounded
        >>> from torchrl.modules import MLP
        >>> spec = Bounded(-1.0, 1.0, shape=(2,))
        >>> actor = TensorDictSequential(TensorDictModule(MLP(in_features=3, out_features=2, num_cells=[8]),
        ...     ["state"], ["p"]), TanhModule(in_keys=["p"], out_keys=["action"], spec=spec))
        >>> noise = AdditiveGaussianModule(spec=spec, std=0.5)
        >>> GaussianExplorer(actor, noise, spec)(torch.randn(4, 3)).abs().max() <= 1
        tensor(True)
    """

    def __init__(self, actor: TensorDictSequential, noise: AdditiveGaussianModule, spec):
        super().__init__()
        self.net, self.tanh = actor.module[0].module, actor.module[1]
        self.noise = noise  # its sigma anneals with the env steps (Backbone.step_exploration)
        self.register_buffer("low", spec.space.low.clone())
        self.register_buffer("high", spec.space.high.clone())

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.perturb(_squash(self.tanh, self.net(state)))

    def perturb(self, action: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        """The exploration noise on the actor's ``action`` (one draw of ``generator``, by default torch's global
        one), clamped onto the box: a population adds each member's noise, drawn from the member's own stream, to
        actions computed for all members at once."""
        noise = torch.normal(mean=self.noise.mean.expand(action.shape), std=self.noise.std.expand(action.shape),
                             generator=generator)
        return torch.clamp(action + noise * self.noise.sigma, self.low.expand_as(action), self.high.expand_as(action))


def _squash(tanh: TanhModule, x: torch.Tensor) -> torch.Tensor:
    """``TanhModule``'s map of a pre-activation onto the action box."""
    x = x.tanh()
    if tanh.clamp:
        eps = torch.finfo(x.dtype).resolution
        x = x.clamp(-1 + eps, 1 - eps)
    if tanh.non_trivial:
        key = tanh.out_keys[0]
        low, high = getattr(tanh, f"{key}_low"), getattr(tanh, f"{key}_high")
        x = low + (high - low) * (x + 1) / 2
    return x
