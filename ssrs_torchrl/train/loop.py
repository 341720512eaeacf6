"""The training loop: collect → extend → sample (views, relabel) → backbone and estimator updates → evaluate → log."""
from __future__ import annotations

import hashlib
import json
import logging
import time
import warnings
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDictBase
from torchrl._utils import timeit
from torchrl.checkpoint import CheckpointRotation
from torchrl.collectors import Collector
from torchrl.data import TensorDictReplayBuffer
from torchrl.envs import EnvBase, ExplorationType, set_exploration_type
from torchrl.envs.transforms import RewardScaling, SignTransform
from torchrl.envs.utils import step_mdp
from torchrl.record.loggers import get_logger
from tqdm.auto import tqdm

import ssrs_torchrl
from ssrs_torchrl.algos import make_backbone, make_network_factory
from ssrs_torchrl.envs import (
    EnvInfo,
    check_base_reward,
    describe_env,
    make_base_env,
    make_env,
    make_eval_env,
    obs_norm_stats,
    seed_episodes,
)
from ssrs_torchrl.schema import ale_semantics, mean_frame_skip
from ssrs_torchrl.seeding import PrivateRNG, seed_everything, stream_seed
from ssrs_torchrl.train import rundir
from ssrs_torchrl.train.checkpointing import (
    RunState,
    check_free_space,
    clean_interrupted_saves,
    latest_on_disk,
    load_latest_good,
    make_checkpoint,
    retire_later_checkpoints,
    save_checkpoint,
    state_bytes,
    truncate_csv_logs,
)
from ssrs_torchrl.train.config import append_config_history, read_config_history, save_run_config, validate_config
from ssrs_torchrl.train.probe import make_probe, normalise_probe, probe_baselines
from ssrs_torchrl.train.provenance import EVAL_PROTOCOL, code_label, code_version, run_code_label
from ssrs_torchrl.train.shaping import Shaping, make_replay_buffer, make_shaping  # noqa: F401 (re-exported)
from ssrs_torchrl.train.stopping import StopRequested

log = logging.getLogger(__name__)
# the loop draws several batches in one rb.sample(k * batch_size) (see _batches): the size it asks for is meant
warnings.filterwarnings("ignore", message="Got conflicting batch_sizes", category=UserWarning)


def make_reward_scale(cfg: DictConfig, reward_key) -> list:
    """What the backbone sees after shaping: sign (``clip``), ``× reward_scale_factor`` (``scale``) or raw.

    Appended after the relabel transform, so Z and the estimator keep the raw env rewards.
    """
    mode = cfg.reward_scale
    if mode == "clip":
        return [SignTransform(in_keys=[reward_key])]
    if mode == "scale":
        return [RewardScaling(loc=0.0, scale=float(cfg.reward_scale_factor), in_keys=[reward_key])]
    return []


def make_collector(cfg: DictConfig, env: EnvBase, policy, total_frames: int, init_random_frames: int) -> Collector:
    """Collector for the env steps still to go (all of them, or what is left after a resume)."""
    return Collector(
        env,
        policy,
        frames_per_batch=int(cfg.frames_per_batch),
        total_frames=total_frames,
        init_random_frames=init_random_frames,
        device=cfg.device,
        auto_register_policy_transforms=False,
    )


def make_logger(cfg: DictConfig, run_dir: Path):
    """torchrl logger writing under ``<run dir>/metrics`` (``None`` when ``logger.backend`` is empty).

    W&B: torchrl's ``get_logger`` forwards W&B settings only through ``wandb_kwargs`` (other keyword
    arguments are dropped). ``logger.options`` go to ``wandb.init``; the run is named
    ``<env>-<algo>-<shaping>-seed<k>`` and grouped by ``<env>-<algo>-<shaping>`` unless the options say
    otherwise, files go under ``<run dir>/wandb``, and its id comes from the run directory, so a resumed run
    continues the same W&B run.
    """
    backend = cfg.logger.backend
    if not backend:
        return None
    options = OmegaConf.to_container(cfg.logger.options, resolve=True) if "options" in cfg.logger else {}
    if backend != "wandb":
        return get_logger(backend, logger_name=str(run_dir), experiment_name="metrics", **options)
    cell = f"{cfg.env.name}-{cfg.algo.name}-{cfg.shaping.name}"
    defaults = {"group": cell, "id": hashlib.sha1(str(Path(run_dir).resolve()).encode()).hexdigest()[:16],
                "config": OmegaConf.to_container(cfg, resolve=True)}
    wandb_kwargs = {**defaults, **{k: v for k, v in options.items() if v is not None}}
    name = wandb_kwargs.pop("name", None) or f"{cell}-seed{cfg.seed}"
    return get_logger("wandb", logger_name=str(run_dir), experiment_name=name, wandb_kwargs=wandb_kwargs)


@torch.no_grad()
def evaluate(env: EnvBase, policy, episodes: int, max_steps: int = 100_000, *, seed: int, evaluation: int | str = 0,
             first: int = 0, stop=None, exploration: str = "deterministic") -> tuple[dict, TensorDictBase]:
    """Evaluation of episodes ``first … first + episodes − 1``: mean episode return and, where reported, the
    success rate at each episode's last step.

    ``exploration`` (``cfg.eval_exploration``): ``"deterministic"`` plays each policy's mode (the argmax of
    a categorical actor, a Gaussian's mean); ``"random"`` lets a stochastic policy sample (a greedy one, DQN
    or C51, stays greedy), from a torch generator seeded per episode chunk and restored after, so neither the
    numbers nor training's random stream depend on when an evaluation ran (its draws do depend on how many
    copies play at once). A discrete-SAC actor's argmax can stand still for a whole Atari episode while the
    policy it learned scores.

    ``env`` is an eval env of :func:`~ssrs_torchrl.envs.make_eval_env` (its copies play that many episodes
    side by side, one policy call per step for all: :func:`play_first_episodes`) or a single env. Episode
    ``i`` of evaluation ``evaluation`` is seeded from ``(seed, "eval/<evaluation>/<i>")`` (:data:`EVAL_PROTOCOL`):
    each evaluation of a run plays fresh start states, every run at that seed the same ones at the same
    evaluation (arms are paired), and the numbers do not depend on how many play at once. A
    copy's rows after its first episode ended do not count. Returns the metrics and the episodes'
    transitions, episode after episode, with ``("next", "episode_end")`` marking each one's last step (also
    where ``max_steps`` cut it short). ``stop``: see :func:`play_first_episodes` (batched envs).
    """
    batched = bool(env.batch_size)
    at_once = env.batch_size[0] if batched else 1
    rollouts = []
    sampled = exploration == "random"
    mode = ExplorationType.RANDOM if sampled else ExplorationType.DETERMINISTIC
    with set_exploration_type(mode), torch.no_grad():
        for start in range(first, first + episodes, at_once):
            n = min(at_once, first + episodes - start)
            seed_episodes(env, [stream_seed(seed, f"eval/{evaluation}/{i}") for i in range(start, start + at_once)])
            with torch.random.fork_rng(devices=[], enabled=sampled):
                if sampled:
                    torch.manual_seed(stream_seed(seed, f"eval/{evaluation}/{start}/actions"))
                if batched:
                    rollout = play_first_episodes(env, policy, max_steps, copies=n, stop=stop)
                else:
                    rollout = env.rollout(max_steps, policy, break_when_any_done=True).unsqueeze(0)
            done = rollout["next", "done"].reshape(n, -1)
            counted = (done.cumsum(1) - done.long()) == 0  # up to and including each copy's first end
            end = torch.arange(done.shape[1]) == counted.sum(1, keepdim=True) - 1
            rollout["next", "episode_end"] = end.reshape(rollout["next", "done"].shape)
            rollouts.append(rollout[counted])  # row-major: episode after episode
    transitions = torch.cat(rollouts)
    metrics = {"eval/return": float(np.mean(episode_returns(transitions))),
               "eval/episode_steps": transitions.numel() / episodes}  # what an evaluation costs: its env steps
    successes = episode_successes(transitions)
    if successes:
        metrics["eval/success_rate"] = float(np.mean(successes))
    return metrics, transitions


class EvaluationInterrupted(Exception):
    """A stop signal arrived while an evaluation played (see :func:`play_first_episodes`'s ``stop``)."""


def play_first_episodes(env: EnvBase, policy, max_steps: int, copies: int | None = None, *,
                        stop=None) -> TensorDictBase:
    """Step the copies of a batched env together, from a reset, until each of the first ``copies`` (all by
    default) has ended an episode or ``max_steps`` have passed: their transitions, ``[copies, steps]``.
    Each step is a partial one (torchrl's ``"_step"`` mask) for the copies still in their first episode: a
    copy that ended, or has no episode to play, stands still and costs no env step (a
    :class:`~torchrl.envs.SerialEnv` and :func:`~ssrs_torchrl.envs.gym_base`'s vector env honour the mask;
    :func:`evaluate` counts each copy's rows up to its first end). ``stop``: checked every step (the
    training loop's :class:`~ssrs_torchrl.train.stopping.StopRequested`); once it is true this raises
    :class:`EvaluationInterrupted`, so a signal never waits for a long evaluation to end."""
    copies = env.batch_size[0] if copies is None else copies
    td = env.reset()
    playing = torch.arange(env.batch_size[0]) < copies
    steps = []
    for _ in range(max_steps):
        if stop:
            raise EvaluationInterrupted
        td = policy(td)
        if not playing.all():  # (a full step needs no mask: the env's plain path)
            td.set("_step", playing.clone().reshape(td.shape))
        td = env.step(td)
        td.pop("_step", None)  # torchrl leaves the mask in; the transitions do not keep it
        steps.append(td[:copies])
        playing &= ~td["next", "done"].reshape(-1)
        if not playing.any():
            break
        td = step_mdp(td, exclude_action=False)  # as rollout moves on: no reset, the ended copies stand
    return torch.stack(steps, dim=1)


def episode_successes(rollout: TensorDictBase) -> list[float]:
    """Each episode's success at its last step in the transitions :func:`evaluate` returns (``[]`` where the
    env reports none)."""
    if ("next", "is_success") not in rollout.keys(True):
        return []
    return rollout["next", "is_success"].reshape(-1)[rollout["next", "episode_end"].reshape(-1)].float().tolist()


def episode_returns(rollout: TensorDictBase) -> list[float]:
    """Each episode's return in the transitions :func:`evaluate` returns."""
    end = rollout["next", "episode_end"].reshape(-1)
    ids = torch.cat([torch.zeros(1, dtype=torch.long), end.long().cumsum(0)[:-1]])
    return torch.zeros(int(end.sum())).index_add_(0, ids, rollout["next", "reward"].reshape(-1).float()).tolist()


def _episode_metrics(data: TensorDictBase) -> dict:
    done = data["next", "done"].reshape(-1)
    if not done.any():
        return {}
    metrics = {"train/episode_return": data["next", "episode_reward"].reshape(-1)[done].mean()}
    if ("next", "is_success") in data.keys(True):
        metrics["train/success_rate"] = data["next", "is_success"].reshape(-1)[done].float().mean()
    return metrics


def _versions() -> dict:
    import tensordict
    import torchrl

    return {"torch": torch.__version__, "torchrl": torchrl.__version__, "tensordict": tensordict.__version__,
            "ssrs_torchrl": ssrs_torchrl.__version__}


@dataclass
class RunParts:
    """Everything one training job is made of: the envs, the backbone, the shaping plug-in, the replay
    buffer, the loop's counters, and the checkpoint and rotation that save and restore all of it."""

    env: EnvBase
    eval_env: EnvBase
    info: EnvInfo
    backbone: object
    shaping: Shaping
    rb: TensorDictReplayBuffer
    state: RunState
    checkpoint: object
    rotation: CheckpointRotation
    frame_skip: int
    shaping_rng: PrivateRNG  # the plug-in's own stream of torch's global generator (paired seeds)
    probe: TensorDictBase | None = None  # the task's probe transitions, normalised as this run's states (probe.py)


def make_run(cfg: DictConfig, run_dir: str | Path) -> RunParts:
    """Build a run's components from its config (seeded, nothing trained yet); ``run.checkpoint`` restores them."""
    run_dir = Path(run_dir)
    torch.set_num_threads(int(cfg.threads))
    seed = int(cfg.seed)
    seed_everything(seed)
    env = make_env(cfg.env, seed=stream_seed(seed, "env"), device=cfg.device)
    eval_env = make_eval_env(cfg.env, envs=min(int(cfg.eval_envs), int(cfg.eval_episodes)), device=cfg.device,
                             obs_stats=obs_norm_stats(env))
    base_reward = cfg.env.base_reward  # None on a dense twin (what needs r0 refuses such an env in validation)
    if base_reward is not None:  # on a bare copy: the same random actions from the global stream as a single env's
        probe = make_base_env(cfg.env, cfg.device)
        check_base_reward(probe, float(base_reward))
        probe.close()
    frame_skip = mean_frame_skip(cfg.env.get("frame_skip", 1))  # of a range: the mean (summary.frames approximate)
    info = describe_env(env, frame_skip)

    network = make_network_factory(cfg.model)
    backbone = make_backbone(env, cfg.algo, network)
    # everything the plug-in draws comes from its own stream, so runs of one seed share the agent's draws
    shaping_rng = PrivateRNG(stream_seed(seed, "shaping"))
    with shaping_rng:
        shaping = make_shaping(cfg.shaping, cfg.augment, info, base_reward, seed=seed, env=env,
                               buffer_size=int(cfg.buffer_size), network=network)
        if shaping.backbone_reward_key != backbone.reward_key:
            backbone.use_reward_key(shaping.backbone_reward_key)
        scale = make_reward_scale(cfg, backbone.reward_key) if shaping.rescale_reward else []
        rb = shaping.make_replay_buffer(cfg, shaping.transforms() + scale)

    state = RunState()
    state.next_eval = int(cfg.eval_every)
    checkpoint = make_checkpoint(backbone=backbone, shaping=shaping, rb=rb, envs=[env], state=state,
                                 save_buffer=bool(cfg.checkpoint.save_buffer), shaping_rng=shaping_rng.generator)
    rotation = CheckpointRotation(run_dir / "checkpoints", keep_last=int(cfg.checkpoint.keep_last),
                                  keep_best=("best_eval_return", "max"))
    probe = make_probe(cfg.env) if shaping.scores_probe else None
    probe = None if probe is None else normalise_probe(probe, obs_norm_stats(env))
    return RunParts(env, eval_env, info, backbone, shaping, rb, state, checkpoint, rotation, frame_skip, shaping_rng, probe)


def train(cfg: DictConfig, run_dir: str | Path, *, history: dict | None = None) -> dict:
    """Run (or, with ``resume``, continue) one training job; write metrics, checkpoints and ``summary.json``.

    ``history``: this session's entry for ``<run dir>/config_history.yaml`` (see ``config.prepare_run``)."""
    validate_config(cfg)  # before anything heavy
    run_dir = Path(run_dir)
    with rundir.hold(run_dir):  # one writer: a second train() on this directory is refused while this one runs
        return _train(cfg, run_dir, history)


def _restore(cfg: DictConfig, run_dir: Path, run: RunParts) -> tuple[RunParts, Path | None]:
    """Load the newest readable checkpoint, all or nothing: after a load that fails partway every component
    is built afresh before the next one is tried, so a run that starts over really starts from scratch."""
    fresh = [run]

    def rebuild():
        for env in (fresh[0].env, fresh[0].eval_env):  # the attempt's components go: close their simulators
            env.close()
        fresh[0] = make_run(cfg, run_dir)
        return fresh[0].checkpoint

    restored = load_latest_good(run.rotation, run.checkpoint, rebuild=rebuild)
    return fresh[0], restored


def _train(cfg: DictConfig, run_dir: Path, history: dict | None) -> dict:
    session = Session(cfg, run_dir, history)
    if session.finished is not None:
        return session.finished
    collector = make_collector(cfg, session.env, session.backbone.collect_policy, session.total - session.state.env_steps,
                               max(0, session.init_random - session.state.env_steps))
    with StopRequested() as stop:
        session.resume_pending_evaluation(stop, collector.shutdown)
        timeit.mark_start("collect")
        for data in (collector if session.state.env_steps < session.total else []):
            timeit.mark_end("collect")
            data = data.reshape(-1)
            shaping_metrics = session.store(data)
            sums, counts = defaultdict(float), defaultdict(int)
            if session.learning():
                for batch in session.batches():
                    with timeit("backbone_update"):
                        metrics = session.backbone.update(batch)
                    session.after_update(batch, metrics, sums, counts)
            session.end_batch(data, shaping_metrics, sums, counts, stop)
            if stop:
                session.stop_here(stop, collector.shutdown)
            timeit.mark_start("collect")
    collector.shutdown()
    return session.finish()


class Session:
    """One session of one run (a start or a resume): its :class:`RunParts`, restored where ``cfg.resume`` says,
    and what the loop does around each collected batch (store it, draw the update batches, log, evaluate,
    checkpoint) and at the end (``summary.json``). :func:`train` drives one session with a torchrl collector;
    :mod:`ssrs_torchrl.train.population` drives one per seed in lockstep.

    ``finished`` is the run's summary where it had already reached ``total_frames`` (nothing else is built)."""

    def __init__(self, cfg: DictConfig, run_dir: Path, history: dict | None, *, progress: bool | None = None):
        log.info("run directory: %s (%s / %s / %s, seed %d, %d env steps)", run_dir, cfg.env.name, cfg.algo.name,
                 cfg.shaping.name, int(cfg.seed), int(cfg.total_frames))
        self.cfg, self.run_dir = cfg, run_dir
        self.label = ""  # what this run's log lines start with (a population's members: "seed <k>: ")
        self.summary_extra: dict = {}  # what the driver adds to summary.json (a population names itself there)
        self.finished = _finished_summary(run_dir, int(cfg.total_frames)) if cfg.resume else None
        if self.finished is not None:  # a rerun sweep meets its finished cells: leave them exactly as they are
            log.info("%s already finished (%s): nothing to do (a larger total_frames= extends it)",
                     run_dir, result_line(self.finished))
            return
        checkpoints = run_dir / "checkpoints"
        clean_interrupted_saves(checkpoints)  # this session holds the directory: no save of another is under way
        check_free_space(checkpoints, latest_on_disk(checkpoints))  # refused now, not at the first save
        run = make_run(cfg, run_dir)
        if cfg.resume:
            run, restored = _restore(cfg, run_dir, run)
            if restored is None:  # stopped before its first checkpoint, or none is readable: start over
                aside = rundir.set_aside(run_dir)
                log.warning("resume=%s: no readable checkpoint; starting the run from scratch%s", cfg.resume,
                            f" (what it had logged is kept in {aside})" if aside else "")
            else:
                log.info("resumed from %s at env step %d", restored, run.state.env_steps)
                truncate_csv_logs(run_dir / "metrics", run.state.env_steps, run.state.history)  # drop rows after it
        self.run = run
        self.env, self.eval_env, self.backbone, self.shaping, self.rb = run.env, run.eval_env, run.backbone, run.shaping, run.rb
        self.shaping_rng, self.state, self.rotation = run.shaping_rng, run.state, run.rotation
        retire_later_checkpoints(self.rotation, self.state.env_steps)  # saves of a timeline left behind never outrank ours
        self.state.sessions.append({"env_steps": self.state.env_steps, **code_version()})
        past = read_config_history(run_dir) if history is not None else None  # damaged: refused before any write
        save_run_config(cfg, run_dir)  # atomic: write and rename
        if history is not None:
            append_config_history(run_dir, {**history, "env_steps": self.state.env_steps,
                                            "code": code_label(code_version())}, past)
        self.logger = make_logger(cfg, run_dir)

        self.total = int(cfg.total_frames)
        self.updates_per_batch = max(1, round(int(cfg.frames_per_batch) * float(cfg.utd)))
        self.init_random, self.eval_every = int(cfg.init_random_frames), int(cfg.eval_every)
        self.batch_size = int(cfg.batch_size)
        self.ckpt_every = int(cfg.checkpoint.every)
        self.next_ckpt = (self.state.env_steps // self.ckpt_every + 1) * self.ckpt_every if self.ckpt_every else None
        self.start, self.steps_at_start, self.elapsed_before = time.perf_counter(), self.state.env_steps, self.state.elapsed
        show = bool(cfg.progress) if progress is None else progress
        self.pbar = tqdm(total=self.total, initial=self.state.env_steps, unit="step", disable=not show, dynamic_ncols=True)
        self.last_saved = self.state.env_steps if self.state.env_steps else None
        # not stored: what the loss recomputes (policy outputs) and, on Atari, the uint8 RAM the stored state is / 255 of
        self.derived = (*self.backbone.derived_keys,
                        *(("observation", ("next", "observation")) if cfg.env.family == "atari" else ()))
        timeit.erase()  # phase timers (time/*): per-call means since this session's start
        self.logged_counts: dict = {}  # the plug-in's counters as last logged

    def save(self) -> None:
        state, rotation = self.state, self.rotation
        state.elapsed = self.elapsed_before + time.perf_counter() - self.start
        last = latest_on_disk(rotation.directory)  # none before the first save: this run's state says its size
        check_free_space(rotation.directory, last, None if last else state_bytes(self.run.checkpoint))
        save_checkpoint(rotation, self.run.checkpoint, step=state.env_steps,
                        metadata={"best_eval_return": state.best["eval/return"]})
        self.last_saved = state.env_steps

    def due(self, stop) -> bool:
        """Whether the batch just collected ends in an evaluation or a checkpoint (:meth:`end_batch`)."""
        steps = self.state.env_steps
        return (bool(stop) or steps >= self.state.next_eval or steps >= self.total
                or bool(self.next_ckpt and steps >= self.next_ckpt))

    def evaluate_due(self, metrics: dict, stop) -> None:
        """The evaluation due now, into ``metrics``. A stop signal mid-way leaves it pending in the state:
        the checkpoint that follows holds the policy it was due for, and the resumed run plays it first."""
        cfg, state = self.cfg, self.state
        state.eval_pending = True
        try:
            with timeit("eval"):
                metrics.update(_evaluate(self.eval_env, self.backbone, self.shaping, self.shaping_rng,
                                         int(cfg.eval_episodes), int(cfg.env.eval_max_steps), state, seed=int(cfg.seed),
                                         stop=stop, exploration=cfg.eval_exploration, probe=self.run.probe))
        except EvaluationInterrupted:
            return
        state.eval_pending = False
        state.next_eval += self.eval_every
        metrics.update(timeit.todict(prefix="time"))  # seconds per call of each phase so far
        self.pbar.set_postfix(_postfix(metrics))
        if not cfg.progress:  # no bar: a line per evaluation (train.log and a cluster job's output)
            log.info("%senv step %d: %s", self.label, state.env_steps,
                     ", ".join(f"{k} {v}" for k, v in _postfix(metrics).items()))

    def log_metrics(self, metrics: dict) -> None:
        if self.logger is not None:
            for k, v in metrics.items():
                self.logger.log_scalar(k, v, step=self.state.env_steps)

    def stop_here(self, stop, shutdown=None, resume_dir: Path | None = None) -> None:
        """After a signal's checkpoint: hand the signal on (``resume_dir``: what to resume, this run by default)."""
        log.warning("signal %d: checkpoint saved at env step %d; resume with resume=%s",
                    stop.signum, self.state.env_steps, resume_dir or self.run_dir)
        if shutdown is not None:
            shutdown()
        stop.hand_over()  # to the launcher's handler (submitit requeues), then exit 128 + signum

    def resume_pending_evaluation(self, stop, shutdown=None) -> None:
        """Resumed from a stop that came mid-evaluation: that evaluation first, on its policy."""
        if not self.state.eval_pending:
            return
        metrics = {}
        self.evaluate_due(metrics, stop)
        self.log_metrics(metrics)
        if stop:
            self.save()
            self.stop_here(stop, shutdown)

    def store(self, data: TensorDictBase) -> dict:
        """A collected batch (flat) into the replay buffer, through the plug-in; the env steps counted. Returns
        the plug-in's metrics of the step."""
        state, shaping, backbone = self.state, self.shaping, self.backbone
        with timeit("extend"):
            stored = data if backbone.prepare is None else backbone.prepare(data)
            if stored is not None:
                if self.derived:
                    stored = stored.exclude(*self.derived)
                with self.shaping_rng:
                    shaping.observe(stored)
                self.rb.extend(stored)
        state.env_steps += data.numel()
        with self.shaping_rng:
            shaping_metrics = shaping.after_extend(self.rb, state.env_steps, state.env_steps / self.total)
        backbone.step_exploration(data.numel())
        return shaping_metrics

    def learning(self) -> bool:
        """Whether this batch's updates run (past the random steps, and a batch's worth stored)."""
        return self.state.env_steps >= self.init_random and len(self.rb) >= self.batch_size

    def batches(self):
        """This collected batch's update batches (:func:`_batches`); call :meth:`after_update` after each."""
        return _batches(self.rb, self.shaping, self.shaping_rng, self.updates_per_batch, self.batch_size, self.state)

    def after_update(self, batch: TensorDictBase, metrics: dict, sums: dict, counts: dict) -> None:
        """The plug-in's step after a backbone update (it times its own estimator step), and the update's metrics
        into this batch's sums."""
        with self.shaping_rng:
            metrics.update(self.shaping.update(batch, self.state.updates))
        self.state.updates += 1
        for k, v in metrics.items():
            sums[k] += float(v)
            counts[k] += 1

    def end_batch(self, data: TensorDictBase, shaping_metrics: dict, sums: dict, counts: dict, stop) -> None:
        """The batch's metrics logged, the evaluation and the checkpoint that are due (or that a signal asks for)."""
        state, shaping = self.state, self.shaping
        metrics = {k: sums[k] / counts[k] for k in sums}
        metrics.update(shaping_metrics)
        changed = {k: v for k, v in shaping.counters().items() if self.logged_counts.get(k) != v}
        self.logged_counts.update(changed)
        metrics.update(changed)
        metrics.update({k: float(v) for k, v in _episode_metrics(data).items()})
        metrics["time/fps"] = (state.env_steps - self.steps_at_start) / (time.perf_counter() - self.start)
        metrics["train/updates"] = state.updates
        if state.env_steps >= state.next_eval or state.env_steps >= self.total:
            self.evaluate_due(metrics, stop)
        self.log_metrics(metrics)
        self.pbar.update(data.numel())
        if (self.next_ckpt and state.env_steps >= self.next_ckpt) or stop:
            self.next_ckpt = self.next_ckpt and self.next_ckpt + self.ckpt_every
            with timeit("checkpoint"):
                self.save()

    def finish(self) -> dict:
        """The final checkpoint (where the last one is older) and ``summary.json``; returns the summary."""
        state = self.state
        self.pbar.close()
        if self.last_saved != state.env_steps:
            self.save()
        state.elapsed = self.elapsed_before + time.perf_counter() - self.start
        summary = _summary(self.cfg, state, self.run.frame_skip)
        summary.update(self.summary_extra)
        if self.run.probe is not None:
            summary["probe"] = probe_baselines(self.run.probe)
        # atomic (a kill mid-write leaves the old summary or the new one), its draft opened without following a link
        rundir.write_atomic(self.run_dir / "summary.json", json.dumps(summary, indent=2))
        log.info("%sdone: %s", self.label, result_line(summary))
        return summary


def result_line(summary: dict) -> str:
    """A run's outcome in one line: steps, best and final score, wall time."""
    score = "success_rate" if "final_eval_success_rate" in summary else "return"
    return (f"{summary['env_steps']:,} env steps, best eval {score} {summary[f'best_eval_{score}']:.3g}, final "
            f"{summary[f'final_eval_{score}']:.3g}, {summary['wall_time_s'] / 60:.1f} min")


def _batches(rb, shaping: Shaping, shaping_rng: PrivateRNG, n: int, batch_size: int, state: RunState):
    """The ``n`` sampled batches of one collected batch's updates, drawn as few big samples as the plug-in
    allows (``Shaping.sample_chunk``: e.g. all those until its next estimator step, so its relabel runs once
    over them with the estimator each batch would have met); iid draws either way, one buffer call each."""
    done = 0
    while done < n:
        k = max(1, min(n - done, shaping.sample_chunk(state.updates, n - done)))
        with timeit("sample"):
            big = rb.sample(k * batch_size) if k > 1 else rb.sample()
            parts = big.split(batch_size) if k > 1 else (big,)
        for batch in parts:
            with timeit("sample"), shaping_rng:
                batch = shaping.post_sample(batch)
            yield batch  # the caller updates (and counts state.updates) before the next one
        done += k


def _evaluate(eval_env, backbone, shaping, shaping_rng, episodes, max_steps, state: RunState, *, seed: int,
              stop=None, exploration: str = "deterministic", probe: TensorDictBase | None = None) -> dict:
    metrics, rollout = evaluate(eval_env, backbone.eval_policy, episodes, max_steps, seed=seed, stop=stop,
                                evaluation=len(state.history), exploration=exploration)
    with shaping_rng:
        metrics.update({k: float(v) for k, v in shaping.evaluate(rollout).items()})
        if probe is not None:  # one probe set for every arm of the task: what the learned reward ranks
            metrics.update({k: float(v) for k, v in shaping.evaluate_probe(probe).items()})
    for key in ("eval/return", "eval/success_rate"):
        if key in metrics:
            state.best[key] = max(state.best[key], metrics[key])
            metrics[key.replace("eval/", "eval/best_")] = state.best[key]
    state.history.append({"env_steps": state.env_steps, **metrics})
    return metrics


def _postfix(metrics: dict) -> dict:
    postfix = {"fps": f"{metrics.get('time/fps', 0.0):.0f}", "return": f"{metrics['eval/return']:.1f}"}
    if "eval/success_rate" in metrics:
        postfix["success"] = f"{metrics['eval/success_rate']:.2f}"
    return postfix


def _finished_summary(run_dir: Path, total: int) -> dict | None:
    """The run's ``summary.json`` where it reached ``total`` env steps (it is written only at a run's end)."""
    path = run_dir / "summary.json"
    try:
        summary = json.loads(path.read_text()) if path.is_file() else None
    except (OSError, ValueError):  # damaged: the checkpoints, not the summary, say where the run stands
        return None
    if not isinstance(summary, dict):
        return None
    return summary if summary is not None and summary.get("env_steps", -1) >= total else None


def _summary(cfg, state: RunState, frame_skip: int) -> dict:
    history, env_steps, wall = state.history, state.env_steps, state.elapsed
    final = history[-1]
    summary = {
        "env": cfg.env.name, "algo": cfg.algo.name, "shaping": cfg.shaping.name, "seed": int(cfg.seed),
        "env_steps": env_steps, "frames": round(env_steps * frame_skip), "updates": state.updates,
        "best_eval_return": max(h["eval/return"] for h in history),
        "final_eval_return": final["eval/return"],
    }
    if (semantics := ale_semantics(cfg.env)) is not None:  # what ALE played; frames_exact false: frames = steps × mean
        summary["env_semantics"] = semantics
    if "eval/success_rate" in final:
        rates = [h["eval/success_rate"] for h in history]
        summary["best_eval_success_rate"] = max(rates)
        summary["final_eval_success_rate"] = final["eval/success_rate"]
        hit = [h["env_steps"] for h in history if h["eval/success_rate"] >= 0.9]
        summary["env_steps_to_success_0.9"] = hit[0] if hit else None
    summary.update({"wall_time_s": wall, "fps": env_steps / wall, "versions": _versions(),
                    "code": run_code_label(state.sessions), "code_sessions": state.sessions,
                    "eval_protocol": EVAL_PROTOCOL, "eval_history": history})
    return summary
