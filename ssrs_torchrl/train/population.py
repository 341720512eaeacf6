"""A population: K seeds of one configuration trained side by side in one process (``seeds=[0,1,2,3]``).

Each member is a whole run (:class:`~ssrs_torchrl.train.loop.Session`) in its own directory ``<out>/seed<k>/``, in
the format of a single run at that seed: its config says ``seed: k``, its checkpoints, metrics and
``summary.json`` are a single run's (the summary also names the population), so ``resume=``, ``evaluate``,
``status --collect`` and the analysis read a member as a run. What the members share is the per-call cost
around a tiny env and a small MLP, paid once per step for all of them instead of once per seed:

- one policy call per env step for all members (DDPG: the stacked actors under ``torch.vmap``), each member's
  exploration noise drawn from its own stream;
- one backbone update for all members (DDPG: :class:`StackedDDPG`, the K losses under ``torch.vmap`` and one
  fused Adam step over the stacked parameters); the shaping plug-ins (SSRS's estimator, Z, labelled store,
  dial), the replay buffers and the evaluations stay per member, in a loop.

Every random draw a member makes comes from its own copy of torch's global generator (a
:class:`~ssrs_torchrl.seeding.PrivateRNG` seeded as a single run seeds the global one), in the order a single run
makes it, and its env is seeded as a single run's: a member plays the start states, evaluation episodes and
noise of the single run at its seed and starts from its weights. A population of one, and any population with
``population.vmap=false``, runs each member's own policy and update: it reproduces the single runs to the last
digit. The vmapped arithmetic differs from the per-member one in the last bits (batched matmuls sum in another
order); ``tests/test_population.py`` measures how far that goes over the first updates.

A population is resumed as a whole (``resume=<out>``, or a sweep job's auto-resume): every member goes back to
the newest env step all of them have a checkpoint at, so they go on in lockstep.
"""
from __future__ import annotations

import contextlib
import logging
from collections import defaultdict
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDictBase
from torch.func import functional_call
from torchrl._utils import timeit
from torchrl.envs import ExplorationType, set_exploration_type
from torchrl.objectives.utils import distance_loss
from torchrl.objectives.value import TD0Estimator

from ssrs_torchrl.envs import make_population_env
from ssrs_torchrl.errors import check_finite
from ssrs_torchrl.seeding import PrivateRNG
from ssrs_torchrl.train import rundir
from ssrs_torchrl.train.checkpointing import retire_later_checkpoints
from ssrs_torchrl.train.config import POPULATION_CONFIG
from ssrs_torchrl.train.stopping import StopRequested

log = logging.getLogger(__name__)


def member_dir(out_dir: str | Path, seed: int) -> Path:
    """Where member ``seed`` of the population in ``out_dir`` writes its run."""
    return Path(out_dir) / f"seed{int(seed)}"


def member_config(cfg: DictConfig, seed: int, run_dir: Path) -> DictConfig:
    """The config of the single run at ``seed`` that a member is: the population's, with ``seed: k``, no ``seeds``,
    and ``resume`` set where the member's directory already holds a run."""
    member = OmegaConf.create(OmegaConf.to_container(cfg, resolve=True))
    member.seed = int(seed)
    member.seeds = None
    member.resume = str(run_dir) if (run_dir / "config.yaml").is_file() else None
    return member


class Member:
    """One seed of a population: its :class:`~ssrs_torchrl.train.loop.Session` and its own stream of torch's global
    generator, entered around everything the member does (``with member:``)."""

    def __init__(self, cfg: DictConfig, run_dir: Path, history: dict | None):
        from ssrs_torchrl.train.loop import Session

        self.seed, self.run_dir = int(cfg.seed), run_dir
        self.rng = PrivateRNG(0)  # make_run seeds it as a single run seeds the global generator; a resume restores it
        with self.rng:
            self.session = Session(cfg, run_dir, history, progress=False)
        self.session.label = f"seed {self.seed}: "
        self._trajectories = 0  # as a collector numbers them: from 0 in each session

    def next_trajectory(self) -> int:
        """The ``("collector", "traj_ids")`` of this member's next trajectory."""
        self._trajectories += 1
        return self._trajectories - 1

    def __enter__(self):
        self.rng.__enter__()
        return self

    def __exit__(self, *exc):
        self.rng.__exit__(*exc)

    @property
    def state(self):
        return self.session.state


def _in_stream(member: Member, batches):
    """``batches`` (a generator that samples the replay buffer) drawn in the member's own stream."""
    while True:
        with member:
            try:
                batch = next(batches)
            except StopIteration:
                return
        yield batch


class LockstepCollector:
    """``frames_per_batch`` env steps of every member, collected as torchrl's :class:`~torchrl.collectors.Collector`
    collects them for a single run (uniform random actions while a member is within ``init_random_frames``, then its
    policy; ``step_and_maybe_reset``; ``("collector", "traj_ids")``), on one batched env of the members' own gym envs
    (:func:`~ssrs_torchrl.envs.make_population_env`): one torchrl env step per step for all members, and one policy
    call where ``policy`` is given (a :class:`StackedPolicy`); otherwise each member's own policy on its row.
    Returns each member's ``[frames_per_batch]`` transitions."""

    def __init__(self, members: list[Member], env, frames_per_batch: int, policy=None):
        self.members, self.env, self.frames_per_batch, self.policy = members, env, int(frames_per_batch), policy
        self.carrier: TensorDictBase | None = None

    def _start(self) -> None:
        """As torchrl's collector starts a session (a resumed run restarts its env too): a reset, and one call of
        each member's policy on it, whose output it discards (it reads the policy's output keys) but whose
        random draws it makes."""
        self.carrier = self.env.reset()
        self.carrier.set(("collector", "traj_ids"), torch.tensor([m.next_trajectory() for m in self.members]))
        for i, m in enumerate(self.members):
            if m.state.env_steps < m.session.total:  # (no collector is built for a finished run)
                with m:
                    m.session.backbone.collect_policy(self.carrier[i].copy())

    def _actions(self, randomly: list[bool]) -> torch.Tensor:
        members, carrier = self.members, self.carrier
        batched = self.policy is not None and not any(randomly)
        if batched:
            mean = self.policy(carrier.get(self.policy.in_key))
        if batched:  # each member's noise straight from its stream's generator: no swap of the global one
            return torch.stack([self.policy.perturb(i, mean[i]) for i in range(len(members))])
        actions = []
        for i, m in enumerate(members):
            with m:
                if randomly[i]:
                    actions.append(m.session.env.full_action_spec.rand().get("action"))
                else:
                    actions.append(m.session.backbone.collect_policy(carrier[i]).get("action"))
        return torch.stack(actions)

    @torch.no_grad()
    def collect(self) -> list[TensorDictBase]:
        if self.carrier is None:
            self._start()
        randomly = [m.state.env_steps < m.session.init_random for m in self.members]
        steps = []
        with set_exploration_type(ExplorationType.RANDOM):
            for _ in range(self.frames_per_batch):
                self.carrier.set("action", self._actions(randomly))
                out, nxt = self.env.step_and_maybe_reset(self.carrier)
                steps.append(out)
                traj_ids = out.get(("collector", "traj_ids")).clone()
                ended = out.get(("next", "done")).reshape(len(self.members))
                if ended.any():  # the members whose episode ended start a new trajectory, numbered as theirs
                    for i in ended.nonzero().flatten().tolist():
                        traj_ids[i] = self.members[i].next_trajectory()
                nxt.set(("collector", "traj_ids"), traj_ids)
                self.carrier = nxt
        data = torch.stack(steps, dim=1)
        data = data.exclude(*[k for k in data.keys() if isinstance(k, str) and k.startswith("_")])
        return [data[i] for i in range(len(self.members))]


class StackedPolicy:
    """The members' DDPG collect policies as one vmapped actor call; each member's noise from its own stream."""

    def __init__(self, stack: StackedDDPG, members: list[Member]):
        self.stack, self.in_key = stack, stack.state_key
        self.explorers = [m.session.backbone.collect_policy.module for m in members]
        self.members = members

    def __call__(self, states: torch.Tensor) -> torch.Tensor:
        return self.stack.act(states)

    def perturb(self, i: int, action: torch.Tensor) -> torch.Tensor:
        """Member ``i``'s exploration noise on its action, drawn from its stream (outside its ``with`` block, the
        stream's state is its generator's: the same draws as the global generator would give a single run)."""
        return self.explorers[i].perturb(action, generator=self.members[i].rng.generator)


class StackedDDPG:
    """K DDPG learners as one: their actors, critics, target networks and Adam states stacked along a leading
    member dimension, the K losses of :class:`~ssrs_torchrl.algos.ddpg.LeanDDPGLoss` computed under ``torch.vmap``
    (``torch.func.functional_call`` on member 0's modules), one backward pass and one fused Adam step over the
    stacks, one ``lerp`` for the targets. Adam and the soft update act element by element, so they are those of K
    separate learners; the batched matmuls add up in another order than K small ones, so the losses differ from
    the members' own in the last bits.

    The stack is what trains; the members' own tensors (what their evaluation, checkpoints and ``summary.json``
    read) are brought up to date by :meth:`push`, and :meth:`pull` loads them into the stack (after a resume).
    ``tests/test_population.py`` checks the stack against K separate updates on the same batches.
    """

    @staticmethod
    def supports(backbones) -> bool:
        """Whether every backbone is the lean DDPG this stack computes (else the population loops over them)."""
        from ssrs_torchrl.algos.base import ForeachSoftUpdate
        from ssrs_torchrl.algos.ddpg import GaussianExplorer, LeanDDPGLoss

        for b in backbones:
            loss = b.loss
            if not (type(loss) is LeanDDPGLoss and loss._lean_parts() is not None
                    and type(loss.value_estimator) is TD0Estimator and not loss.value_estimator.average_rewards
                    and type(b.target_updater) is ForeachSoftUpdate and b.max_grad_norm is None
                    and b.reward_bounds is None and isinstance(getattr(b.collect_policy, "module", None), GaussianExplorer)
                    and len(b.optimizer.param_groups) == 2):
                return False
        return True

    def __init__(self, backbones):
        self.backbones = backbones
        parts = [b.loss._lean_parts() for b in backbones]
        self.state_key, net, self.tanh, critic = parts[0][:4]
        self.actor_net, self.critic_net = net, critic  # templates for functional_call (their own tensors unused)
        first = backbones[0].loss
        self.reward_key = ("next", first.value_estimator.tensor_keys.reward)
        self.terminated_key = ("next", first.value_estimator.tensor_keys.terminated)
        self.gamma = first.value_estimator.gamma.item()
        self.loss_function = first.loss_function
        self.tau = 1 - backbones[0].target_updater.eps
        # the members' tensors, by name: live actor and critic (the optimiser's), target actor and critic
        self.member_tensors = [
            {"actor": dict(p[1].named_parameters()), "critic": dict(p[3].named_parameters()),
             "target_actor": dict(p[5].named_parameters()), "target_critic": dict(p[6].named_parameters())}
            for p in parts]
        stacked = lambda group, name: torch.stack([t[group][name].detach() for t in self.member_tensors])  # noqa: E731
        names = {g: list(self.member_tensors[0][g]) for g in self.member_tensors[0]}
        self.params = {g: {n: torch.nn.Parameter(stacked(g, n)) for n in names[g]} for g in ("actor", "critic")}
        self.targets = {g: {n: stacked(g, n) for n in names[g]} for g in ("target_actor", "target_critic")}
        groups = backbones[0].optimizer.param_groups
        self.optimizer = torch.optim.Adam(
            [{**{k: v for k, v in g.items() if k != "params"}, "params": list(self.params[name].values())}
             for g, name in zip(groups, ("actor", "critic"))])
        # which member optimiser entry each stacked parameter is (the optimiser holds the loss's leaves, in order)
        self._lerp = ([*self.targets["target_actor"].values(), *self.targets["target_critic"].values()],
                      [*self.params["actor"].values(), *self.params["critic"].values()])
        self._loss = torch.vmap(self._member_losses)
        self.pull()

    # --- moving state between the stack and the members ---------------------------------------------------
    def _pairs(self):
        """(stacked tensor, [member tensors]) for every parameter and target leaf."""
        for group, leaves in (*self.params.items(), *self.targets.items()):
            for name, stacked in leaves.items():
                yield stacked, [t[group][name] for t in self.member_tensors]

    @torch.no_grad()
    def pull(self) -> None:
        """The members' weights, targets and Adam state into the stack (at the start, and after a resume)."""
        for stacked, tensors in self._pairs():
            stacked.copy_(torch.stack([t.detach() for t in tensors]))
        self.optimizer.state.clear()
        for group, stacked_params in zip(("actor", "critic"), (self.params["actor"], self.params["critic"])):
            for name, stacked in stacked_params.items():
                states = [b.optimizer.state.get(t[group][name]) for b, t in zip(self.backbones, self.member_tensors)]
                if all(s for s in states):
                    steps = {float(s["step"]) for s in states}
                    if len(steps) != 1:
                        raise RuntimeError(f"population members are at different Adam steps {sorted(steps)}")
                    self.optimizer.state[stacked] = {
                        "step": states[0]["step"].clone(),
                        "exp_avg": torch.stack([s["exp_avg"] for s in states]),
                        "exp_avg_sq": torch.stack([s["exp_avg_sq"] for s in states])}

    @torch.no_grad()
    def push(self) -> None:
        """The stack's weights, targets and Adam state into the members' own tensors (before each member evaluates
        or saves): each member is then exactly the learner the stack trained for it."""
        for stacked, tensors in self._pairs():
            for k, t in enumerate(tensors):
                t.data.copy_(stacked[k])
        for group in ("actor", "critic"):
            for name, stacked in self.params[group].items():
                state = self.optimizer.state.get(stacked)
                if not state:
                    continue
                for k, (b, t) in enumerate(zip(self.backbones, self.member_tensors)):
                    b.optimizer.state[t[group][name]] = {"step": state["step"].clone(),
                                                         "exp_avg": state["exp_avg"][k].clone(),
                                                         "exp_avg_sq": state["exp_avg_sq"][k].clone()}

    # --- the computation --------------------------------------------------------------------------------
    def _squash(self, x: torch.Tensor) -> torch.Tensor:
        from ssrs_torchrl.algos.ddpg import _squash

        return _squash(self.tanh, x)

    def _member_losses(self, actor, critic, target_actor, target_critic, state, action, reward, next_state,
                       terminated):
        """One member's DDPG terms (what ``LeanDDPGLoss.forward`` computes), written for ``torch.vmap``."""
        with torch.no_grad():
            next_action = self._squash(functional_call(self.actor_net, target_actor, (next_state,)))
            next_value = functional_call(self.critic_net, target_critic, (next_state, next_action))
            target = (reward + self.gamma * (~terminated).int() * next_value).squeeze(-1)
        pred = functional_call(self.critic_net, critic, (state, action)).squeeze(-1)
        loss_value = distance_loss(pred, target, loss_function=self.loss_function).mean()
        frozen = {k: v.detach() for k, v in critic.items()}  # the actor's term moves the actor only
        q = functional_call(self.critic_net, frozen, (state, self._squash(functional_call(self.actor_net, actor, (state,)))))
        return -q.squeeze(-1).mean(), loss_value, pred.detach().mean()

    @torch.no_grad()
    def act(self, states: torch.Tensor) -> torch.Tensor:
        """Every member's deterministic action for its state (``states``: ``[K, ...]``), before exploration noise."""
        run = torch.vmap(lambda p, s: self._squash(functional_call(self.actor_net, p, (s,))))
        return run(self.params["actor"], states)

    def update(self, batches: list[TensorDictBase]) -> list[dict]:
        """One DDPG update of every member on its batch; each member's metrics, as ``Backbone.update`` returns them."""
        get = lambda key: torch.stack([b.get(key) for b in batches])  # noqa: E731
        loss_actor, loss_value, q_mean = self._loss(
            self.params["actor"], self.params["critic"], self.targets["target_actor"], self.targets["target_critic"],
            get(self.state_key), get("action"), get(self.reward_key), get(("next", self.state_key)),
            get(self.terminated_key))
        if not (torch.isfinite(loss_actor).all() and torch.isfinite(loss_value).all()):
            for k, b in enumerate(self.backbones):  # the member whose term went bad, named as its own update names it
                check_finite({"loss_actor": loss_actor[k], "loss_value": loss_value[k]}, "backbone", b.updates)
        self.optimizer.zero_grad(set_to_none=True)
        (loss_actor.sum() + loss_value.sum()).backward()
        grads = [p.grad for group in self.params.values() for p in group.values()]
        if not all(torch.isfinite(g).all() for g in grads):
            raise FloatingPointError("backbone: a gradient is not finite; the weights were not updated. Lower the "
                                     "learning rate or check the rewards fed to the loss.")
        self.optimizer.step()
        torch._foreach_lerp_(self._lerp[0], [p.data for p in self._lerp[1]], self.tau)
        for b in self.backbones:
            b.updates += 1
        values = torch.stack([loss_actor.detach(), loss_value.detach(), q_mean]).tolist()
        return [{"train/loss_actor": a, "train/loss_value": v, "train/q_mean": q} for a, v, q in zip(*values)]


def _rewind(members: list[Member], make) -> list[Member]:
    """Members resumed at different env steps (a kill between two members' saves) go back to the newest step all
    of them hold a checkpoint at, so that they continue in lockstep."""
    while len({m.state.env_steps for m in members}) > 1:
        common = min(m.state.env_steps for m in members)
        log.warning("population: members resumed at env steps %s; going back to %d, the newest step all of them "
                    "have", sorted({m.state.env_steps for m in members}), common)
        for i, m in enumerate(members):
            if m.state.env_steps > common:
                retire_later_checkpoints(m.session.rotation, common)
                for env in (m.session.env, m.session.eval_env):
                    env.close()
                members[i] = make(i)
    return members


def train_population(cfg: DictConfig, out_dir: str | Path, *, history: dict | None = None) -> list[dict]:
    """Train (or continue) the population ``cfg.seeds`` in ``out_dir``: one member run per seed in
    ``out_dir/seed<k>/``; returns the members' summaries."""
    from ssrs_torchrl.train.config import validate_config

    validate_config(cfg)
    out_dir = Path(out_dir)
    seeds = [int(s) for s in cfg.seeds]
    with contextlib.ExitStack() as held:
        held.enter_context(rundir.hold(out_dir))
        dirs = [held.enter_context(rundir.hold(member_dir(out_dir, s))) for s in seeds]
        _save_population_config(cfg, out_dir)
        return _train(cfg, out_dir, seeds, dirs, history)


def _save_population_config(cfg: DictConfig, out_dir: Path) -> None:
    rundir.write_atomic(out_dir / POPULATION_CONFIG, OmegaConf.to_yaml(cfg, resolve=True))  # its draft: O_NOFOLLOW


def _train(cfg: DictConfig, out_dir: Path, seeds: list[int], dirs: list[Path], history: dict | None) -> list[dict]:
    def make(i: int) -> Member:
        member_cfg = member_config(cfg, seeds[i], dirs[i])
        entry = None if history is None else {**history, "population": str(out_dir),
                                             "session": "resume" if member_cfg.resume else "start"}
        return Member(member_cfg, dirs[i], entry)

    members = [make(i) for i in range(len(seeds))]
    if all(m.session.finished is not None for m in members):
        return [m.session.finished for m in members]
    if any(m.session.finished is not None for m in members):
        raise RuntimeError(f"{out_dir}: some members finished and others did not; resume the others one by one "
                           "with resume=<member dir>")
    members = _rewind(members, make)
    sessions = [m.session for m in members]
    backbones = [s.backbone for s in sessions]
    vmap = bool(cfg.population.vmap) and len(members) > 1 and StackedDDPG.supports(backbones)
    stack = StackedDDPG(backbones) if vmap else None
    env = make_population_env(cfg.env, [s.env for s in sessions], device=cfg.device)
    collector = LockstepCollector(members, env, int(cfg.frames_per_batch), StackedPolicy(stack, members) if vmap else None)
    extra = {"population": {"seeds": seeds, "directory": str(out_dir), "vmap": vmap}}
    for s in sessions:
        s.summary_extra = extra
    log.info("population of %d (seeds %s) in %s: %s", len(members), seeds, out_dir,
             "one vmapped DDPG update for all" if vmap else "each member's own update")
    total = sessions[0].total

    with StopRequested() as stop:
        for m in members:
            with m:
                m.session.resume_pending_evaluation(stop)
        timeit.mark_start("collect")
        while members[0].state.env_steps < total:
            datas = collector.collect()
            timeit.mark_end("collect")
            shaping_metrics, sums, counts = [], [defaultdict(float) for _ in members], [defaultdict(int) for _ in members]
            for m, data in zip(members, datas):
                with m:
                    shaping_metrics.append(m.session.store(data))
            learning = [s.learning() for s in sessions]
            if stack is not None and all(learning):
                streams = [_in_stream(m, m.session.batches()) for m in members]
                for batches in zip(*streams):
                    with timeit("backbone_update"):
                        metrics = stack.update(list(batches))
                    for m, batch, metric, s_, c_ in zip(members, batches, metrics, sums, counts):
                        m.session.after_update(batch, metric, s_, c_)  # (the plug-in draws in its own stream)
            else:
                for m, learn, s_, c_ in zip(members, learning, sums, counts):
                    if not learn:
                        continue
                    with m:
                        for batch in m.session.batches():
                            with timeit("backbone_update"):
                                metric = m.session.backbone.update(batch)
                            m.session.after_update(batch, metric, s_, c_)
            if stack is not None and any(s.due(stop) for s in sessions):
                stack.push()  # what each member evaluates and saves is the stack's learner
            for m, data, sm, s_, c_ in zip(members, datas, shaping_metrics, sums, counts):
                with m:
                    m.session.end_batch(data, sm, s_, c_, stop)
            if stop:
                for m in members[1:]:
                    log.warning("%ssignal %d: checkpoint saved at env step %d", m.session.label, stop.signum,
                                m.state.env_steps)
                members[0].session.stop_here(stop, resume_dir=out_dir)  # the population resumes as a whole
            timeit.mark_start("collect")
    if stack is not None:
        stack.push()
    summaries = []
    for m in members:
        with m:
            summaries.append(m.session.finish())
    env.close()
    return summaries


__all__ = ["LockstepCollector", "Member", "StackedDDPG", "member_dir", "train_population"]
