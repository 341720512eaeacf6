"""Populations (``seeds=[...]``): K seeds of one config in one process, each member a run of its own.

What is checked, through the real command line on the test bed's maze: a population of one is the single run to the
last digit; the members of a population of two play the single runs' streams (exactly with ``population.vmap=false``;
with the vmapped update, the same start states, evaluation episodes and initial weights, and losses equal to the last
bits at the first updates); a SIGKILLed population resumes as a whole, each evaluation logged once; a member is a
run for ``evaluate`` and ``status --collect``; a joblib sweep schedules populations as jobs.
"""
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
import yaml
from hydra import compose, initialize_config_dir

from ssrs_torchrl.algos import make_backbone, make_network_factory
from ssrs_torchrl.envs import make_env
from ssrs_torchrl.train.population import StackedDDPG

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}
MAZE = ["env=pointmaze_medium", "algo=ddpg", "env.norm_init_steps=200", "init_random_frames=200", "frames_per_batch=50",
        "utd=0.25", "batch_size=32", "eval_every=100", "eval_episodes=2", "checkpoint.every=400", "progress=false"]


def train(*args, cwd=None, check=True) -> subprocess.CompletedProcess:
    out = subprocess.run([sys.executable, str(ROOT / "train.py"), *args], cwd=cwd or ROOT, env=ENV,
                         capture_output=True, text=True, timeout=900)
    if check:
        assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return out


def metrics(run_dir: Path) -> dict[str, list[list[str]]]:
    """Every metric CSV of a run but the timers, by name: its rows as written."""
    scalars = run_dir / "metrics" / "scalars"
    return {str(p.relative_to(scalars)): list(csv.reader(p.open())) for p in sorted(scalars.rglob("*.csv"))
            if p.relative_to(scalars).parts[0] != "time"}


def column(run_dir: Path, name: str) -> list[float]:
    return [float(r[1]) for r in csv.reader((run_dir / "metrics" / "scalars" / f"{name}.csv").open())]


def outcome(run_dir: Path) -> dict:
    """A run's summary without what depends on the machine (time) or on how it was driven (the population)."""
    summary = json.loads((run_dir / "summary.json").read_text())
    return {k: v for k, v in summary.items() if k not in ("wall_time_s", "fps", "population")}


@pytest.fixture(scope="module")
def singles(tmp_path_factory):
    """Single runs at seeds 3 and 4 (the floor), 800 env steps, and seed 3 with SSRS at φ* = 2 %."""
    root = tmp_path_factory.mktemp("singles")
    runs = {}
    for name, extra in (("3", ["seed=3", "shaping=none"]), ("4", ["seed=4", "shaping=none"]),
                        ("ssrs3", ["seed=3", "shaping=ssrs", "shaping.target_shaped_fraction=0.02"])):
        train(*MAZE, "total_frames=800", *extra, f"hydra.run.dir={root / name}")
        runs[name] = root / name
    return runs


@pytest.mark.slow
def test_a_population_of_one_is_the_single_run_to_the_last_digit(singles, tmp_path):
    out = tmp_path / "pop"
    train(*MAZE, "total_frames=800", "seeds=[3]", "shaping=ssrs", "shaping.target_shaped_fraction=0.02",
          f"hydra.run.dir={out}")
    member, single = out / "seed3", singles["ssrs3"]
    assert metrics(member) == metrics(single)  # every logged value, SSRS's estimator and dial included
    assert outcome(member) == outcome(single)
    summary = json.loads((member / "summary.json").read_text())
    assert summary["population"] == {"seeds": [3], "directory": str(out), "vmap": False}
    config = yaml.safe_load((member / "config.yaml").read_text())
    assert config["seed"] == 3 and config["seeds"] is None  # the member's config is the single run's
    assert yaml.safe_load((out / "population.yaml").read_text())["seeds"] == [3]


@pytest.mark.slow
def test_two_members_play_the_single_runs_streams(singles, tmp_path):
    looped, vmapped = tmp_path / "loop", tmp_path / "vmap"
    train(*MAZE, "total_frames=800", "seeds=[3,4]", "shaping=none", "population.vmap=false", f"hydra.run.dir={looped}")
    train(*MAZE, "total_frames=800", "seeds=[3,4]", "shaping=none", f"hydra.run.dir={vmapped}")
    for seed in ("3", "4"):
        single = singles[seed]
        # each member's own update: exactly the single run
        assert metrics(looped / f"seed{seed}") == metrics(single)
        assert outcome(looped / f"seed{seed}") == outcome(single)
        # vmapped: the first evaluation (env step 100, before any update) plays the single run's start states with
        # its initial weights, so it scores exactly the same; the random steps collect the same transitions
        member = vmapped / f"seed{seed}"
        for name in ("eval/return", "eval/episode_steps"):
            assert column(member, name)[:2] == column(single, name)[:2]
        assert column(member, "train/episode_return")[0] == column(single, "train/episode_return")[0]
        # the updates: the same losses up to the last bits of float32 at the first batch of updates
        first, ref = column(member, "train/loss_value")[0], column(single, "train/loss_value")[0]
        assert first == pytest.approx(ref, rel=1e-5)
        assert column(member, "train/loss_actor")[0] == pytest.approx(column(single, "train/loss_actor")[0], rel=1e-5)
    summary = json.loads((vmapped / "seed3" / "summary.json").read_text())
    assert summary["population"]["vmap"] is True


def _backbones(k: int):
    with initialize_config_dir(str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["env=pointmaze_medium", "algo=ddpg", "algo.hidden_sizes=[32,32]",
                                           "env.norm_init_steps=100"])
    env = make_env(cfg.env, seed=0)
    network = make_network_factory(cfg.model)
    made = []
    for seed in range(k):
        torch.manual_seed(seed)
        made.append(make_backbone(env, cfg.algo, network))
    return env, made


def _batches(env, k: int, n: int, seed: int):
    g = torch.Generator().manual_seed(seed)
    td = env.fake_tensordict()
    dim, adim = td["state"].shape[-1], td["action"].shape[-1]
    out = []
    for _ in range(k):
        b = td.expand(n).clone()
        b["state"], b["next", "state"] = torch.randn(n, dim, generator=g), torch.randn(n, dim, generator=g)
        b["action"] = torch.rand(n, adim, generator=g) * 2 - 1
        b["next", "reward"] = (torch.rand(n, 1, generator=g) < 0.2).float()
        b["next", "terminated"] = torch.rand(n, 1, generator=g) < 0.3  # the TD target's (1 − terminated)
        b["next", "done"] = b["next", "terminated"].clone()
        out.append(b)
    return out


def test_the_stacked_ddpg_update_is_k_separate_updates_to_the_last_bits():
    """K = 3 members, 30 updates on the same batches: the stack's losses, weights and targets against each member's
    own ``Backbone.update``. Measured here (32² networks, batches of 64): the largest weight difference is 1.5e-8 after
    the first update and 6e-8 after 30 (float32's last bits: the batched matmuls add up in another order); asserted
    below 1e-6 throughout, with room for other CPUs' kernels. Over a whole run the difference grows as any
    last-bit change does in RL (the trajectories part), so a vmapped member is a run of its seed, not the same run."""
    env, reference = _backbones(3)
    _, members = _backbones(3)
    stack = StackedDDPG(members)
    worst = []
    for step in range(30):
        batches = _batches(env, 3, 64, step)
        expected = [b.update(batch.clone()) for b, batch in zip(reference, batches)]
        got = stack.update([batch.clone() for batch in batches])
        assert [set(e) for e in expected] == [set(g) for g in got]  # the same metric names as a single run's
        for e, g in zip(expected, got):
            for key in e:
                assert g[key] == pytest.approx(float(e[key]), rel=1e-4, abs=1e-6), (step, key)
        stack.push()
        diff = max((p - q).abs().max().item() for ref, mem in zip(reference, members)
                   for p, q in zip(ref.loss.parameters(), mem.loss.parameters()))
        worst.append(diff)
    assert max(worst) < 1e-6, worst
    assert all(m.updates == 30 for m in members)
    # the members' own Adam state is the stack's: a member saved now resumes as the learner the stack trained
    for ref, mem in zip(reference, members):
        for p, q in zip(ref.optimizer.param_groups[1]["params"], mem.optimizer.param_groups[1]["params"]):
            assert float(mem.optimizer.state[q]["step"]) == float(ref.optimizer.state[p]["step"]) == 30
            assert torch.allclose(mem.optimizer.state[q]["exp_avg"], ref.optimizer.state[p]["exp_avg"], atol=1e-5)
    # and pull() (a resume) loads the members' state back into a new stack
    again = StackedDDPG(members)
    for group in ("actor", "critic"):
        for name, t in again.params[group].items():
            assert torch.equal(t, stack.params[group][name])


def _logged_step(run_dir: Path) -> int:
    path = run_dir / "metrics" / "scalars" / "train" / "updates.csv"
    rows = list(csv.reader(path.open())) if path.exists() else []
    return int(rows[-1][0]) if rows else 0


@pytest.mark.slow
def test_a_killed_population_resumes_as_a_whole_each_evaluation_once(tmp_path):
    out = tmp_path / "pop"
    args = [*MAZE, "total_frames=1200", "checkpoint.every=200", "eval_every=200", "seeds=[0,1]", "shaping=none"]
    proc = subprocess.Popen([sys.executable, str(ROOT / "train.py"), *args, f"hydra.run.dir={out}"], cwd=ROOT, env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 600
    while time.time() < deadline and proc.poll() is None and min(_logged_step(out / f"seed{k}") for k in (0, 1)) < 800:
        time.sleep(0.05)
    assert proc.poll() is None, "the population ended before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    # as if the kill came between the two members' saves: member 1's newest checkpoint is gone
    newest = sorted((out / "seed1" / "checkpoints").glob("checkpoint-*"))[-1]
    for path in sorted(newest.rglob("*"), reverse=True):
        path.rmdir() if path.is_dir() else path.unlink()
    newest.rmdir()
    resumed = train(f"resume={out}")
    assert "going back to" in resumed.stdout + resumed.stderr  # member 0 rewound to member 1's step
    for k in (0, 1):
        member = out / f"seed{k}"
        summary = json.loads((member / "summary.json").read_text())
        expected = list(range(200, 1201, 200))
        assert summary["env_steps"] == 1200
        assert [h["env_steps"] for h in summary["eval_history"]] == expected
        steps = [int(r[0]) for r in csv.reader((member / "metrics" / "scalars" / "eval" / "return.csv").open())]
        assert steps == expected  # every evaluation logged once
        history = yaml.safe_load((member / "config_history.yaml").read_text())
        assert [h["session"] for h in history][-1] == "resume"


def test_bad_seeds_are_refused_before_anything_runs(tmp_path):
    for seeds, message in (("[1,1]", "names a seed twice"), ("[-1]", "seeds=")):
        out = train("seeds=" + seeds, f"hydra.run.dir={tmp_path / 'x'}", check=False)
        assert out.returncode == 2 and message in out.stderr, out.stderr[-2000:]
        assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_a_sweep_of_two_populations_and_its_members_as_runs(tmp_path):
    sweep = tmp_path / "sweep"
    train("-m", "hydra/launcher=local", "hydra.launcher.n_jobs=2", *MAZE, "total_frames=300", "shaping=none",
          "seeds=[0,1],[2,3]", f"hydra.sweep.dir={sweep}")
    summaries = sorted(sweep.glob("*/seed*/summary.json"))
    assert len(summaries) == 4
    assert sorted(json.loads(p.read_text())["seed"] for p in summaries) == [0, 1, 2, 3]
    assert sorted(p.parent.parent.name for p in summaries)[0].endswith("-seeds0-1")
    status = subprocess.run([sys.executable, "-m", "ssrs_torchrl.status", str(sweep), "--collect", str(tmp_path / "dest")],
                            capture_output=True, text=True, env=ENV, cwd=ROOT)
    assert status.returncode == 0, status.stderr
    assert "4 finished of 4 jobs" in status.stdout
    collected = sorted((tmp_path / "dest").glob("*/seed*/summary.json"))
    assert [p.read_bytes() for p in collected] == [p.read_bytes() for p in summaries]
    member = summaries[0].parent
    evaluated = subprocess.run([sys.executable, "-m", "ssrs_torchrl.evaluate", str(member), "episodes=2"],
                               capture_output=True, text=True, env=ENV, cwd=ROOT)
    assert evaluated.returncode == 0, evaluated.stderr[-2000:]


def test_a_members_noise_from_its_stream_is_the_single_runs_global_draw():
    """The vmapped policy adds each member's exploration noise drawn straight from its stream's generator; a single
    run draws it from torch's global generator in the same state: the same numbers."""
    from ssrs_torchrl.seeding import PrivateRNG

    _, (backbone,) = _backbones(1)
    explorer = backbone.collect_policy.module
    action = torch.zeros(5, 2)
    stream = PrivateRNG(7)
    with stream:
        torch.manual_seed(123)  # as make_run seeds a member's stream
    from_stream = explorer.perturb(action, generator=stream.generator)
    torch.manual_seed(123)
    assert torch.equal(from_stream, explorer.perturb(action))


def test_the_batched_env_resets_a_copy_whose_episode_ended_alone():
    """A population's env (a vector env of the members' gym envs) on CartPole's uneven episodes: each copy's states,
    rewards and resets are those of its env stepped on its own with the same actions (a partial reset touches only
    the copies that ended)."""
    import gymnasium as gym
    import numpy as np
    from torchrl.envs import GymEnv

    from ssrs_torchrl.vector import PartialStepGymWrapper, PartialStepVectorEnv

    seeds = [3, 4, 5]
    envs = [gym.make("CartPole-v1") for _ in seeds]
    batched = PartialStepGymWrapper(PartialStepVectorEnv([lambda e=e: e for e in envs]))
    batched.set_seed(0)  # then each copy its own seed, as make_env seeds a member's env
    for env, seed in zip(envs, seeds):
        env.reset(seed=seed)
    alone = [GymEnv("CartPole-v1") for _ in seeds]
    for env, seed in zip(alone, seeds):
        env.set_seed(seed)
    g = torch.Generator().manual_seed(0)
    td, tds = batched.reset(), [env.reset() for env in alone]
    ends = 0
    for _ in range(150):
        actions = torch.randint(0, 2, (len(seeds),), generator=g)
        td.set("action", torch.nn.functional.one_hot(actions, 2))
        out, td = batched.step_and_maybe_reset(td)
        for i, env in enumerate(alone):
            tds[i].set("action", torch.nn.functional.one_hot(actions[i], 2))
            single, tds[i] = env.step_and_maybe_reset(tds[i])
            assert torch.equal(out["next", "observation"][i], single["next", "observation"])
            assert torch.equal(td["observation"][i], tds[i]["observation"])  # after the (partial) reset
        ends += int(out["next", "done"].sum())
        assert np.isfinite(td["observation"].numpy()).all()
    assert ends >= 3  # the copies ended at different steps, so some resets were partial
