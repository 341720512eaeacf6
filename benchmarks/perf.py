"""Speed and cost of training, plain vs SSRS, measured in interleaved rounds: the tables of docs/performance.md.

    python benchmarks/perf.py                 # the full benchmark (~15-25 min on 2 busy cores)
    python benchmarks/perf.py --smoke         # a tiny budget: checks that every part runs (~1-2 min)
    python benchmarks/perf.py --markdown      # also print the performance tables
    python benchmarks/perf.py --docs          # ... and rewrite them between docs/performance.md's perf markers
    python benchmarks/perf.py --tree /path/to/other/checkout   # the same figures for another tree, interleaved
    python benchmarks/perf.py --only fetch_ddpg --settings issue --sb3 DIR    # ... and Stable-Baselines3's DDPG
    python benchmarks/perf.py --project 25000 [--tree OTHER]  # the paper's 250k Venture run, projected (two at once)

What it measures, each in the same sitting and in interleaved rounds (every configuration once per round,
every tree once per configuration, so a change in machine load hits all of them alike):

* ``train_fps``: env steps per second of ``train()`` in its learning phase only (from the first batch
  after ``init_random_frames`` to the last batch before the final evaluation), for ``shaping=none`` and
  ``shaping=ssrs``: DDPG on FetchReach-v4 and C51 / discrete SAC on Venture RAM, at issue 10's settings
  (``issue``) and at the project defaults (``defaults``);
* the **floor**: the raw gymnasium env stepped with random actions plus bare-PyTorch updates of the same
  networks on random tensors (the same algorithm as the torchrl loss: DDPG's actor term leaves the critic
  alone, C51's target is double-Q), as env steps per second at the same updates per step, and every
  configuration as a share of it; beside it the **torchrl env ceiling**: the floor's share left when the
  env side is the project's env collected by torchrl's ``Collector`` with the exploration policy;
* per-phase times from the loop's own ``time/*`` timers (collect, extend, sample, relabel, backbone
  update, estimator update), and per-component times (one buffer sample with and without the SSRS
  transforms, one backbone update, one estimator update);
* start-up: wall time and peak RSS of ``python train.py total_frames=50`` (FetchReach) and of the import
  of ``ssrs_torchrl.train.loop``;
* checkpoints: bytes, write and verify + restore time of a Seaquest C51 + SSRS run after 2000 env steps
  (the ``paper_seaquest`` preset), next to what the replay buffer and the labelled store really hold,
  and that run's peak RSS.

Each tree's training jobs run in one worker process (imports paid once); the start-up and checkpoint
figures come from fresh processes. ``uptime``'s load average is printed beside every round.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README_BEGIN, README_END = "<!-- perf:begin (python benchmarks/perf.py --docs) -->", "<!-- perf:end -->"
PAGE = "docs/performance.md"  # the page whose tables --docs rewrites

#: evaluation as the presets run it: (name, overrides); the ``*_varied`` ones by a RAM-following policy
#: (see ``_ram_policy``)
EVAL = {
    "venture_dsac_paper": ["+experiment=paper_venture"],
    "hero_dsac_paper_varied": ["+experiment=paper_hero"],
    "seaquest_c51_paper_varied": ["+experiment=paper_seaquest"],
    "pointmaze_medium": ["+experiment=testbed_pointmaze_medium"],
    "fetch_ddpg": ["env=fetch_reach", "algo=ddpg"],
}

#: (name, env, algo, overrides at issue 10's settings / at the project defaults)
ISSUE = {
    "fetch_ddpg": ["env=fetch_reach", "algo=ddpg", "utd=1", "batch_size=256", "frames_per_batch=50"],
    "venture_c51": ["env=venture", "algo=c51", "algo.hidden_sizes=[512,512]", "utd=0.25", "batch_size=64",
                    "frames_per_batch=100"],
    "venture_dsac": ["env=venture", "algo=discrete_sac", "algo.hidden_sizes=[512,512]", "utd=0.25",
                     "batch_size=64", "frames_per_batch=100"],
}
DEFAULTS = {
    "fetch_ddpg": ["env=fetch_reach", "algo=ddpg"],
    "venture_c51": ["env=venture", "algo=c51"],
    "venture_dsac": ["env=venture", "algo=discrete_sac"],
}


def loadavg() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


# --------------------------------------------------------------------------------------------------------
# worker side: runs inside one tree (its checkout first on sys.path)
# --------------------------------------------------------------------------------------------------------

def _setup(tree: str) -> None:
    sys.path.insert(0, tree)
    os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")
    import warnings

    warnings.filterwarnings("ignore")


def _compose(tree: str, overrides: list[str]):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(str(Path(tree) / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


class _TimedCollector:
    """Wraps the trainer's collector: records when the loop asks for each batch (= when it finished the last)."""

    def __init__(self, inner, marks):
        self.inner, self.marks = inner, marks

    def __iter__(self):
        it = iter(self.inner)
        while True:
            self.marks.append((time.perf_counter(), time.process_time()))
            try:
                data = next(it)
            except StopIteration:
                return
            self.marks[-1] = (*self.marks[-1], data.numel())
            yield data

    def __getattr__(self, name):
        return getattr(self.inner, name)


def _phases(timeit) -> dict:
    """The loop's ``time/*`` timers so far: per-call ms, calls and total seconds of every phase that ran."""
    return {k: {"ms": v[0] * 1e3, "calls": v[2], "total_s": v[1]} for k, v in timeit._REG.items() if v[2]}


def job_train(tree: str, overrides: list[str], init: int, learn: int) -> dict:
    import torch

    from ssrs_torchrl.train import loop as trainer

    try:
        from torchrl._utils import timeit
        timeit.erase()
    except ImportError:  # pragma: no cover
        timeit = None
    cfg = _compose(tree, [*overrides, f"init_random_frames={init}", f"total_frames={init + learn}",
                          f"eval_every={10 * (init + learn)}", "eval_episodes=1", "env.eval_max_steps=200",
                          "progress=false", "logger=none", "checkpoint.every=0"])
    marks: list = []
    original = trainer.make_collector
    trainer.make_collector = lambda *a, **k: _TimedCollector(original(*a, **k), marks)
    try:
        with tempfile.TemporaryDirectory() as run_dir:
            torch.manual_seed(0)
            summary = trainer.train(cfg, run_dir)
    finally:
        trainer.make_collector = original
    # marks[i] = (time the loop asked for batch i, its size); the last entry: when the loop asked for more
    batches = [m for m in marks if len(m) == 3]  # (wall, cpu, size); a trailing (wall, cpu): the ask that ended it
    steps, first = 0, None
    for i, (_, _, n) in enumerate(batches):
        steps += n
        if first is None and steps >= max(init, int(cfg.batch_size)):  # the first batch with updates
            first = i
    last = len(batches) - 1  # its body evaluates: leave it out
    if first is None or first >= last:
        raise ValueError(f"{learn} learning steps after {init} random ones leave no batch to time; raise --learn")
    learn_steps = sum(n for *_, n in batches[first:last])
    wall = batches[last][0] - batches[first][0]
    cpu = batches[last][1] - batches[first][1]
    phases = {}
    if timeit is not None:
        phases = _phases(timeit)
    return {"train_fps": learn_steps / wall, "train_fps_cpu": learn_steps / cpu, "learn_steps": learn_steps,
            "updates": summary["updates"],
            "phases": phases}


def _ms(fn, n: int) -> float:
    """CPU milliseconds per call (process time: what other jobs on the cores take is not counted)."""
    fn()
    start = time.process_time()
    for _ in range(n):
        fn()
    return (time.process_time() - start) / n * 1e3


def job_components(tree: str, overrides: list[str], n: int) -> dict:
    """One buffer sample with and without the SSRS transforms, one backbone update, one estimator step."""
    import torch

    from ssrs_torchrl.algos import make_backbone, make_network_factory
    from ssrs_torchrl.envs import describe_env, make_env
    from ssrs_torchrl.train.loop import make_replay_buffer
    from ssrs_torchrl.train.shaping import make_shaping

    fetch = any(o == "env=fetch_reach" for o in overrides)
    cfg = _compose(tree, [*overrides, "shaping=ssrs", *(["env.norm_init_steps=200"] if fetch else [])])
    torch.set_num_threads(int(cfg.threads))
    env = make_env(cfg.env, seed=0)
    network = make_network_factory(cfg.model)
    backbone = make_backbone(env, cfg.algo, network)
    with torch.no_grad():  # as the collector does: what is stored carries no graph
        data = env.rollout(2000, backbone.explore_policy, break_when_any_done=False).reshape(-1)
    data["next", "reward"][::25] = 0.0 if cfg.env.base_reward != 0 else 1.0  # some labelled rows
    shaping = make_shaping(cfg.shaping, cfg.augment, describe_env(env), float(cfg.env.base_reward), network=network)
    shaping.observe(data)
    plain, ssrs = make_replay_buffer(cfg, []), make_replay_buffer(cfg, shaping.transforms())
    plain.extend(data)
    ssrs.extend(data)
    batch, est_batch = ssrs.sample(), ssrs.sample()  # the backbone's loss writes into its batch
    return {"sample_plain": _ms(plain.sample, n), "sample_ssrs": _ms(ssrs.sample, n),
            "backbone_update": _ms(lambda: backbone.update(batch), n),
            "estimator_update": _ms(lambda: shaping.update(est_batch, 0), n),  # step 0 is on every cadence
            "update_every": int(cfg.shaping.update_every)}


def _ram_policy(n_actions: int):
    """A deterministic policy whose action follows the RAM: varied episode lengths, as a trained policy's are
    (a fresh network's episodes on Atari all last alike, so copies that end early would not show)."""
    import torch
    from tensordict.nn import TensorDictModule

    def act(state):
        return torch.nn.functional.one_hot((state * 255).long().sum(-1) % n_actions, n_actions)

    return TensorDictModule(act, in_keys=["state"], out_keys=["action"])


def _count_env_steps(eval_env) -> list:
    """Count every step of the gym envs behind the eval env's copies (a vector env's or a SerialEnv's)."""
    from ssrs_torchrl.envs import gym_envs

    calls = []
    for gym_env in gym_envs(eval_env):
        def counted(action, _step=gym_env.step):
            calls.append(1)
            return _step(action)
        gym_env.step = counted
    return calls


def job_eval(tree: str, overrides: list[str], repeats: int, policy: str = "fresh") -> dict:
    """One evaluation as the training loop runs it (the run's eval env, its ``eval_episodes`` episodes of up to
    ``env.eval_max_steps`` steps) by the deterministic policy of a fresh run (``policy="fresh"``) or by
    :func:`_ram_policy` (``"varied"``): wall seconds, counted env steps, and the env steps the copies took."""
    import inspect

    from ssrs_torchrl.train import loop as trainer

    cfg = _compose(tree, [*overrides, "shaping=none"])
    with tempfile.TemporaryDirectory() as run_dir:
        run = trainer.make_run(cfg, run_dir)
        seeded = "seed" in inspect.signature(trainer.evaluate).parameters  # a tree from before batched evaluation
        kwargs = {"seed": int(cfg.seed)} if seeded else {}
        act = run.backbone.eval_policy if policy == "fresh" else _ram_policy(run.eval_env.action_spec.shape[-1])
        trainer.evaluate(run.eval_env, act, 1, 1, **kwargs)  # a SerialEnv starts its workers on first use
        calls = _count_env_steps(run.eval_env) if run.eval_env.batch_size else None
        walls, steps, taken = [], [], []
        for _ in range(repeats):
            before = len(calls) if calls is not None else 0
            start = time.perf_counter()
            _, rollout = trainer.evaluate(run.eval_env, act, int(cfg.eval_episodes), int(cfg.env.eval_max_steps),
                                          **kwargs)
            walls.append(time.perf_counter() - start)
            steps.append(rollout.numel())
            taken.append(len(calls) - before if calls is not None else rollout.numel())
    best = walls.index(min(walls))
    return {"eval_s": walls[best], "eval_steps": steps[best], "env_steps_taken": taken[best], "policy": policy,
            "episodes": int(cfg.eval_episodes),
            "at_once": int(run.eval_env.batch_size[0]) if run.eval_env.batch_size else 1}


def job_sb3(tree: str, init: int, learn: int) -> dict:
    """Stable-Baselines3's DDPG on FetchReach-v4 at the ``issue`` settings of ``fetch_ddpg`` (256² networks, batch
    256, 50 env steps then 50 updates, γ 0.98, τ 0.005, lr 1e-3, Gaussian noise 0.2, ``MultiInputPolicy`` on the
    dict observation): env steps per second of its learning phase, wall and CPU, as ``job_train`` measures ours."""
    import gymnasium as gym
    import gymnasium_robotics
    import numpy as np
    import stable_baselines3
    import torch
    from stable_baselines3 import DDPG
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise

    torch.set_num_threads(1)
    gym.register_envs(gymnasium_robotics)
    env = gym.make("FetchReach-v4")
    n = env.action_space.shape[0]
    marks: dict = {}

    class Clock(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps == init:  # the learning phase starts with the next step
                marks["start"] = (time.perf_counter(), time.process_time())
            return True

    model = DDPG("MultiInputPolicy", env, learning_rate=1e-3, learning_starts=init, batch_size=256, tau=0.005,
                 gamma=0.98, train_freq=(50, "step"), gradient_steps=50, seed=0, device="cpu",
                 action_noise=NormalActionNoise(np.zeros(n), 0.2 * np.ones(n)), policy_kwargs={"net_arch": [256, 256]})
    model.learn(init + learn, callback=Clock())
    wall, cpu = time.perf_counter() - marks["start"][0], time.process_time() - marks["start"][1]
    return {"train_fps": learn / wall, "train_fps_cpu": learn / cpu, "version": stable_baselines3.__version__}


#: the paper's Atari run the projection is for
PROJECT = {"preset": "+experiment=paper_venture", "total": 250_000}


def job_project(tree: str, steps: int) -> dict:
    """The paper's Venture run (discrete SAC + SSRS, ``paper_venture``) for its first ``steps`` env steps, as the
    training loop runs it (evaluations, checkpoints, loggers off): wall time and the loop's ``time/*`` phases,
    which :func:`project` scales to the full run."""
    import torch
    from torchrl._utils import timeit

    from ssrs_torchrl.train import loop as trainer

    timeit.erase()
    cfg = _compose(tree, [PROJECT["preset"], f"total_frames={steps}", "progress=false", "logger=none"])
    with tempfile.TemporaryDirectory() as run_dir:
        torch.manual_seed(0)
        start = time.perf_counter()
        summary = trainer.train(cfg, run_dir)
        wall = time.perf_counter() - start
    phases = _phases(timeit)
    per_eval = [h["eval/episode_steps"] * int(cfg.eval_episodes) for h in summary["eval_history"]
                if "eval/episode_steps" in h]  # (a tree from before it was logged has none)
    return {"steps": steps, "wall_s": wall, "updates": summary["updates"], "phases": phases,
            "eval_env_steps": sum(per_eval) / len(per_eval) if per_eval else None,
            "raw_env_step_ms": _raw_env_step_ms("venture", 3000),
            "init": int(cfg.init_random_frames), "utd": float(cfg.utd), "frames_per_batch": int(cfg.frames_per_batch),
            "eval_every": int(cfg.eval_every), "checkpoint_every": int(cfg.checkpoint.every),
            "update_every": int(cfg.shaping.update_every)}


def project(r: dict, total: int = PROJECT["total"]) -> dict:
    """Scale a measured :func:`job_project` run to ``total`` env steps: the phases per collected batch (collect,
    extend) by the batches, those per update (backbone update, sample, estimator update) by the updates, the
    evaluations and checkpoints by their count, what no timer covers pro rata to env steps. ``sample`` includes
    ``relabel``. Evaluations at a short run's early policy may end sooner than a trained one's."""
    ph = {k.replace(" ", "_"): v for k, v in r["phases"].items()}
    updates = (total - r["init"]) * r["utd"]
    per_call = {"collect": total / r["frames_per_batch"], "extend": total / r["frames_per_batch"],
                "eval": -(-total // r["eval_every"]),
                "checkpoint": total // r["checkpoint_every"] if r["checkpoint_every"] else 0}
    out = {name: ph[name]["ms"] / 1e3 * n for name, n in per_call.items() if name in ph}
    for name in ("backbone_update", "sample", "estimator_update"):
        if name in ph:
            out[name] = ph[name]["total_s"] * updates / max(r["updates"], 1)
    timed = sum(ph[name]["total_s"] for name in out)
    out["other"] = max(r["wall_s"] - timed, 0.0) * total / r["steps"]
    out["total"] = sum(out.values())
    out["eval_share"] = out.get("eval", 0.0) / out["total"]
    return out


# ---- the floor: raw env + bare-PyTorch updates ------------------------------------------------------------

def _mlp(i, hidden, o):
    import torch.nn as nn

    layers, d = [], i
    for h in hidden:
        layers += [nn.Linear(d, h), nn.ReLU()]
        d = h
    return nn.Sequential(*layers, nn.Linear(d, o))


def _raw_env_step_ms(env_name: str, n: int) -> float:
    import gymnasium as gym
    import numpy as np

    if env_name == "fetch_reach":
        import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)
        env = gym.make("FetchReach-v4")
    else:
        import ale_py

        gym.register_envs(ale_py)
        env = gym.make("ALE/Venture-v5", obs_type="ram", frameskip=4, repeat_action_probability=0.25)
    env.reset(seed=0)
    env.action_space.seed(0)
    np.random.seed(0)
    start = time.process_time()
    for _ in range(n):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    return (time.process_time() - start) / n * 1e3


def _adam(params, lr):
    """The floor's optimiser: PyTorch's fastest Adam on CPU (the fused kernel), as the project's learners use."""
    import torch

    return torch.optim.Adam(params, lr, fused=True)


def _bare_update_ms(algo: str, hidden: list[int], batch: int, n: int) -> float:
    import copy

    import torch
    import torch.nn.functional as F

    torch.manual_seed(0)
    gamma, tau = 0.99, 0.005
    if algo == "ddpg":
        obs, act = 16, 4
        actor, critic = _mlp(obs, hidden, act), _mlp(obs + act, hidden, 1)
        actor_t, critic_t = copy.deepcopy(actor), copy.deepcopy(critic)
        opt_a, opt_c = _adam(actor.parameters(), 1e-3), _adam(critic.parameters(), 1e-3)
        params, targets = [*actor.parameters(), *critic.parameters()], [*actor_t.parameters(), *critic_t.parameters()]

        def update():
            s, a, r, s2 = torch.randn(batch, obs), torch.rand(batch, act) * 2 - 1, torch.randn(batch, 1), torch.randn(batch, obs)
            d = torch.zeros(batch, 1)
            with torch.no_grad():
                y = r + gamma * (1 - d) * critic_t(torch.cat([s2, actor_t(s2).tanh()], -1))
            loss_c = F.mse_loss(critic(torch.cat([s, a], -1)), y)
            critic.requires_grad_(False)  # the actor's term moves the actor only, as in DDPGLoss
            loss_a = -critic(torch.cat([s, actor(s).tanh()], -1)).mean()
            critic.requires_grad_(True)
            opt_a.zero_grad()
            opt_c.zero_grad()
            (loss_c + loss_a).backward()
            opt_a.step()
            opt_c.step()
            with torch.no_grad():
                torch._foreach_lerp_(targets, params, tau)
    elif algo == "c51":
        obs, n_act, atoms = 128, 18, 51
        net = _mlp(obs, hidden, atoms * n_act)
        net_t = copy.deepcopy(net)
        opt = _adam(net.parameters(), 1e-4)
        support = torch.linspace(-10, 10, atoms)
        dz = support[1] - support[0]

        def update():
            s, s2 = torch.rand(batch, obs), torch.rand(batch, obs)
            a, r, d = torch.randint(n_act, (batch,)), torch.randn(batch).sign(), torch.zeros(batch)
            with torch.no_grad():  # double Q, as DistributionalDQNLoss: the online net picks, the target scores
                a2 = (net(s2).view(batch, atoms, n_act).softmax(1) * support[:, None]).sum(1).argmax(-1)
                p2 = net_t(s2).view(batch, atoms, n_act).softmax(1)[torch.arange(batch), :, a2]
                tz = (r[:, None] + gamma * (1 - d[:, None]) * support).clamp(-10, 10)
                b = (tz + 10) / dz
                lo, hi = b.floor().long().clamp(0, atoms - 1), b.ceil().long().clamp(0, atoms - 1)
                m = torch.zeros(batch, atoms)
                m.scatter_add_(1, lo, p2 * (hi.float() - b + (lo == hi).float()))
                m.scatter_add_(1, hi, p2 * (b - lo.float()))
            logp = net(s).view(batch, atoms, n_act).log_softmax(1)[torch.arange(batch), :, a]
            loss = -(m * logp).sum(-1).mean()
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), 10.0)
            opt.step()
    elif algo == "discrete_sac":
        obs, n_act = 128, 18
        actor, q1, q2 = _mlp(obs, hidden, n_act), _mlp(obs, hidden, n_act), _mlp(obs, hidden, n_act)
        q1_t, q2_t = copy.deepcopy(q1), copy.deepcopy(q2)
        log_alpha = torch.zeros((), requires_grad=True)
        params = [*actor.parameters(), *q1.parameters(), *q2.parameters(), log_alpha]
        opt = _adam(params, 3e-4)
        qp, qt = [*q1.parameters(), *q2.parameters()], [*q1_t.parameters(), *q2_t.parameters()]
        target_entropy = 0.5 * torch.log(torch.tensor(float(n_act)))

        def update():
            s, s2 = torch.rand(batch, obs), torch.rand(batch, obs)
            a, r, d = torch.randint(n_act, (batch,)), torch.randn(batch).sign(), torch.zeros(batch)
            alpha = log_alpha.exp()
            with torch.no_grad():
                logp2 = actor(s2).log_softmax(-1)
                v2 = (logp2.exp() * (torch.min(q1_t(s2), q2_t(s2)) - alpha * logp2)).sum(-1)
                y = r + gamma * (1 - d) * v2
            idx = torch.arange(batch)
            loss_q = F.mse_loss(q1(s)[idx, a], y) + F.mse_loss(q2(s)[idx, a], y)
            logp = actor(s).log_softmax(-1)
            with torch.no_grad():
                qmin = torch.min(q1(s), q2(s))
            loss_pi = (logp.exp() * (alpha.detach() * logp - qmin)).sum(-1).mean()
            loss_alpha = -(log_alpha * ((logp.exp() * logp).sum(-1).detach() + target_entropy)).mean()
            opt.zero_grad()
            (loss_q + loss_pi + loss_alpha).backward()
            torch.nn.utils.clip_grad_norm_(params, 10.0)
            opt.step()
            with torch.no_grad():
                torch._foreach_lerp_(qt, qp, tau)
    else:
        raise ValueError(algo)
    return _ms(update, n)


def job_floor(tree: str, overrides: list[str], n: int) -> dict:
    import torch

    cfg = _compose(tree, overrides)
    torch.set_num_threads(int(cfg.threads))
    env_ms = _raw_env_step_ms(cfg.env.name, max(200, 4 * n))
    upd_ms = _bare_update_ms(cfg.algo.name, list(cfg.algo.hidden_sizes), int(cfg.batch_size), n)
    utd = float(cfg.utd)
    collect_ms = _torchrl_collect_ms(cfg, max(500, 4 * n))
    return {"env_step_ms": env_ms, "update_ms": upd_ms, "utd": utd, "floor_fps": 1e3 / (env_ms + utd * upd_ms),
            "torchrl_collect_ms": collect_ms,
            # the best share of the floor any loop that collects through torchrl could reach, with bare updates
            "torchrl_env_ceiling": (env_ms + utd * upd_ms) / (collect_ms + utd * upd_ms)}


def _torchrl_collect_ms(cfg, steps: int) -> float:
    """CPU ms per env step of the project's env (its transforms) collected by torchrl's ``Collector`` with
    the backbone's exploration policy: the env side of the training loop, without any learning."""
    from ssrs_torchrl.algos import make_backbone, make_network_factory
    from ssrs_torchrl.envs import make_env
    from ssrs_torchrl.train.loop import make_collector

    env = make_env(cfg.env, seed=0)
    backbone = make_backbone(env, cfg.algo, make_network_factory(cfg.model))
    per_batch = int(cfg.frames_per_batch)
    policy = getattr(backbone, "collect_policy", backbone.explore_policy)  # a tree from before collect_policy
    collector = make_collector(cfg, env, policy, per_batch * (1 + max(2, steps // per_batch)), 0)
    batches = iter(collector)
    next(batches)  # warm-up
    start, n = time.process_time(), 0
    for data in batches:
        n += data.numel()
    collector.shutdown()
    return (time.process_time() - start) / n * 1e3


JOBS = {"train": job_train, "components": job_components, "floor": job_floor, "eval": job_eval, "sb3": job_sb3,
        "project": job_project}


def worker(tree: str) -> None:
    """Serve jobs (one JSON object per stdin line) until stdin closes; answer one JSON line each."""
    _setup(tree)
    out = sys.stdout
    sys.stdout = sys.stderr  # library prints must not garble the answers
    for line in sys.stdin:
        job = json.loads(line)
        result = JOBS[job.pop("kind")](tree, **job)
        out.write(json.dumps(result) + "\n")
        out.flush()
    import resource

    out.write(json.dumps({"peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}) + "\n")
    out.flush()


def job_checkpoint(tree: str, steps: int) -> dict:
    """Seaquest C51 + SSRS for ``steps`` env steps, then its checkpoint: bytes, write, verify + restore."""
    import torch
    from torchrl.checkpoint import CheckpointRotation

    from ssrs_torchrl.train import loop as trainer
    from ssrs_torchrl.train.checkpointing import load_latest_good, save_checkpoint

    cfg = _compose(tree, ["+experiment=paper_seaquest", f"total_frames={steps}", f"eval_every={10 * steps}",
                          "eval_episodes=1", "env.eval_max_steps=200", "progress=false", "logger=none",
                          "checkpoint.every=0"])
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / "run"
        trainer.train(cfg, run_dir)
        saved = sorted((run_dir / "checkpoints").glob("*"))[-1]
        size = sum(p.stat().st_size for p in saved.rglob("*") if p.is_file())
        parts = {}
        for p in (saved / "components").iterdir():  # components/0008-replay_buffer, ...
            if p.is_dir():
                parts[p.name.split("-", 1)[-1]] = sum(q.stat().st_size for q in p.rglob("*") if q.is_file())
        run = trainer.make_run(cfg, run_dir)  # fresh objects, restored from that checkpoint
        start = time.perf_counter()
        load_latest_good(run.rotation, run.checkpoint)
        restore = time.perf_counter() - start
        rotation = CheckpointRotation(Path(tmp) / "again", keep_last=1)
        start = time.perf_counter()
        save_checkpoint(rotation, run.checkpoint, step=steps, metadata={"best_eval_return": 0.0})
        write = time.perf_counter() - start
        need = {"replay_buffer": _needed_bytes(run.rb, ["state", "action", ("next", "state"), ("next", "reward"),
                                                        ("next", "done"), ("next", "terminated")])}
        store = getattr(run.shaping, "labelled", None)
        if store is not None:
            need["labelled_store"] = _needed_bytes(store, ["state", "action", ("next", "state"), ("next", "reward")])
        params = sum(t.numel() * t.element_size() for t in run.backbone.loss.state_dict().values()
                     if isinstance(t, torch.Tensor))
        return {"bytes": size, "parts": parts, "needed": need, "param_bytes": params, "write_s": write,
                "restore_s": restore, "rb_rows": len(run.rb), "store_rows": len(store) if store is not None else 0}


def _needed_bytes(rb, keys) -> int:
    """Bytes of the filled rows of ``rb`` over the keys a reader of it really needs."""
    n = len(rb)
    if not n:
        return 0
    row = rb.storage.get(slice(0, 1))
    return n * sum(row.get(k).numel() * row.get(k).element_size() for k in keys if k in row.keys(True))


def job_startup_import(tree: str) -> dict:
    start = time.perf_counter()
    import ssrs_torchrl.train.loop  # noqa: F401

    return {"import_s": time.perf_counter() - start}


def one_shot(tree: str, kind: str, **kwargs) -> None:
    _setup(tree)
    out = sys.stdout
    sys.stdout = sys.stderr
    fn = {"checkpoint": job_checkpoint, "import": job_startup_import}[kind]
    out.write(json.dumps(fn(tree, **kwargs)) + "\n")


# --------------------------------------------------------------------------------------------------------
# driver side
# --------------------------------------------------------------------------------------------------------

def _env(tree: str) -> dict:
    env = {**os.environ, "PYTHONWARNINGS": "ignore", "RL_LOGGING_LEVEL": "WARNING"}
    env["PYTHONPATH"] = os.pathsep.join([tree, env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def run_measured(argv, cwd, env) -> tuple[float, float, str]:
    """Run a process to its end: its wall time, its own peak RSS (MiB, from ``os.wait4``) and its stdout."""
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(argv, cwd=cwd, env=env, stdout=out, stderr=err, text=True)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - start
        out.seek(0)
        err.seek(0)
        text, errtext = out.read(), err.read()
    if proc.returncode:
        raise RuntimeError(f"{' '.join(map(str, argv))} failed:\n{errtext[-3000:]}")
    return wall, usage.ru_maxrss / 1024, text


class Worker:
    def __init__(self, tree: str):
        self.tree = tree
        self.proc = subprocess.Popen([sys.executable, __file__, "--worker", "--tree", tree], cwd=tree, env=_env(tree),
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def __call__(self, **job) -> dict:
        self.proc.stdin.write(json.dumps(job) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"worker for {self.tree} died on {job}")
        return json.loads(line)

    def close(self) -> dict:
        self.proc.stdin.close()
        line = self.proc.stdout.readline()
        self.proc.wait()
        return json.loads(line) if line else {}


def label(tree: str, trees: list[str]) -> str:
    return "this tree" if tree == trees[0] else f"tree {trees.index(tree)} ({Path(tree).name})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smoke", action="store_true", help="a tiny budget: every part runs, figures are noise")
    parser.add_argument("--rounds", type=int, default=None, help="interleaved rounds (default 2; smoke 1)")
    parser.add_argument("--learn", type=int, default=None, help="learning-phase env steps per DDPG run (default 1000)")
    parser.add_argument("--tree", action="append", default=[], help="another checkout to measure beside this one")
    parser.add_argument("--only", default=None, help="comma-separated configurations (fetch_ddpg, venture_c51, venture_dsac)")
    parser.add_argument("--settings", default="issue,defaults", help="issue, defaults or both")
    parser.add_argument("--skip", default="",
                        help="parts to skip (comma-separated): train, floor, components, eval, startup, checkpoint")
    parser.add_argument("--sb3", default=None, metavar="PATH",
                        help="also time Stable-Baselines3's DDPG at fetch_ddpg's issue settings, every round "
                             "(PATH: where stable_baselines3 is installed, e.g. pip install --target PATH "
                             "--no-deps stable-baselines3; '' if it is importable already)")
    parser.add_argument("--project", type=int, default=None, metavar="STEPS",
                        help="only project the paper's 250k Venture run from STEPS env steps of it, two runs side "
                             "by side (this tree and the first --tree, or two of this tree), swapped each round")
    parser.add_argument("--markdown", action="store_true", help="print the performance tables")
    parser.add_argument("--docs", "--readme", dest="readme", action="store_true",
                        help="rewrite the tables between docs/performance.md's markers (--readme: its former name)")
    parser.add_argument("--json", default=None, help="write every figure to this file")
    parser.add_argument("--from-json", default=None,
                        help="measure nothing: print / write the performance tables of a saved --json")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--one-shot", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--kwargs", default="{}", help=argparse.SUPPRESS)
    args = parser.parse_args()
    tree = str(Path(args.tree[0]).resolve()) if args.tree and (args.worker or args.one_shot) else str(ROOT)
    if args.worker:
        return worker(tree)
    if args.one_shot:
        return one_shot(tree, args.one_shot, **json.loads(args.kwargs))

    if args.from_json:
        return report(json.loads(Path(args.from_json).read_text()), args)
    trees = [str(ROOT)] + [str(Path(t).resolve()) for t in args.tree]
    if args.sb3:
        os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [args.sb3, os.environ.get("PYTHONPATH", "")]))
    if args.project:
        return project_side_by_side(trees, args.project, args.rounds or 1, args)
    rounds = args.rounds or (1 if args.smoke else 2)
    learn = args.learn or (100 if args.smoke else 1000)
    init = 300 if args.smoke else 1000  # >= every batch_size: learning starts right after
    n_comp = 5 if args.smoke else 50
    skip = set(filter(None, args.skip.split(",")))
    names = args.only.split(",") if args.only else list(ISSUE)
    settings = args.settings.split(",")
    configs = [(s, n, (ISSUE if s == "issue" else DEFAULTS)[n]) for s in settings for n in names]
    if args.smoke:
        configs = configs[:1] + [c for c in configs if c[1] == "venture_c51"][:1]
    results: dict = {"trees": trees, "rounds": rounds, "learn": learn, "init": init, "smoke": args.smoke,
                     "train": [], "floor": {}, "components": [], "startup": [], "checkpoint": [], "rss": {}}
    say = lambda *a: print(*a, flush=True)  # noqa: E731
    say(f"# perf: {len(trees)} tree(s), {rounds} round(s), learning phase {learn} env steps "
        f"(x4 on Venture at utd 0.25), load {loadavg()}")

    workers = {t: Worker(t) for t in trees} if not {"train", "floor", "components", "eval"} <= skip else {}
    try:
        def floor(r):
            for setting, name, ov in configs:
                key = f"{setting}/{name}"
                f = workers[trees[0]](kind="floor", overrides=ov, n=n_comp)
                f.update(round=r, load=loadavg())
                results["floor"].setdefault(key, []).append(f)
                say(f"round {r} floor {key:<22} env {f['env_step_ms']:6.2f} ms/step  update {f['update_ms']:6.2f} ms  "
                    f"utd {f['utd']:.2f}  -> {f['floor_fps']:6.1f} env steps/s; torchrl collect "
                    f"{f['torchrl_collect_ms']:5.2f} ms/step (ceiling {f['torchrl_env_ceiling']:.2f})   load {f['load']}")
        if "components" not in skip:
            for _, name, ov in [c for c in configs if c[0] == "issue"] or configs:
                for t in trees:
                    c = workers[t](kind="components", overrides=ov, n=n_comp)
                    c.update(config=name, tree=label(t, trees), load=loadavg())
                    results["components"].append(c)
                    say(f"components {name:<13} {c['tree']:<14} sample {c['sample_plain']:5.2f} ms plain / "
                        f"{c['sample_ssrs']:5.2f} ms ssrs   backbone {c['backbone_update']:6.2f} ms   estimator "
                        f"{c['estimator_update']:6.2f} ms every {c['update_every']}   load {c['load']}")
        for r in range(rounds):
            if "floor" not in skip:
                floor(r)
            if "train" in skip:
                continue
            for setting, name, ov in configs:
                scale = 4 if name.startswith("venture") and "utd=0.25" in ov else 1
                order = [(s, t) for s in ("none", "ssrs") for t in trees]
                for shaping, t in (order if r % 2 == 0 else order[::-1]):  # ABBA: drifts in load cancel
                    res = workers[t](kind="train", overrides=[*ov, f"shaping={shaping}"], init=init,
                                     learn=learn * scale)
                    res.update(round=r, setting=setting, config=name, shaping=shaping, tree=label(t, trees),
                               load=loadavg())
                    results["train"].append(res)
                    if args.json:  # as it goes: a crash later keeps what was measured
                        Path(args.json).write_text(json.dumps(results, indent=1))
                    say(f"round {r} {setting:<8} {name:<13} {shaping:<4} {res['tree']:<14} train_fps "
                        f"{res['train_fps']:6.1f} (per CPU second {res['train_fps_cpu']:6.1f})   load {res['load']}")
                if args.sb3 is not None and (setting, name) == ("issue", "fetch_ddpg"):
                    res = workers[trees[0]](kind="sb3", init=init, learn=learn)
                    res.update(round=r, load=loadavg())
                    results.setdefault("sb3", []).append(res)
                    say(f"round {r} {setting:<8} {name:<13} SB3 {res['version']:<10} train_fps {res['train_fps']:6.1f} "
                        f"(per CPU second {res['train_fps_cpu']:6.1f})   load {res['load']}")
        if "eval" not in skip:
            for r in range(rounds):
                for name, ov in (list(EVAL.items())[:1] if args.smoke else EVAL.items()):
                    for t in (trees if r % 2 == 0 else trees[::-1]):
                        e = workers[t](kind="eval", overrides=ov, repeats=1 if args.smoke else 2,
                                       policy="varied" if name.endswith("_varied") else "fresh")
                        e.update(round=r, config=name, tree=label(t, trees), load=loadavg())
                        results.setdefault("eval", []).append(e)
                        say(f"round {r} eval {name:<19} {e['tree']:<14} {e['eval_s']:6.2f} s per evaluation: "
                            f"{e['episodes']} episodes ({e['at_once']} at once), {e['eval_steps']} env steps counted, "
                            f"{e['env_steps_taken']} taken, {1e3 * e['eval_s'] / e['eval_steps']:.2f} ms per "
                            f"counted step   load {e['load']}")
        for t, w in workers.items():
            results["rss"][label(t, trees)] = w.close().get("peak_rss_mb")
        workers = {}
        if "startup" not in skip:
            for _ in range(rounds):
                for t in trees:
                    with tempfile.TemporaryDirectory() as tmp:
                        # cold: an empty observation-statistics cache (a first run); warm: the same env and
                        # seed again (a rerun, a sweep's next shaping). A tree without the cache pays both.
                        env = {**_env(t), "SSRS_TORCHRL_CACHE": f"{tmp}/cache"}
                        _, _, out = run_measured([sys.executable, __file__, "--one-shot", "import", "--tree", t], t, env)
                        import_s = json.loads(out.strip().splitlines()[-1])["import_s"]
                        for cache in ("cold", "warm"):
                            argv = [sys.executable, "train.py", "total_frames=50", "progress=false", "logger=none",
                                    f"hydra.run.dir={tmp}/run_{cache}"]
                            wall, rss, _ = run_measured(argv, t, env)
                            res = {"tree": label(t, trees), "cache": cache, "wall_s": wall, "peak_rss_mb": rss,
                                   "import_s": import_s, "load": loadavg()}
                            results["startup"].append(res)
                            say(f"startup {res['tree']:<14} ({cache}) train.py total_frames=50: {wall:5.1f} s, peak RSS "
                                f"{rss:5.0f} MiB; import ssrs_torchrl.train.loop {import_s:4.1f} s   load {res['load']}")
        if "checkpoint" not in skip:
            steps = 300 if args.smoke else 2000
            for t in trees:
                wall, rss, out = run_measured([sys.executable, __file__, "--one-shot", "checkpoint", "--tree", t,
                                               "--kwargs", json.dumps({"steps": steps})], t, _env(t))
                res = json.loads(out.strip().splitlines()[-1])
                res.update(tree=label(t, trees), peak_rss_mb=rss, steps=steps, load=loadavg())
                results["checkpoint"].append(res)
                need = sum(res["needed"].values())
                stored = sum(v for k, v in res["parts"].items() if k in ("replay_buffer", "labelled_store"))
                say(f"checkpoint {res['tree']:<14} Seaquest C51+SSRS {steps} steps: {res['bytes'] / 1e6:7.1f} MB "
                    f"(buffer + store {stored / 1e6:.1f} MB, they need {need / 1e6:.1f} MB: {stored / max(need, 1):.2f}x), "
                    f"write {res['write_s']:.2f} s, verify + restore {res['restore_s']:.2f} s, peak RSS {rss:.0f} MiB   "
                    f"load {res['load']}")
    finally:
        for w in workers.values():
            w.proc.kill()
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    report(results, args)


def project_side_by_side(trees: list[str], steps: int, rounds: int, args) -> None:
    """The ``--project`` mode: per round, two paper-Venture runs of ``steps`` env steps at once on the two cores
    (the pair of trees, swapped every round), each projected to the full 250k run by :func:`project`."""
    from concurrent.futures import ThreadPoolExecutor

    pair = (trees + trees)[:2]
    results = {"trees": trees, "steps": steps, "project": []}
    for r in range(rounds):
        order = pair if r % 2 == 0 else pair[::-1]
        workers = [Worker(t) for t in order]
        try:
            with ThreadPoolExecutor(2) as pool:
                runs = list(pool.map(lambda w: w(kind="project", steps=steps), workers))
        finally:
            for w in workers:
                w.close()
        for t, run in zip(order, runs):
            proj = project(run)
            results["project"].append({"round": r, "tree": label(t, trees), "run": run, "projection": proj,
                                       "load": loadavg()})
            phases = ", ".join(f"{k} {v:.0f} s" for k, v in proj.items() if k not in ("total", "eval_share"))
            floor = ""
            if run.get("eval_env_steps"):  # the emulator's own share: what no evaluation code can take away
                ms = run["phases"]["eval"]["ms"] / run["eval_env_steps"]
                floor = (f"; an evaluation plays {run['eval_env_steps']:.0f} env steps, {ms:.2f} ms each, the raw "
                         f"ALE step {run['raw_env_step_ms']:.2f} ms")
            print(f"round {r} {label(t, trees):<14} {steps} steps in {run['wall_s']:.0f} s -> 250k run "
                  f"{proj['total'] / 60:.1f} min, evaluation {100 * proj['eval_share']:.1f} % ({phases}{floor})   "
                  f"load {loadavg()}", flush=True)
            for every in {10_000, 25_000} - {run["eval_every"]}:  # the same measured costs, evaluated more or less often
                alt = project({**run, "eval_every": every})
                print(f"    with eval_every={every}: {alt['total'] / 60:.1f} min, evaluation {100 * alt['eval_share']:.1f} %")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))


def markdown_projection(res: dict) -> str:
    """The ``--project`` sitting as a table: per run, the measured steps and wall time and the projected phases."""
    names = [k for k in res["project"][0]["projection"] if k not in ("total", "eval_share")]
    lines = [f"`perf.py --project {res['steps']}`: two runs side by side, projected to 250k env steps (seconds).", "",
             "| round | tree | measured | " + " | ".join(names) + " | total | evaluation share |",
             "|---|---|---|" + "---|" * (len(names) + 2)]
    for x in res["project"]:
        p = x["projection"]
        lines.append(f"| {x['round']} | {x['tree']} | {x['run']['steps']} steps, {x['run']['wall_s']:.0f} s | "
                     + " | ".join(f"{p.get(k, 0):.0f}" for k in names)
                     + f" | {p['total']:.0f} ({p['total'] / 60:.1f} min) | {100 * p['eval_share']:.1f} % |")
    return "\n".join(lines)


def report(results: dict, args) -> None:
    md = markdown(results)
    if args.markdown or args.readme:
        print(md)
    if args.readme:
        readme = ROOT / PAGE
        text = readme.read_text()
        if README_BEGIN not in text:
            raise SystemExit(f"{PAGE} has no {README_BEGIN!r} marker")
        head, rest = text.split(README_BEGIN, 1)
        tail = rest.split(README_END, 1)[1]
        readme.write_text(f"{head}{README_BEGIN}\n{md}\n{README_END}{tail}")
        print(f"{PAGE} performance tables rewritten")


def _mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else float("nan")


def _median(xs):
    xs = sorted(x for x in xs if x is not None)
    if not xs:
        return float("nan")
    mid = len(xs) // 2
    return xs[mid] if len(xs) % 2 else (xs[mid - 1] + xs[mid]) / 2


def markdown(res: dict) -> str:
    if "project" in res:
        return markdown_projection(res)
    trees = sorted({r["tree"] for r in res["train"] + res["startup"] + res["checkpoint"]},
                   key=lambda t: t != "this tree")
    lines = [f"Measured by `python benchmarks/perf.py` ({res['rounds']} interleaved rounds, 1 torch thread, "
             f"learning phase {res['learn']} env steps per DDPG run and 4× that on Venture, after "
             f"{res['init']} random steps{'; SMOKE budget: the figures are noise' if res['smoke'] else ''})."]
    if res["train"]:
        lines += ["", "| setting | config | tree | floor | none | ssrs | ssrs / none | none / floor | ssrs / floor | "
                  "torchrl env ceiling | none, ssrs (wall) | ssrs / none (wall) | load (1 min) |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        keys = []
        for r in res["train"]:
            k = (r["setting"], r["config"], r["tree"])
            if k not in keys:
                keys.append(k)
        for setting, config, tree in keys:
            rows = [r for r in res["train"] if (r["setting"], r["config"], r["tree"]) == (setting, config, tree)]
            def fps(shaping, key, rows=rows):
                return _median([r.get(key) for r in rows if r["shaping"] == shaping])

            def ratio(key, rows=rows):
                by_round = {}
                for r in rows:
                    by_round.setdefault(r["round"], {})[r["shaping"]] = r.get(key)
                return _median([v["ssrs"] / v["none"] for v in by_round.values() if len(v) == 2 and None not in v.values()])

            cpu = "train_fps_cpu" if all("train_fps_cpu" in r for r in rows) else "train_fps"
            none, ssrs = fps("none", cpu), fps("ssrs", cpu)
            fl = res["floor"].get(f"{setting}/{config}", [])
            fl = fl if isinstance(fl, list) else [fl]
            floor = _median([f["floor_fps"] for f in fl])
            ceiling = _median([f["torchrl_env_ceiling"] for f in fl if "torchrl_env_ceiling" in f])
            load = ", ".join(sorted({r["load"].split()[0] for r in rows}))
            lines.append(f"| {setting} | {config} | {tree} | {floor:.1f} | {none:.1f} | {ssrs:.1f} | {ratio(cpu):.2f} | "
                         f"{none / floor:.2f} | {ssrs / floor:.2f} | "
                         f"{'–' if ceiling != ceiling else f'{ceiling:.2f}'} | {fps('none', 'train_fps'):.1f}, "
                         f"{fps('ssrs', 'train_fps'):.1f} | {ratio('train_fps'):.2f} | {load} |")
        lines += ["", "env steps per CPU second of the training process in its learning phase (what the shared cores' "
                  "other jobs take is not counted; the wall-clock figures beside them are), median over rounds; "
                  "ssrs / none: the median of each round's ratio; floor = raw gymnasium env + bare-PyTorch updates "
                  "of the same networks on random tensors at the same updates per env step, CPU time, measured in "
                  "every round; torchrl env ceiling: the floor's share left when the env side is the project's env "
                  "collected by torchrl's `Collector` with the exploration policy (the updates still bare), i.e. "
                  "the best `none / floor` a torchrl loop could reach; load: `uptime`'s 1-minute averages seen "
                  "after the runs."]
    if res.get("sb3"):
        ours = [r for r in res["train"] if (r["setting"], r["config"], r["shaping"], r["tree"])
                == ("issue", "fetch_ddpg", "none", "this tree")]
        sb3 = _median([r["train_fps"] for r in res["sb3"]])
        mine = _median([r["train_fps"] for r in ours])
        per_round = _median([o["train_fps"] / b["train_fps"] for o in ours for b in res["sb3"] if o["round"] == b["round"]])
        lines += ["", "| DDPG / FetchReach (issue settings), wall env steps/s | SB3 " + res["sb3"][0]["version"]
                  + " | ours, plain | ours / SB3 (median of rounds) |", "|---|---|---|---|",
                  f"| learning phase | {sb3:.1f} | {mine:.1f} | {per_round:.2f} |"]
    phase_rows = [r for r in res["train"] if r["phases"] and r["tree"] == "this tree"]
    if phase_rows:
        lines += ["", "| setting | config | shaping | " + " | ".join(PHASES) + " |", "|---|---|---|" + "---|" * len(PHASES)]
        seen = []
        for r in phase_rows:
            k = (r["setting"], r["config"], r["shaping"])
            if k in seen:
                continue
            seen.append(k)
            same = [x for x in phase_rows if (x["setting"], x["config"], x["shaping"]) == k]
            cells = []
            for p in PHASES:
                get = lambda x, f, p=p: x["phases"].get(p, x["phases"].get(p.replace("_", " "), {})).get(f)  # noqa: E731
                ms = _mean([get(x, "ms") for x in same])
                calls = _mean([get(x, "calls") for x in same])
                cells.append("–" if ms != ms else f"{ms:.2f} ms × {calls:.0f}")
            lines.append(f"| {k[0]} | {k[1]} | {k[2]} | " + " | ".join(cells) + " |")
        lines += ["", "per-call time × calls of the loop's `time/*` timers over the whole run (random phase included; "
                  "`sample` includes `relabel`)."]
    if res["components"]:
        lines += ["", "| config | tree | sample, plain | sample, ssrs transforms | backbone update "
                  "| estimator update (every K) |",
                  "|---|---|---|---|---|---|"]
        for c in res["components"]:
            lines.append(f"| {c['config']} | {c['tree']} | {c['sample_plain']:.2f} ms | {c['sample_ssrs']:.2f} ms | "
                         f"{c['backbone_update']:.2f} ms | {c['estimator_update']:.2f} ms (K={c['update_every']}) |")
    if res["startup"]:
        lines += ["", "| tree | `python train.py total_frames=50`, first run | again (cached observation statistics) "
                  "| of it, `import ssrs_torchrl.train.loop` | peak RSS |", "|---|---|---|---|---|"]
        for t in trees:
            rows = [r for r in res["startup"] if r["tree"] == t]
            if rows:
                wall = {c: _mean([r["wall_s"] for r in rows if r.get("cache", "cold") == c]) for c in ("cold", "warm")}
                imp, rss = _mean([r["import_s"] for r in rows]), _mean([r["peak_rss_mb"] for r in rows])
                lines.append(f"| {t} | {wall['cold']:.1f} s | {wall['warm']:.1f} s | {imp:.1f} s | {rss:.0f} MiB |")
    if res["checkpoint"]:
        lines += ["", "| tree | Seaquest C51 + SSRS checkpoint | buffer + store on disk | they need | write "
                  "| verify + restore | peak RSS of the run |",
                  "|---|---|---|---|---|---|---|"]
        for c in res["checkpoint"]:
            need = sum(c["needed"].values())
            stored = sum(v for k, v in c["parts"].items() if k in ("replay_buffer", "labelled_store"))
            lines.append(f"| {c['tree']} | {c['bytes'] / 1e6:.1f} MB at {c['steps']} steps | {stored / 1e6:.1f} MB | "
                         f"{need / 1e6:.1f} MB ({stored / max(need, 1):.2f}×) | {c['write_s']:.2f} s | {c['restore_s']:.2f} s | "
                         f"{c['peak_rss_mb']:.0f} MiB |")
    if res["rss"]:
        lines += ["", "Peak RSS of each training worker (all its runs): " +
                  ", ".join(f"{t} {v:.0f} MiB" for t, v in res["rss"].items() if v) + "."]
    return "\n".join(lines)


PHASES = ["collect", "extend", "sample", "relabel", "backbone_update", "estimator_update", "eval"]


if __name__ == "__main__":
    main()
