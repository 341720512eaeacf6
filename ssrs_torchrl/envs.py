"""Environment factory: Fetch and PointMaze (goal-conditioned, flattened) and Atari RAM, with a base reward r0.

Every env exposes one flat float32 state under ``"state"``, counts its steps, sums its episode
rewards and, where the task reports it, carries ``is_success``.
"""
from __future__ import annotations

import hashlib
import inspect
import json
import os
import warnings
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.data import Unbounded
from torchrl.envs import (
    CatTensors,
    Compose,
    DoubleToFloat,
    EnvBase,
    GymEnv,
    GymWrapper,
    ObservationNorm,
    RewardSum,
    SerialEnv,
    StepCounter,
    TransformedEnv,
)
from torchrl.envs.libs.gym import default_info_dict_reader
from torchrl.envs.transforms import Transform

from ssrs_torchrl.errors import ConfigError
from ssrs_torchrl.quiet import quiet_ale
from ssrs_torchrl.registry import build, entry, load
from ssrs_torchrl.schema import frame_skip_of
from ssrs_torchrl.seeding import stream_seed

STATE_KEY = "state"
FETCH_KEYS = ["observation", "achieved_goal", "desired_goal"]


@dataclass(frozen=True)
class EnvInfo:
    """What the rest of the pipeline needs to know about an env, read off its specs."""

    obs_dim: int
    action_dim: int
    discrete_actions: bool
    has_success: bool
    frame_skip: int | float  # emulator frames per env step (the mean of a drawn frame skip)


class ScaleRAM(Transform):
    """uint8 RAM bytes to float32 in [0, 1]."""

    def _apply_transform(self, obs: torch.Tensor) -> torch.Tensor:
        return obs.to(torch.float32) / 255.0

    def _reset(self, tensordict, tensordict_reset):
        return self._call(tensordict_reset)

    def transform_observation_spec(self, observation_spec):
        from torchrl.data import Bounded

        for in_key, out_key in zip(self.in_keys, self.out_keys):
            spec = observation_spec[in_key]
            observation_spec[out_key] = Bounded(0.0, 1.0, shape=spec.shape, dtype=torch.float32, device=spec.device)
        return observation_spec


def _register_fetch() -> None:
    import gymnasium as gym

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import gymnasium_robotics

    gym.register_envs(gymnasium_robotics)


def gym_base(env_id: str, *, copies: int | None = None, device: str = "cpu", frame_skip: int | tuple[int, int] = 1,
             **kwargs):
    """torchrl's :class:`~torchrl.envs.GymEnv` of ``env_id`` (``kwargs`` go to ``gym.make``), or, with
    ``copies``, that many copies in one gymnasium ``SyncVectorEnv`` behind one :class:`~torchrl.envs.GymWrapper`:
    a batched env whose step reaches torchrl once for all copies. (In a :class:`~torchrl.envs.SerialEnv`
    each copy's step pays torchrl's per-step cost, as much as the Atari emulator's own.) The vector env's
    auto-reset is off, so a copy restarts only when torchrl resets it, as a single env does, and a partial
    step (torchrl's ``"_step"`` mask) steps only the copies it names (:mod:`ssrs_torchrl.vector`); ``frame_skip``
    is passed to ``gym.make`` as ``frameskip``, as GymEnv passes it; a ``(low, high)`` range (ALE draws each step's
    skip from low to high - 1) makes a single copy a :class:`~torchrl.envs.GymWrapper` of ``gym.make``'s env.

    Examples:
        >>> env = gym_base("CartPole-v1", copies=3)
        >>> env.batch_size, env.rollout(4).batch_size
        (torch.Size([3]), torch.Size([3, 4]))
    """
    if copies is None and isinstance(frame_skip, int):
        return GymEnv(env_id, frame_skip=frame_skip, device=device, **kwargs)
    import gymnasium as gym

    if env_id.startswith("ALE/"):  # gym.make needs ALE's ids registered (GymEnv registers them itself)
        import ale_py

        gym.register_envs(ale_py)
    if frame_skip != 1:
        kwargs["frameskip"] = frame_skip
    make = partial(gym.make, env_id, **kwargs)
    if copies is None:  # a (low, high) frame skip: GymEnv takes an int only, and would replace ALE's frameskip with it
        return GymWrapper(make(), device=device)
    from ssrs_torchrl.vector import PartialStepGymWrapper, PartialStepVectorEnv

    return PartialStepGymWrapper(PartialStepVectorEnv([make] * int(copies)), device=device)


def make_fetch_env(cfg, *, device: str = "cpu", copies: int | None = None) -> TransformedEnv:
    """A gymnasium-robotics Fetch env: the dict observation flattened into ``state`` = [observation,
    achieved_goal, desired_goal] (float32, the originals kept for HER), ``is_success`` read from info.
    ``copies``: that many side by side in one batched env (see :func:`gym_base`)."""
    _register_fetch()
    base = gym_base(cfg.id, copies=copies, device=device)
    base.set_info_dict_reader(default_info_dict_reader(["is_success"]) if copies is None
                           else SuccessInfoReader(batch_size=base.batch_size))
    return TransformedEnv(base, Compose(DoubleToFloat(), CatTensors(FETCH_KEYS, STATE_KEY, del_keys=False, sort=False)))


class SuccessInfoReader(default_info_dict_reader):
    """``info[source]`` (a Python bool, as PointMaze reports its ``success``) as a float32 ``is_success``, the
    key every goal env of the project reports and the evaluation reads.

    Examples:
        >>> from tensordict import TensorDict
        >>> SuccessInfoReader("success")({"success": True}, TensorDict())["is_success"]
        tensor(1.)
    """

    def __init__(self, source: str = "is_success", batch_size: tuple = ()):
        super().__init__(["is_success"], spec=[Unbounded(tuple(batch_size), dtype=torch.float32)])
        self.source = source

    def __call__(self, info_dict, tensordict):
        # a vector env's info holds one entry per copy (a copy that did not report it reads 0)
        success = np.asarray(info_dict.get(self.source, 0.0), dtype=np.float32)
        tensordict.set("is_success", torch.as_tensor(success).expand(tensordict.batch_size).clone())
        return tensordict


def make_maze_env(cfg, *, device: str = "cpu", copies: int | None = None) -> TransformedEnv:
    """A gymnasium-robotics PointMaze env, flattened as Fetch is (``state`` = [observation (x, y, vx, vy),
    achieved_goal, desired_goal]). ``continuing_task`` and ``reset_target`` come from the config; the sparse
    and the dense twin of a maze share the success rule (goal within 0.45), read from ``info["success"]``.
    ``copies``: that many side by side in one batched env (see :func:`gym_base`)."""
    _register_fetch()
    base = gym_base(cfg.id, copies=copies, device=device, continuing_task=bool(cfg.continuing_task),
                    reset_target=bool(cfg.reset_target))
    base.set_info_dict_reader(SuccessInfoReader("success", base.batch_size))
    return TransformedEnv(base, Compose(DoubleToFloat(), CatTensors(FETCH_KEYS, STATE_KEY, del_keys=False, sort=False)))


def make_atari_env(cfg, *, device: str = "cpu", copies: int | None = None) -> TransformedEnv:
    """``ALE/<Game>-v5`` RAM with ``frame_skip`` passed explicitly (torchrl's default of 1 would silently
    replace v5's 4; a ``[low, high]`` range is drawn from at every step, high exclusive), sticky actions
    (``sticky_actions``), RAM scaled to [0, 1] under ``state``. ``copies``: that many side by side in one
    batched env (see :func:`gym_base`)."""
    quiet_ale()
    base = gym_base(cfg.id, copies=copies, device=device, obs_type="ram", frame_skip=frame_skip_of(cfg.frame_skip),
                    repeat_action_probability=float(cfg.sticky_actions))
    return TransformedEnv(base, ScaleRAM(in_keys=["observation"], out_keys=[STATE_KEY]))


def make_env(cfg, *, seed: int | None = None, device: str = "cpu", obs_stats: dict | None = None) -> TransformedEnv:
    """Build the env described by an ``env/`` config: its family's builder (``_registry_.builder``, e.g.
    :func:`make_fetch_env`, :func:`make_atari_env`) gives the env with a flat ``state``; every env then
    counts its steps and sums its episode rewards.

    With ``normalize_obs`` the state is standardised by an :class:`ObservationNorm` whose statistics
    come from ``norm_init_steps`` random steps (:func:`random_obs_stats`, cached), or from ``obs_stats``
    (see :func:`obs_norm_stats`) so that the evaluation env uses the training env's statistics.
    """
    env = make_base_env(cfg, device)
    env.append_transform(StepCounter())
    env.append_transform(RewardSum())
    if seed is not None:
        env.set_seed(int(seed))
    if cfg.get("normalize_obs", False):
        if obs_stats is None:
            obs_stats = random_obs_stats(cfg, seed=seed, device=device)
        env.append_transform(ObservationNorm(**obs_stats, in_keys=[STATE_KEY], standard_normal=True))
    return env


def make_eval_env(cfg, *, envs: int, device: str = "cpu", obs_stats: dict | None = None) -> TransformedEnv:
    """The evaluation env: ``envs`` copies of the env side by side, so that the policy is called once per
    step for all of them, with :func:`make_env`'s counters and normaliser on the batch (``obs_stats``: the
    training env's, see :func:`obs_norm_stats`). A family builder that takes ``copies`` (the project's all
    do) puts them in one vector env (:func:`gym_base`); any other builder's envs go in a
    :class:`~torchrl.envs.SerialEnv`. It needs no seed of its own: :func:`seed_episodes` seeds each episode
    before it starts."""
    if "copies" in inspect.signature(load(entry(cfg, "env").builder)).parameters:
        env = make_base_env(cfg, device, copies=int(envs))
    else:
        env = TransformedEnv(SerialEnv(int(envs), partial(make_base_env, cfg, device)))
    env.append_transform(StepCounter())
    env.append_transform(RewardSum())
    if cfg.get("normalize_obs", False):
        if obs_stats is None:
            raise ValueError("make_eval_env: normalize_obs needs the training env's obs_stats")
        env.append_transform(ObservationNorm(**obs_stats, in_keys=[STATE_KEY], standard_normal=True))
    return env


def make_population_env(cfg, envs: list[TransformedEnv], *, device: str = "cpu") -> TransformedEnv:
    """One batched env over the gym envs of ``envs`` (each a :func:`make_env` env of one population member): a
    vector env as :func:`make_eval_env` builds, whose copies *are* the members' own gym envs, so each steps from
    the member's seed and RNG state (which the member's checkpoint saves), with the counters of :func:`make_env`
    and each member's own state normaliser (``loc``/``scale`` stacked, one row per member). One torchrl step
    then steps every member (the per-step cost of torchrl's env is paid once, not once per member); a member
    whose episode ends is reset alone (a partial reset)."""
    base = make_base_env(cfg, device, copies=len(envs))
    vector = base.base_env._env
    fresh, vector.envs = vector.envs, [e.base_env._env for e in envs]
    for env in fresh:
        env.close()
    env = base
    env.append_transform(StepCounter())
    env.append_transform(RewardSum())
    stats = [obs_norm_stats(e) for e in envs]
    if stats[0] is not None:
        env.append_transform(ObservationNorm(loc=torch.stack([s["loc"] for s in stats]),
                                             scale=torch.stack([s["scale"] for s in stats]),
                                             in_keys=[STATE_KEY], standard_normal=True))
    return env


def gym_envs(env: EnvBase) -> list:
    """The gymnasium env behind each copy of ``env``: a vector env's sub-envs, each worker's of a
    :class:`~torchrl.envs.SerialEnv`, or the one env of a single copy (torchrl has no public accessor for them)."""
    base = env.base_env if isinstance(env, TransformedEnv) else env
    if isinstance(base, SerialEnv):
        if base.is_closed:
            base.start()  # SerialEnv builds its copies lazily
        return [worker._env for worker in base._envs]
    return list(base._env.envs) if hasattr(base._env, "envs") else [base._env]


def seed_episodes(env: EnvBase, seeds: list[int]) -> None:
    """Seed the next episode of each copy of ``env`` (the first ``len(seeds)``; all of a vector env's): as a
    single env's ``set_seed`` does, each copy's gym env is reset with its seed, and torchrl's next reset
    starts the episode. Episode ``i`` of a run's evaluation is the same whichever copy plays it and however
    many play at once."""
    base = env.base_env if isinstance(env, TransformedEnv) else env
    if isinstance(base, SerialEnv):
        if base.is_closed:
            base.start()  # SerialEnv builds its copies lazily
        for sub, seed in zip(base._envs, seeds):  # torchrl has no public accessor for them
            sub.set_seed(int(seed), static_seed=True)
    elif env.batch_size:  # gym_base's vector env
        base._env.reset(seed=[int(s) for s in seeds])
    else:
        env.set_seed(int(seeds[0]), static_seed=True)


def make_base_env(cfg, device: str = "cpu", **kwargs) -> TransformedEnv:
    """The family builder's env (``kwargs``: the builder's own, e.g. ``copies``), without :func:`make_env`'s
    counters; an id gymnasium does not know is a :class:`ConfigError` naming env.id."""
    from gymnasium.error import Error as GymError

    try:
        return build(cfg, "env", cfg, device=device, **kwargs)
    except GymError as err:
        raise ConfigError(f"env.id={cfg.id!r} cannot be made: {err} Set env.id to a registered environment "
                          f"(or choose another env=).") from err


def random_obs_stats(cfg, *, seed: int | None, device: str = "cpu") -> dict:
    """``loc``/``scale`` of the state over ``cfg.norm_init_steps`` uniform-random steps
    (:meth:`ObservationNorm.init_stats`, scale at least 0.01).

    They are computed on an env of their own, seeded from ``(seed, "obs_stats")``, under a forked global
    RNG: computing them leaves every other random stream of the run as it was, so they can be cached. The
    cache (``$SSRS_TORCHRL_CACHE``, else ``~/.cache/ssrs_torchrl``; ``SSRS_TORCHRL_CACHE=off`` disables
    it) is keyed by the env id, the step count, the seed and the simulator's library versions: a second
    run of the same env and seed skips the 2000 steps and gets the same run, bit for bit. A gymnasium
    env is stepped raw (:func:`_raw_random_states`), ~1.7× faster than through torchrl's wrapper.
    """
    path = _stats_cache_path(cfg, seed)
    if path is not None and path.is_file():
        try:
            stats = torch.load(path, weights_only=True)
            return {"loc": stats["loc"], "scale": stats["scale"]}
        except Exception:  # noqa: BLE001 - an unreadable cache entry is recomputed and rewritten
            pass
    steps, stats_seed = int(cfg.norm_init_steps), None if seed is None else stream_seed(seed, "obs_stats")
    with torch.random.fork_rng(devices=[]):
        if seed is not None:
            torch.manual_seed(stats_seed)
        env = make_base_env(cfg, device)
        states = _raw_random_states(env, steps, stats_seed)
        if states is not None:  # as ObservationNorm.init_stats computes them
            stats = {"loc": states.mean(0), "scale": states.std(0).clamp_min(1e-2)}
        else:
            if seed is not None:
                env.set_seed(stats_seed)
            norm = ObservationNorm(in_keys=[STATE_KEY], standard_normal=True, eps=1e-2)
            env.append_transform(norm)
            norm.init_stats(num_iter=steps, reduce_dim=0, cat_dim=0)
            stats = {"loc": norm.loc.detach().clone(), "scale": norm.scale.detach().clone()}
        env.close()
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            torch.save(stats, tmp)
            os.replace(tmp, path)  # atomic: concurrent runs of a sweep read a whole file or none
        except OSError:
            pass  # a read-only home: no cache, same statistics
    return stats


def _raw_random_states(env: TransformedEnv, steps: int, seed: int | None) -> torch.Tensor | None:
    """The ``state`` seen over ``steps`` uniform-random steps of a single gymnasium env (reset
    observations included, as :meth:`ObservationNorm.init_stats` sees them), stepped as the raw
    gymnasium env and mapped by ``env``'s own transforms in one batch; ``None`` for any other env."""
    base, raw = env.base_env, getattr(env.base_env, "_env", None)
    if not isinstance(base, GymEnv) or raw is None or getattr(base, "wrapper_frame_skip", 1) != 1 \
            or getattr(base, "batch_size", ()) != torch.Size([]):
        return None
    raw.action_space.seed(seed)
    obs, _ = raw.reset(seed=seed)
    seen = []
    for _ in range(steps):
        seen.append(obs)
        obs, _, terminated, truncated, _ = raw.step(raw.action_space.sample())
        if terminated or truncated:
            obs, _ = raw.reset()
    stacked = {k: np.stack([o[k] for o in seen]) for k in seen[0]} if isinstance(seen[0], dict) \
        else {"observation": np.stack(seen)}
    spec = base.observation_spec
    if not set(stacked) <= set(spec.keys()):
        return None
    td = TensorDict({k: torch.as_tensor(v).to(spec[k].dtype) for k, v in stacked.items()}, batch_size=[steps])
    return env.transform(td).get(STATE_KEY)


def _stats_cache_path(cfg, seed: int | None) -> Path | None:
    root = os.environ.get("SSRS_TORCHRL_CACHE")
    if seed is None or root == "off":
        return None
    from importlib.metadata import PackageNotFoundError, version

    def v(package):
        try:
            return version(package)
        except PackageNotFoundError:
            return None

    key = {"id": cfg.id, "builder": cfg._registry_.builder, "steps": int(cfg.norm_init_steps), "seed": int(seed),
           "recipe": "raw-gymnasium-steps",  # how they are computed (_raw_random_states); a new recipe, new entries
           "versions": [v(p) for p in ("gymnasium", "gymnasium-robotics", "mujoco", "ale-py", "torchrl")]}
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
    try:
        base = Path(root) if root else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "ssrs_torchrl"
    except RuntimeError:  # no home directory to be found: no cache
        return None
    return base / "obs_stats" / f"{str(cfg.id).replace('/', '_')}-{digest}.pt"


def obs_norm_stats(env: TransformedEnv) -> dict | None:
    """The ``loc``/``scale`` of an env's state normaliser (``None`` if it has none)."""
    for t in env.transform:
        if isinstance(t, ObservationNorm):
            return {"loc": t.loc.clone(), "scale": t.scale.clone()}
    return None


def describe_env(env: EnvBase, frame_skip: int | float = 1) -> EnvInfo:
    """Dimensions and action type of an env made by :func:`make_env` (``frame_skip``: its mean frames per step)."""
    from torchrl.data import Categorical, OneHot

    action_spec = env.full_action_spec[env.action_key]
    discrete = isinstance(action_spec, (OneHot, Categorical))
    action_dim = int(action_spec.space.n) if discrete else int(action_spec.shape[-1])
    return EnvInfo(
        obs_dim=int(env.observation_spec[STATE_KEY].shape[-1]),
        action_dim=action_dim,
        discrete_actions=discrete,
        has_success="is_success" in env.observation_spec.keys(),
        frame_skip=frame_skip,
    )


def check_base_reward(env: EnvBase, base_reward: float, *, steps: int = 200, atol: float = 1e-6) -> None:
    """Refuse an env whose configured base reward r0 never occurs under a random policy.

    r0 is the "nothing happened" reward every unlabelled transition carries; if random play never
    produces it, it is almost surely misconfigured (e.g. 0 on Fetch, where failure is −1).
    """
    rollout = env.rollout(steps, break_when_any_done=False)
    rewards = rollout["next", "reward"]
    if not ((rewards - base_reward).abs() <= atol).any():
        seen = sorted({round(float(r), 6) for r in rewards.unique()})
        raise ConfigError(
            f"env.base_reward={base_reward} never occurred in {steps} random steps "
            f"(rewards seen: {seen}). Set env.base_reward to the env's 'nothing happened' reward."
        )
