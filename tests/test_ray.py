"""The documented sweep (docs/clusters.md) on a running Ray cluster, on a real one: a local head on the loopback address, the
command as written (a smaller budget added), and Ray's own task records to show where the jobs ran."""
import json
import os
import shlex
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("hydra_plugins.hydra_ray_launcher")
state = pytest.importorskip("ray.util.state")

ROOT = Path(__file__).resolve().parents[1]
CLUSTERS = (ROOT / "docs" / "clusters.md").read_text()  # where the README sends cluster users
BUDGET = ["total_frames=200", "init_random_frames=100", "eval_every=100", "eval_episodes=1", "batch_size=32",
          "env.eval_max_steps=100", "progress=false"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def readme_command(launcher: str) -> list[str]:
    lines = [line for line in CLUSTERS.splitlines()
             if line.startswith("python train.py -m") and f"hydra/launcher={launcher} " in line]
    assert len(lines) == 1, f"docs/clusters.md should show one hydra/launcher={launcher} sweep"
    return shlex.split(lines[0], comments=True)


@pytest.fixture
def ray_head(tmp_path, monkeypatch):
    """``ray start --head`` on 127.0.0.1 with 2 CPUs, its own ports, token and temp dir; stopped afterwards
    (also when the test fails)."""
    ray = shutil.which("ray", path=str(Path(sys.executable).parent))
    port, dashboard = free_port(), free_port()
    env = {**os.environ, "HOME": str(tmp_path / "home"), "RAY_USAGE_STATS_ENABLED": "0",
           "RAY_ADDRESS": f"127.0.0.1:{port}"}
    subprocess.run([ray, "get-auth-token", "--generate"], env=env, check=True, capture_output=True, timeout=120)
    monkeypatch.setenv("RAY_AUTH_TOKEN_PATH", str(tmp_path / "home" / ".ray" / "auth_token"))  # for this test's own queries
    temp = Path("/tmp") / f"ray-test-{port}"  # short: Ray's socket paths must stay under 107 characters
    start = [ray, "start", "--head", "--num-cpus=2", "--node-ip-address=127.0.0.1", f"--port={port}",
             f"--dashboard-port={dashboard}", "--disable-usage-stats", f"--temp-dir={temp}"]
    head = tmp_path / "head"  # the raylet's (so each worker's) working directory: not the driver's
    head.mkdir()
    proc = subprocess.run(start, cwd=head, env=env, capture_output=True, text=True, timeout=300)
    try:
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
        yield env, f"http://127.0.0.1:{dashboard}", head
    finally:
        subprocess.run([ray, "stop", "--force"], env=env, capture_output=True, timeout=120)
        shutil.rmtree(temp, ignore_errors=True)


@pytest.mark.slow
def test_the_readme_sweep_runs_on_a_running_ray_cluster(ray_head, tmp_path):
    env, dashboard, head = ray_head
    argv = readme_command("ray_cluster")
    seeds = next(a for a in argv if a.startswith("seed=")).split("=")[1].split(",")
    shapings = next(a for a in argv if a.startswith("shaping=")).split("=")[1].split(",")
    work = tmp_path / "user"
    work.mkdir()
    (work / "train.py").symlink_to(ROOT / "train.py")
    (work / "conf").symlink_to(ROOT / "conf")
    proc = subprocess.run([sys.executable, *argv[1:], *BUDGET], cwd=work, env=env, capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert "Connecting to existing Ray cluster" in proc.stderr + proc.stdout  # not a private Ray of its own

    runs = sorted(work.glob("multirun/*/*/summary.json"))
    assert len(runs) == len(seeds) * len(shapings)  # in the driver's sweep directory, relative to its own cwd
    assert not (head / "multirun").exists()
    assert all(json.loads(p.read_text())["env_steps"] == 200 for p in runs)

    # Ray's records: each job a finished task on the cluster's (only) node, in a worker, not the driver
    (node,) = state.list_nodes(address=dashboard)
    tasks = state.list_tasks(address=dashboard, filters=[("func_or_class_name", "=", "_run_job")], detail=True)
    assert len(tasks) == len(runs) and {t.state for t in tasks} == {"FINISHED"}
    assert {t.node_id for t in tasks} == {node.node_id}
    (driver,) = [j for j in state.list_jobs(address=dashboard) if j.type.name == "DRIVER"]
    assert driver.status.name == "SUCCEEDED" and {t.job_id for t in tasks} == {driver.job_id}
    assert driver.driver_info.pid not in {t.worker_pid for t in tasks}


@pytest.mark.slow
def test_the_readme_sweep_on_a_ray_of_its_own(tmp_path):
    argv = readme_command("ray_local")
    work = tmp_path / "user"
    work.mkdir()
    (work / "train.py").symlink_to(ROOT / "train.py")
    (work / "conf").symlink_to(ROOT / "conf")
    env = {**os.environ, "HOME": str(tmp_path / "home"), "RAY_USAGE_STATS_ENABLED": "0"}
    env.pop("RAY_ADDRESS", None)
    proc = subprocess.run([sys.executable, *argv[1:], *BUDGET, "hydra.launcher.ray.init.num_cpus=2"], cwd=work, env=env,
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert "Started a local Ray instance" in proc.stderr + proc.stdout
    runs = sorted(work.glob("multirun/*/*/summary.json"))
    assert [p.parent.name.split("-", 1)[1] for p in runs] == ["fetch_reach-ddpg-none-seed0", "fetch_reach-ddpg-ssrs-seed0",
                                                            "fetch_reach-ddpg-none-seed1", "fetch_reach-ddpg-ssrs-seed1"]
    assert all(json.loads(p.read_text())["env_steps"] == 200 for p in runs)
