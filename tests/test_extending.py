"""docs/extending.md, tried: a new shaping, a new backbone and a new kind of network are a module and a yaml
each, an env of an existing family is one yaml; all train through the real command line, nothing else edited."""
import csv
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TINY = ["total_frames=200", "init_random_frames=100", "eval_every=200", "eval_episodes=1", "batch_size=32",
        "progress=false"]

MODULE = '''
"""A toy shaping (a constant bonus on every sampled reward), a toy backbone (DDPG under another name) and a
toy kind of network (softsign MLPs that note each network they build in networks.txt)."""
import torch
from torch import nn
from torchrl.envs.transforms import Transform
from torchrl.modules import MLP

from ssrs_torchrl.algos.ddpg import make_ddpg
from ssrs_torchrl.train.shaping import Shaping


class Bonus(Transform):
    def __init__(self, bonus):
        super().__init__(in_keys=[("next", "reward")], out_keys=[("next", "reward")])
        self.bonus = bonus

    def forward(self, td):
        td.set(("next", "reward"), td.get(("next", "reward")) + self.bonus)
        return td


class BonusShaping(Shaping):
    name = "bonus"

    def __init__(self, cfg, ctx):
        super().__init__()
        self.bonus, self.base_reward = float(cfg.bonus), ctx.base_reward

    def transforms(self):
        return [Bonus(self.bonus)]

    def update(self, batch, step):
        return {"bonus/reward_seen": batch.get(("next", "reward")).mean()}


def make_toy_ddpg(env, cfg, *, network):
    return make_ddpg(env, cfg, network=network)


def make_softsign(cfg):
    def factory(*, out_features, num_cells, in_features=None, dropout=None):
        with open(cfg.log, "a") as f:
            f.write(f"{in_features} {out_features} {list(num_cells)}\\n")
        return MLP(in_features=in_features, out_features=out_features, num_cells=list(num_cells),
                   activation_class=nn.Softsign, dropout=dropout)
    return factory
'''

SHAPING_YAML = """
name: bonus
_registry_: {builder: 'toy_methods:BonusShaping'}
bonus: 5.0
"""
ENV_YAML = """
name: reach_again
family: fetch
_registry_: {builder: 'ssrs_torchrl.envs:make_fetch_env', schema: 'ssrs_torchrl.schema:ENV'}
id: FetchReach-v4
action_type: continuous
base_reward: -1.0
n_z: 2
reward_scale: none
normalize_obs: true
norm_init_steps: 2000
eval_max_steps: 50
"""
MODEL_YAML = """
name: softsign
_registry_: {builder: 'toy_methods:make_softsign'}
log: networks.txt
"""


@pytest.fixture(scope="module")
def extension(tmp_path_factory):
    """A user's own directory: the module and the config nodes, found through Hydra's search path."""
    root = tmp_path_factory.mktemp("extension")
    (root / "toy_methods.py").write_text(MODULE)
    for group, name, text in (("shaping", "bonus", SHAPING_YAML), ("env", "reach_again", ENV_YAML),
                              ("model", "softsign", MODEL_YAML)):
        (root / "conf" / group).mkdir(parents=True, exist_ok=True)
        (root / "conf" / group / f"{name}.yaml").write_text(textwrap.dedent(text))
    ddpg = (ROOT / "conf" / "algo" / "ddpg.yaml").read_text()
    algo = ddpg.replace("name: ddpg", "name: toy_ddpg").replace("ssrs_torchrl.algos.ddpg:make_ddpg", "toy_methods:make_toy_ddpg")
    (root / "conf" / "algo").mkdir(exist_ok=True)
    (root / "conf" / "algo" / "toy_ddpg.yaml").write_text(algo)
    return root


def train(extension, run_dir, *overrides):
    env = {**os.environ, "PYTHONPATH": f"{extension}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    return subprocess.run(
        [sys.executable, str(ROOT / "train.py"), f"hydra.searchpath=[file://{extension / 'conf'}]", *overrides, *TINY,
         f"hydra.run.dir={run_dir}"], capture_output=True, text=True, env=env, cwd=extension, timeout=600)


@pytest.mark.slow
def test_a_new_shaping_and_a_new_backbone_train_through_the_cli(extension, tmp_path):
    proc = train(extension, tmp_path / "run", "shaping=bonus", "algo=toy_ddpg", "env.norm_init_steps=200")
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert (summary["algo"], summary["shaping"], summary["env_steps"]) == ("toy_ddpg", "bonus", 200)
    assert summary["updates"] > 0
    seen = [float(v) for _, v in csv.reader((tmp_path / "run" / "metrics" / "scalars" / "bonus" / "reward_seen.csv").open())]
    assert seen and all(4.0 <= v <= 5.0 for v in seen)  # FetchReach's −1 / 0 plus the bonus: the plug-in's transform ran


@pytest.mark.slow
def test_an_env_of_an_existing_family_is_one_yaml(extension, tmp_path):
    proc = train(extension, tmp_path / "run", "env=reach_again", "shaping=none", "env.norm_init_steps=200")
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["env"] == "reach_again" and "best_eval_success_rate" in summary


def test_a_requirement_declared_in_the_yaml_is_checked(extension, tmp_path):
    proc = train(extension, tmp_path / "run", "env=venture", "algo=toy_ddpg", "shaping=none")
    assert proc.returncode == 2
    assert "algo=toy_ddpg needs continuous actions" in proc.stderr


@pytest.mark.slow
def test_a_new_kind_of_network_builds_every_network_of_the_run(extension, tmp_path):
    log = tmp_path / "networks.txt"
    proc = train(extension, tmp_path / "run", "model=softsign", f"model.log={log}", "env.norm_init_steps=200")
    assert proc.returncode == 0, proc.stderr[-3000:]
    built = sorted(log.read_text().splitlines())
    # DDPG's actor (4 actions) and critic (1 value), lazy, 256x256; the estimator's R_Q(s, a) and R_V(s) heads
    # over N_z = 2 rewards, 128-64-32 (FetchReach's state: 10 observation + 3 achieved + 3 desired goal features)
    assert built == sorted(["None 4 [256, 256]", "None 1 [256, 256]", "20 2 [128, 64, 32]", "16 2 [128, 64, 32]"])
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["env_steps"] == 200
    # evaluate trusts a method of one's own only when told where its configs are, as train.py does
    env = {**os.environ, "PYTHONPATH": f"{extension}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    evaluate = [sys.executable, "-m", "ssrs_torchrl.evaluate", str(tmp_path / "run"), "episodes=1"]
    proc = subprocess.run(evaluate, capture_output=True, text=True, env=env, cwd=extension, timeout=600)
    assert proc.returncode == 2 and "model._registry_.builder='toy_methods:make_softsign' names a module" in proc.stderr
    proc = subprocess.run([*evaluate, f"searchpath={extension / 'conf'}"], capture_output=True, text=True, env=env,
                          cwd=extension, timeout=600)
    assert proc.returncode == 0 and "return" in proc.stdout, proc.stderr[-2000:]
