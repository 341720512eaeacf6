"""The README's commands, run as written (only budget keys added) from a fresh working directory, with
Hydra's default output directories: no ``hydra.run.dir``, so the path a user's first run takes is tested."""
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
#: added to every training command: a smaller budget, nothing else
BUDGET = ["total_frames=200", "init_random_frames=100", "eval_every=100", "eval_episodes=1", "batch_size=32",
          "env.eval_max_steps=200", "checkpoint.every=100", "progress=false"]
RUN_DIR = re.compile(r"runs/[\w/.-]+/seed\d+_\d{8}-\d{6}")
SCRIPT_BUDGET = {"benchmarks/perf.py": ["--smoke"], "benchmarks/fps.py": ["--frames", "300", "--repeats", "1"],
                 "ssrs_torchrl.analysis.inference": ["--steps", "30", "--seeds", "1"]}


def bash_blocks(text: str) -> list[str]:
    return re.findall(r"```bash\n(.*?)```", text, flags=re.S)


def section(text: str, heading: str) -> str:
    return text.split(f"\n{heading}\n", 1)[1].split("\n## ", 1)[0]


def commands(block: str) -> list[list[str]]:
    # "<run dir>" stands for a run directory: one token, filled in with a real one when run
    return [shlex.split(line.replace("<run dir>", "<run_dir>"), comments=True) for line in block.splitlines() if line.strip()]


def test_the_readme_opens_with_the_install_and_run_and_the_test_commands():
    install_run, install_test = bash_blocks(README)[:2]
    assert install_run.strip().endswith("python train.py")
    assert install_test.strip().endswith("python -m pytest -q")
    ci = (ROOT / ".ci" / "run").read_text()
    assert 'eval "$RUN_CMD $BUDGET"' in ci and ci.rstrip().splitlines()[-1] == install_test.strip()  # both, as written


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A fresh directory that looks like the repository root to the commands (the package is installed)."""
    work = tmp_path_factory.mktemp("user")
    for name in ("train.py", "conf", "benchmarks"):
        (work / name).symlink_to(ROOT / name)
    return work


def summaries(work: Path) -> set[Path]:
    return set(work.glob("runs/**/summary.json")) | set(work.glob("multirun/**/summary.json"))


def run(argv, work, timeout=600):
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run(argv, cwd=work, capture_output=True, text=True, timeout=timeout, env=env)


@pytest.mark.slow
def test_every_command_of_the_running_section_works_as_written(workdir):
    cmds = [c for block in bash_blocks(section(README, "## Running")) for c in commands(block)]
    assert len(cmds) >= 8
    first_run = None
    for argv in cmds:
        assert argv[0] == "python", argv
        before = summaries(workdir)
        is_train = argv[1] == "train.py"
        full = [sys.executable, *argv[1:]]
        resumes = any(a.startswith("resume=") for a in argv)
        if is_train and not resumes:  # a resumed run keeps its saved budget
            full += BUDGET
        full += SCRIPT_BUDGET.get(argv[2] if argv[1] == "-m" else argv[1], [])
        if first_run is not None:  # the README's example run directories stand for a real one
            full = [RUN_DIR.sub(str(first_run), a).replace("<run_dir>", str(first_run)) for a in full]
        proc = run(full, workdir)
        assert proc.returncode == 0, f"{shlex.join(argv)}\n{proc.stderr[-3000:]}"
        if is_train:
            new = summaries(workdir) - before
            population = [a for a in argv if a.startswith("seeds=")]  # a population: a run per seed
            jobs = (6 if "-m" in argv else 0 if resumes  # the README's sweep: 3 seeds x 2 shapings
                    else len(population[0].split(",")) if population else 1)
            assert len(new) == jobs, (argv, new)
            for path in new:
                summary = json.loads(path.read_text())
                assert summary["env_steps"] == 200 and summary["eval_history"]
            if first_run is None:
                first_run = next(iter(new)).parent
                # the default run directory: runs/<env>/<algo>-<shaping>/seed<k>_<time>
                assert first_run.relative_to(workdir).parts[:3] == ("runs", "fetch_reach", "ddpg-ssrs")

    # a resume of a default-directory run continues in that directory and makes no new one
    before = summaries(workdir)
    (first_run / "summary.json").unlink()
    proc = run([sys.executable, "train.py", f"resume={first_run}"], workdir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert json.loads((first_run / "summary.json").read_text())["env_steps"] == 200
    assert summaries(workdir) == before
