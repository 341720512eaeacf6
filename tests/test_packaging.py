"""The package as a user installs it: the configs inside the wheel, ``ssrs-train`` and ``python -m ssrs_torchrl``
from an empty directory, and modules that are not commands refusing to run as one."""
import json
import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
import tomllib
from setuptools import find_packages

import ssrs_torchrl

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
TINY = ["total_frames=300", "eval_every=150", "init_random_frames=100", "batch_size=32", "eval_episodes=1",
        "env.eval_max_steps=100", "progress=false"]


def test_pyproject_lists_every_package_and_installs_conf_as_one():
    setuptools = PYPROJECT["tool"]["setuptools"]
    assert sorted(setuptools["packages"]) == sorted([*find_packages(str(ROOT), include=["ssrs_torchrl*"]), "ssrs_torchrl.conf"])
    assert setuptools["package-dir"] == {"ssrs_torchrl.conf": "conf"}
    depth = max(len(p.relative_to(ROOT / "conf").parts) for p in (ROOT / "conf").rglob("*.yaml"))
    patterns = PYPROJECT["tool"]["setuptools"]["package-data"]["ssrs_torchrl.conf"]
    assert len(patterns) >= depth, "a yaml nested deeper than the package-data globs reach would be left out of the wheel"


def test_the_command_modules_are_the_modules_with_a_main_block():
    package = ROOT / "ssrs_torchrl"
    with_main = {".".join(p.relative_to(ROOT).with_suffix("").parts) for p in package.rglob("*.py")
                 if 'if __name__ == "__main__":' in p.read_text()}
    assert set(ssrs_torchrl.COMMANDS) == with_main | {"ssrs_torchrl"}  # the package itself: its __main__.py


def test_a_module_that_is_not_a_command_refuses_to_run_as_one(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "ssrs_torchrl.train.loop", "total_frames=500"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "ssrs_torchrl.train.loop is not a command" in proc.stderr and "ssrs-train" in proc.stderr
    assert list(tmp_path.iterdir()) == []


def _site_packages_pth(venv: Path) -> Path:
    purelib = Path(sysconfig.get_path("purelib", vars={"base": str(venv), "platbase": str(venv)}))
    return purelib / "_reuse_test_venv.pth"


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory):
    """The wheel, built from this checkout and installed (``--no-deps``) into a throwaway venv that sees this
    environment's packages (torch, torchrl, …) behind its own, so the installed ssrs_torchrl is the wheel's."""
    tmp = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "build", "--wheel", "--outdir", str(tmp / "dist"), str(ROOT)],
                   check=True, capture_output=True, timeout=600)
    (wheel,) = (tmp / "dist").glob("ssrs_torchrl-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    # this environment's site-packages as a plain path: its own .pth files (the editable install) stay unread
    _site_packages_pth(venv).write_text(sysconfig.get_path("purelib") + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(venv / "bin" / "python"), "install", "--no-deps",
                    "--no-index", "-q", str(wheel)], check=True, capture_output=True, timeout=300)
    return wheel, venv


@pytest.mark.slow
def test_the_wheel_trains_sweeps_and_helps_from_an_empty_directory(wheel_venv, tmp_path):
    wheel, venv = wheel_venv
    names = zipfile.ZipFile(wheel).namelist()
    configs = {str(p.relative_to(ROOT)) for p in (ROOT / "conf").rglob("*.yaml")}
    assert {n.removeprefix("ssrs_torchrl/") for n in names if n.startswith("ssrs_torchrl/conf/")} >= configs
    assert not any(n.startswith(("conf/", "tests/", "train.py")) for n in names)

    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    py, train = str(venv / "bin" / "python"), str(venv / "bin" / "ssrs-train")

    def run(*argv):
        proc = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, env=env, timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        return proc.stdout

    where = run(py, "-c", "import ssrs_torchrl, ssrs_torchrl.conf as c; print(ssrs_torchrl.__file__, c.__file__)")
    assert str(ROOT) not in where and str(venv) in where, where  # the wheel's package, not the checkout's

    helped = run(train, "--help")
    assert "env: fetch_pick_and_place, fetch_push" in helped
    assert "shaping: her, her_ssrs, none, placebo, sors, ssrs, ssrs_potential" in helped
    assert "name: fetch_reach" in run(py, "-m", "ssrs_torchrl", "--cfg", "job")

    run(train, *TINY)
    (single,) = tmp_path.glob("runs/fetch_reach/ddpg-ssrs/seed0_*/summary.json")
    assert json.loads(single.read_text())["env_steps"] == 300 and (single.parent / "train.log").is_file()

    run(train, "-m", "seed=0,1", "shaping=none", *TINY)
    swept = sorted(tmp_path.glob("multirun/*/*/summary.json"))
    assert [p.parent.name for p in swept] == ["0-fetch_reach-ddpg-none-seed0", "1-fetch_reach-ddpg-none-seed1"]
    assert all(json.loads(p.read_text())["env_steps"] == 300 for p in swept)
