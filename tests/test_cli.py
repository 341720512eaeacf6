"""Smoke tests of the real command line on the real FetchReach env, with tiny budgets."""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import IMPORT_LOG, imported_torch

ROOT = Path(__file__).resolve().parents[1]
TINY = ["total_frames=400", "init_random_frames=100", "frames_per_batch=50", "eval_every=200",
        "eval_episodes=1", "batch_size=32", "progress=false"]


def run_train(tmp_path, *overrides, python_flags=()):
    env = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}
    return subprocess.run(
        [sys.executable, *python_flags, str(ROOT / "train.py"), *overrides, f"hydra.run.dir={tmp_path}"],
        cwd=tmp_path.parent, capture_output=True, text=True, env=env, timeout=600,
    )


# Per shaping, what makes the tiny run exercise the shaping's own learning:
# SSRS: its estimator trains only once a rewarded (r = 0) transition is stored, which random play on FetchReach
# reaches in roughly one episode in five: these seeds reach the goal in the first 400 steps with each backbone
# (asserted below as a precondition, so a seeding change that loses it says so instead of passing);
# SORS: a ranking round every 200 env steps instead of every 1000 (none would run in 400 steps).
SHAPING_EXTRA = {"ssrs": {"ddpg": ["seed=1"], "sac": ["seed=2"]},  # seeds whose random phase earns a reward
                 "sors": {"ddpg": ["shaping.update_every=200", "shaping.updates=5"],
                          "sac": ["shaping.update_every=200", "shaping.updates=5"]}}


def read_scalar(path):
    return [(int(step), float(value)) for step, value in csv.reader(path.open())]


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ddpg", "sac"])
@pytest.mark.parametrize("shaping", ["ssrs", "none", "sors", "her"])
def test_train_writes_finite_summary_and_metrics(tmp_path, algo, shaping):
    run_dir = tmp_path / "run"
    proc = run_train(run_dir, f"algo={algo}", f"shaping={shaping}", *TINY, *SHAPING_EXTRA.get(shaping, {}).get(algo, []))
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert (summary["env"], summary["algo"], summary["shaping"]) == ("fetch_reach", algo, shaping)
    assert summary["env_steps"] == 400 and summary["frames"] == 400
    assert summary["updates"] == 7 * 25  # 25 per 50-step batch from env step 100 on
    for key in ("best_eval_return", "final_eval_return", "best_eval_success_rate", "final_eval_success_rate",
                "wall_time_s", "fps"):
        assert math.isfinite(summary[key]), key
    assert set(summary["versions"]) >= {"torch", "torchrl", "ssrs_torchrl"}
    assert [h["env_steps"] for h in summary["eval_history"]] == [200, 400]
    assert (run_dir / "config.yaml").exists()
    scalars = run_dir / "metrics" / "scalars"
    rows = list(csv.reader((scalars / "eval" / "return.csv").open()))
    assert [int(r[0]) for r in rows] == [200, 400]
    loss_files = list((scalars / "train").glob("loss_*.csv"))
    assert loss_files, "backbone losses were logged"
    for f in loss_files:
        assert all(math.isfinite(float(r[1])) for r in csv.reader(f.open()))
    if shaping == "ssrs":
        assert (scalars / "ssrs" / "heldout_specificity.csv").exists()
        returns = [v for _, v in read_scalar(scalars / "train" / "episode_return.csv")]
        assert max(returns) > -50, f"precondition: no rewarded step in this run ({returns}); pick a seed that scores"
        updates = scalars / "ssrs" / "estimator_updates.csv"
        assert updates.exists(), "a rewarded transition was stored but the estimator never took a step"
        counts = [v for _, v in read_scalar(updates)]
        assert counts[-1] > 0 and counts == sorted(counts)  # cumulative
        assert all(math.isfinite(v) for _, v in read_scalar(scalars / "ssrs" / "loss.csv"))
    if shaping == "sors":
        assert (scalars / "sors" / "rounds.csv").exists(), "no ranking round ran: the reward model never trained"
        assert read_scalar(scalars / "sors" / "rounds.csv") == [(200, 1.0), (400, 2.0)]
        assert all(math.isfinite(v) for _, v in read_scalar(scalars / "sors" / "loss.csv"))


def test_checkpoint_before_the_first_eval(tmp_path):
    # no eval score exists at the first checkpoint: the rotation must still accept it and rank it last
    run_dir = tmp_path / "run"
    proc = run_train(run_dir, "shaping=none", *TINY, "eval_every=400", "checkpoint.every=100",
                     "checkpoint.keep_last=1")
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert [h["env_steps"] for h in summary["eval_history"]] == [400]
    kept = [int(p.name.rsplit("-", 1)[-1]) for p in (run_dir / "checkpoints").iterdir() if p.is_dir()]
    assert kept == [400], kept  # the pre-eval ones ranked last and were pruned; 400 is both newest and best


BAD = [  # (override, text the error must contain)
    ("shaping.n_z=1", "shaping.n_z=1"),
    ("shaping.threshold=1.5", "shaping.threshold=1.5"),
    ("shaping.threshold=0", "shaping.threshold=0"),
    ("shaping.p_u=-0.2", "shaping.p_u=-0.2"),
    ("shaping.beta=3", "shaping.beta=3"),
    ("shaping.dropout=1", "shaping.dropout=1"),
    ("shaping.base_supervision=maybe", "shaping.base_supervision='maybe'"),
    ("shaping.mode=online", "shaping.mode='online'"),
    ("total_frames=0", "total_frames=0"),
    ("total_frames=abc", "total_frames='abc'"),
    ("total_frames=1.5", "total_frames=1.5"),
    ("batch_size=-1", "batch_size=-1"),
    ("utd=0", "utd=0"),
    ("eval_episodes=0", "eval_episodes=0"),
    ("threads=0", "threads=0"),
    ("progress=sometimes", "progress='sometimes'"),
    ("checkpoint.keep_last=0", "checkpoint.keep_last=0"),
    ("reward_scale=log", "reward_scale='log'"),
    ("algo=c51", "algo=c51 needs discrete actions"),
    ("env=venture", "algo=ddpg needs continuous actions"),
    ("env.base_reward=3.0", "env.base_reward=3.0"),
    ("device=tpu", "device='tpu'"),
    ("+totl_frames=5", "unknown config key totl_frames"),
    ("+shaping.lamda=0.5", "unknown config key shaping.lamda"),
    ("shaping.lamda=0.5", "shaping.lamda"),  # Hydra itself refuses overriding a missing key
    ("resume=/nonexistent/run", "resume=/nonexistent/run"),
]


@pytest.mark.parametrize("override, message", BAD, ids=[b[0] for b in BAD])
def test_bad_input_exits_with_a_clear_error_and_keeps_existing_files(tmp_path, override, message):
    run_dir = tmp_path / "run"
    (run_dir / "checkpoints").mkdir(parents=True)
    keep = {run_dir / "summary.json": '{"previous": true}', run_dir / "checkpoints" / "note": "saved"}
    for path, text in keep.items():
        path.write_text(text)
    proc = run_train(run_dir, *TINY, override, python_flags=IMPORT_LOG)
    assert proc.returncode != 0
    assert message in proc.stderr
    assert all(path.read_text() == text for path, text in keep.items())
    added = {p.relative_to(run_dir).parts[0] for p in run_dir.rglob("*")} - {"checkpoints", "summary.json"}
    assert added <= {"train.log", ".lock"}  # the log says why; Hydra's record of a session that never ran is gone
    # "before anything heavy starts", checked without a clock: the refusal comes before torch is even imported
    # (env.base_reward is the exception: it is checked against the env's own rewards, so the env is built)
    assert imported_torch(proc.stderr) == (override == "env.base_reward=3.0"), override


def test_a_kept_run_directory_loses_only_the_refused_sessions_hydra_record(tmp_path):
    from ssrs_torchrl.train.cli import remove_if_untouched

    run_dir = tmp_path / "run"
    for record in ("20261218-101500", "20261218-153000"):  # an earlier session's, then this one's
        (run_dir / ".hydra" / record).mkdir(parents=True)
        (run_dir / ".hydra" / record / "config.yaml").write_text("seed: 0\n")
    (run_dir / "config.yaml").write_text("seed: 0\n")
    remove_if_untouched(run_dir, record=".hydra/20261218-153000")
    assert sorted(p.name for p in (run_dir / ".hydra").iterdir()) == ["20261218-101500"]
    remove_if_untouched(run_dir, record=".hydra/20261218-101500")
    assert sorted(p.name for p in run_dir.iterdir()) == ["config.yaml"]  # an emptied .hydra/ goes too
    remove_if_untouched(run_dir, record="..")  # never anything outside the record
    assert (run_dir / "config.yaml").is_file()


def test_unknown_env_lists_the_choices(tmp_path):
    proc = run_train(tmp_path / "run", "env=fetch_reech", *TINY)
    assert proc.returncode != 0
    assert "fetch_reach" in proc.stderr  # Hydra names the available options


def test_a_sweep_job_that_fails_says_so_in_its_own_train_log(tmp_path):
    """Hydra keeps a failed sweep job's exception until the sweep ends (the joblib launcher's other jobs go on
    meanwhile): the job's train.log must hold the traceback, or a week-long sweep's dead job leaves no trace
    where its user looks. The failure here: an env builder that cannot be called with the builder's arguments."""
    env = {**os.environ, "RL_LOGGING_LEVEL": "WARNING"}
    proc = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "-m", "seed=0", "env._registry_.builder=ssrs_torchrl.errors:NonFiniteLossError",
         *TINY, f"hydra.sweep.dir={tmp_path}/sweep"],
        cwd=tmp_path, capture_output=True, text=True, env=env, timeout=600,
    )
    assert proc.returncode != 0 and "NonFiniteLossError() takes no keyword arguments" in proc.stderr
    (log,) = (tmp_path / "sweep").glob("*/train.log")
    text = log.read_text()
    assert "this job failed" in text and "Traceback" in text and "takes no keyword arguments" in text
