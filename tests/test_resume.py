"""Crash safety: SIGKILL at random points and resume, SIGTERM checkpoints, corrupted checkpoints skipped."""
import csv
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf
from torchrl.checkpoint import Checkpoint

from ssrs_torchrl.envs import describe_env, make_env
from ssrs_torchrl.train.checkpointing import BufferDump
from ssrs_torchrl.train.loop import make_replay_buffer
from ssrs_torchrl.train.shaping import make_shaping

ROOT = Path(__file__).resolve().parents[1]
TOTAL = 1200
RUN = [f"total_frames={TOTAL}", "init_random_frames=100", "frames_per_batch=50", "eval_every=100", "eval_episodes=1",
       "batch_size=32", "checkpoint.every=100", "checkpoint.keep_last=2", "progress=false", "env.norm_init_steps=200",
       "utd=0.25"]
ENV = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}


def start(run_dir, *args):
    """Start (or resume) the run; its output (Hydra logs to stdout) goes to ``run_dir/../session-N.log``."""
    args = [f"resume={run_dir}"] if (run_dir / "config.yaml").exists() else [*RUN, f"hydra.run.dir={run_dir}", *args]
    log = run_dir.parent / f"session-{len(list(run_dir.parent.glob('session-*.log')))}.log"
    proc = subprocess.Popen([sys.executable, str(ROOT / "train.py"), *args], cwd=run_dir.parent, env=ENV,
                            stdout=log.open("w"), stderr=subprocess.STDOUT)
    proc.log = log
    return proc


def finish(proc) -> str:
    proc.wait(timeout=600)
    return proc.log.read_text()


def logged_step(run_dir) -> int:
    path = run_dir / "metrics" / "scalars" / "train" / "updates.csv"
    rows = list(csv.reader(path.open())) if path.exists() else []
    return int(rows[-1][0]) if rows else 0


def wait_until(proc, run_dir, step, timeout=300):
    deadline = time.time() + timeout
    while time.time() < deadline and proc.poll() is None and logged_step(run_dir) < step:
        time.sleep(0.05)


def eval_steps(run_dir):
    return [int(r[0]) for r in csv.reader((run_dir / "metrics" / "scalars" / "eval" / "return.csv").open())]


@pytest.mark.slow
def test_sigkill_at_random_points_then_resume(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    rng = random.Random(0)
    targets = sorted(rng.sample(range(150, TOTAL - 100, 50), 5))
    for target in targets:
        proc = start(run_dir)
        wait_until(proc, run_dir, target)
        assert proc.poll() is None, proc.log.read_text()[-2000:]
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    proc = start(run_dir)
    out = finish(proc)
    assert proc.returncode == 0, out[-2000:]

    summary = json.loads((run_dir / "summary.json").read_text())
    expected = list(range(100, TOTAL + 1, 100))
    assert summary["env_steps"] == TOTAL
    assert [h["env_steps"] for h in summary["eval_history"]] == expected  # every eval once, none missing
    assert eval_steps(run_dir) == expected
    steps = [int(r[0]) for r in csv.reader((run_dir / "metrics" / "scalars" / "train" / "updates.csv").open())]
    assert steps == sorted(set(steps)) and steps[-1] == TOTAL  # no duplicated step in any log

    # the final checkpoint holds every collected transition and the reward set
    cfg = OmegaConf.load(run_dir / "config.yaml")
    env = make_env(cfg.env, seed=0)
    shaping = make_shaping(cfg.shaping, cfg.augment, describe_env(env), float(cfg.env.base_reward))
    rb = make_replay_buffer(cfg, [])
    # a kill inside a save leaves that checkpoint without its integrity record: resume renamed it
    # unreadable-<name>, out of the rotation, so only checkpoint-* names count here
    latest = sorted((run_dir / "checkpoints").glob("checkpoint-*"))[-1]
    Checkpoint(replay_buffer=BufferDump(rb), shaping=shaping).load(latest, components=["replay_buffer", "shaping"])
    assert latest.name.endswith(f"{TOTAL:012d}") and len(rb) == TOTAL
    rewards = set(rb.storage.get(slice(0, len(rb)))["next", "reward"].unique().tolist())
    z = shaping.reward_set
    assert set(z.values[z.mask].tolist()) == rewards | {-1.0}


@pytest.mark.slow
def test_sigterm_checkpoints_and_a_corrupted_checkpoint_is_skipped(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    proc = start(run_dir)
    wait_until(proc, run_dir, 450)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=120) == 128 + signal.SIGTERM
    checkpoints = sorted((run_dir / "checkpoints").iterdir())
    assert len(checkpoints) >= 2
    stopped_at = int(checkpoints[-1].name.split("-")[-1])
    assert stopped_at >= 450 and logged_step(run_dir) == stopped_at  # saved at the step it stopped
    # truncate a weight file of the newest checkpoint: resume must fall back to the previous one
    victim = next(p for p in checkpoints[-1].rglob("*.memmap") if p.stat().st_size > 64)
    victim.write_bytes(victim.read_bytes()[:10])
    proc = start(run_dir)
    err = finish(proc)
    assert proc.returncode == 0, err[-2000:]
    assert "unreadable" in err and checkpoints[-1].name in err
    assert (run_dir / "checkpoints" / f"unreadable-{checkpoints[-1].name}").is_dir()  # kept aside, not deleted
    summary = json.loads((run_dir / "summary.json").read_text())
    assert [h["env_steps"] for h in summary["eval_history"]] == list(range(100, TOTAL + 1, 100))


def test_buffer_checkpoints_hold_no_pickle_and_refuse_one(tmp_path):
    from tensordict import TensorDict

    rb = make_replay_buffer(OmegaConf.create({"buffer_size": 100, "batch_size": 4}), [])
    rb.extend(TensorDict({"x": torch.arange(10.0)}, [10]))
    BufferDump(rb).dump(tmp_path / "rb")
    assert not list((tmp_path / "rb").rglob("*.pkl"))
    restored = make_replay_buffer(OmegaConf.create({"buffer_size": 100, "batch_size": 4}), [])
    BufferDump(restored).load(tmp_path / "rb")
    assert torch.equal(restored.storage[:10]["x"], torch.arange(10.0))
    (tmp_path / "rb" / "prefetch.pkl").write_bytes(b"\x80\x04K\x01.")  # any pickle at all
    with pytest.raises(ValueError, match="prefetch.pkl: .* would be unpickled"):
        BufferDump(restored).load(tmp_path / "rb")


@pytest.mark.slow
def test_stopped_and_resumed_run_matches_the_uninterrupted_one_up_to_the_stop(tmp_path):
    """The documented exception (README): identical up to the resume point, then the env reset differs."""
    straight, stopped = tmp_path / "straight", tmp_path / "stopped"
    straight.mkdir()
    stopped.mkdir()
    assert "error" not in finish(start(straight)).lower()
    proc = start(stopped)
    wait_until(proc, stopped, 600)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=120) == 128 + signal.SIGTERM
    stop = logged_step(stopped)
    proc = start(stopped)
    assert "error" not in finish(proc).lower() and proc.returncode == 0
    a = json.loads((straight / "summary.json").read_text())["eval_history"]
    b = json.loads((stopped / "summary.json").read_text())["eval_history"]
    assert [h["env_steps"] for h in a] == [h["env_steps"] for h in b]
    before = [i for i, h in enumerate(a) if h["env_steps"] <= stop]
    assert before and all(a[i] == b[i] for i in before)  # bit-identical up to the stop


def test_truncated_csv_logs_keep_the_loggers_bytes(tmp_path):
    """Rows after the restored step go; the rest are written as torchrl's CSV logger writes them, with "\\n" line
    ends (old "\\r\\n" rewrites mended), so a resumed run's CSV is one format; a last row without its line end
    (a write cut short by a kill) is dropped."""
    from ssrs_torchrl.train.checkpointing import truncate_csv_logs

    scalars = tmp_path / "metrics" / "scalars" / "train"
    scalars.mkdir(parents=True)
    (scalars / "loss.csv").write_bytes(b"100,0.5\n200,0.25\n300,0.125\n4")
    (scalars / "cut.csv").write_bytes(b"100,1e-05\r\n150,2.5")  # as the csv module used to rewrite it
    truncate_csv_logs(tmp_path / "metrics", 200)
    assert (scalars / "loss.csv").read_bytes() == b"100,0.5\n200,0.25\n"
    assert (scalars / "cut.csv").read_bytes() == b"100,1e-05\n"  # "150,2.5" lacks its line end: cut short


def test_a_checkpoint_from_before_an_added_component_still_loads(tmp_path):
    from torchrl.checkpoint import CheckpointRotation

    from ssrs_torchrl.train.checkpointing import GeneratorStates, RunState, load_latest_good, save_checkpoint

    rotation = CheckpointRotation(tmp_path / "checkpoints", keep_last=2)
    old = RunState()
    old.env_steps = 700
    save_checkpoint(rotation, Checkpoint(run=old), step=700, metadata={})  # written before shaping_rng existed
    restored, fresh = RunState(), torch.Generator().manual_seed(5)
    state = fresh.get_state()
    assert load_latest_good(rotation, Checkpoint(run=restored, shaping_rng=GeneratorStates([fresh]))) is not None
    assert restored.env_steps == 700 and torch.equal(fresh.get_state(), state)  # the added stream keeps its seed
    # any other component missing is still an unreadable checkpoint, set aside
    assert load_latest_good(rotation, Checkpoint(run=RunState(), shaping=RunState())) is None
    assert [p.name for p in (tmp_path / "checkpoints").iterdir() if p.name.startswith("unreadable-")]


def test_a_restored_c51_backbone_copies_its_target_at_the_same_updates():
    """torchrl's HardUpdate counts the updates since its last copy; the checkpoint keeps that count, so a resumed
    run copies at the update numbers of an uninterrupted one (else up to target_update_interval late)."""
    from test_config import make_cfg

    from ssrs_torchrl.algos import make_backbone
    from ssrs_torchrl.envs import make_env
    from ssrs_torchrl.train.checkpointing import _Counter

    cfg = make_cfg("env=venture", "algo=c51", "algo.target_update_interval=4", "shaping=none")
    env = make_env(cfg.env, seed=0)
    batch = env.rollout(64, break_when_any_done=False)

    def copies(backbone, n):  # the updates after which the target equals the online network
        loss, out = backbone.loss, []
        for _ in range(n):
            backbone.update(batch.clone())
            same = all(torch.equal(a, b) for a, b in zip(loss.value_network_params.flatten_keys().values(),
                                                         loss.target_value_network_params.flatten_keys().values()))
            out.append(backbone.updates) if same else None
        return out

    torch.manual_seed(0)
    straight = make_backbone(env, cfg.algo)
    first = copies(straight, 7)
    saved = json.loads(json.dumps(_Counter(straight).state_dict()))  # as the checkpoint's JSON holds it
    weights, optim = straight.loss.state_dict(), straight.optimizer.state_dict()
    rest = copies(straight, 12)

    torch.manual_seed(1)
    resumed = make_backbone(env, cfg.algo)
    resumed.loss.load_state_dict(weights)
    resumed.optimizer.load_state_dict(optim)
    _Counter(resumed).load_state_dict(saved)
    assert first == [5] and copies(resumed, 12) == rest == [10, 15]  # every interval + 1 updates, as torchrl counts
    legacy = make_backbone(env, cfg.algo)  # a checkpoint from before the counter was saved: derived from the updates
    _Counter(legacy).load_state_dict({"updates": 7})
    assert legacy.target_updater.counter == saved["target_counter"] == 2


@pytest.mark.slow
def test_a_stop_mid_evaluation_saves_at_once_and_the_resumed_run_plays_that_evaluation_first(tmp_path, monkeypatch):
    """A signal during an evaluation does not wait for it to end (a sweep's launcher may kill a job that is
    slow to save): the evaluation stops, the checkpoint holds the policy it was due for, and the resumed run
    plays it before collecting, so its evaluations fall on the same steps with the same scores."""
    from test_config import make_cfg

    from ssrs_torchrl.train import loop as trainer

    overrides = ["total_frames=400", "init_random_frames=100", "frames_per_batch=50", "eval_every=100",
                 "eval_episodes=3", "eval_envs=2", "batch_size=32", "checkpoint.every=100", "progress=false",
                 "logger=csv", "env.norm_init_steps=200"]
    straight = trainer.train(make_cfg(*overrides), tmp_path / "straight")
    real, calls = trainer.play_first_episodes, []

    def signalled(*args, **kwargs):  # the 3rd chunk of episodes: the second evaluation's second chunk
        calls.append(1)
        if len(calls) == 3:
            os.kill(os.getpid(), signal.SIGTERM)
        return real(*args, **kwargs)

    monkeypatch.setattr(trainer, "play_first_episodes", signalled)
    stopped = tmp_path / "stopped"
    with pytest.raises(SystemExit) as stop:
        trainer.train(make_cfg(*overrides), stopped)
    assert stop.value.code == 128 + signal.SIGTERM and not (stopped / "summary.json").exists()
    assert sorted(p.name for p in (stopped / "checkpoints").glob("checkpoint-*"))[-1] == "checkpoint-000000000200"
    assert eval_steps(stopped) == [100]  # the evaluation due at 200 did not finish
    monkeypatch.setattr(trainer, "play_first_episodes", real)
    resumed = trainer.train(make_cfg(*overrides, f"resume={stopped}"), stopped)
    a, b = straight["eval_history"], resumed["eval_history"]
    assert [h["env_steps"] for h in b] == [h["env_steps"] for h in a] == [100, 200, 300, 400]
    assert b[1] == a[1]  # the pending evaluation: the same policy and episodes as the uninterrupted run's
    assert eval_steps(stopped) == [100, 200, 300, 400]
