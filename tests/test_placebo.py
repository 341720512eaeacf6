"""The placebo arm (``shaping=placebo``): a random share of the sampled unlabelled rows gets the rewarded value."""
import csv
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from ssrs_torchrl.train.shaping.placebo import PlaceboRelabel

ROOT = Path(__file__).resolve().parents[1]


def test_the_placebo_shapes_its_share_of_unlabelled_rows_with_the_rewarded_value():
    n = 20_000
    reward = torch.full((n, 1), -1.0)
    reward[:2000] = 0.0  # the rewarded rows (r0 = -1, as on Fetch)
    reward[2000:2100] = -0.5  # another reward, below the largest
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(n), batch_size=n)
    placebo = PlaceboRelabel(-1.0, fraction=0.05, seed=0)
    rb.append_transform(placebo)
    rb.extend(TensorDict({("next", "reward"): reward}, [n]))
    assert not rb.sample()["next", "shaped"].any()  # no reward observed yet: nothing to give
    placebo.observe(reward)
    assert placebo.rewarded.item() == 0.0
    batch = rb.sample()
    env, out, flag = batch["next", "reward_env"], batch["next", "reward"], batch["next", "shaped"]
    unlabelled = env == -1.0
    assert torch.equal(out[~unlabelled], env[~unlabelled])  # rewarded rows keep their reward
    assert (out[flag] == 0.0).all() and flag[~unlabelled].sum() == 0  # the rewarded value, on unlabelled rows only
    share = flag[unlabelled].float().mean().item()
    assert abs(share - 0.05) < 4 * (0.05 * 0.95 / unlabelled.sum().item()) ** 0.5  # binomial, 4 sd
    stored = rb.storage.get(slice(0, n))["next", "reward"]
    assert torch.equal(stored, reward)  # the buffer's env rewards never change


def test_a_placebo_fraction_outside_its_range_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"fraction=0 must lie in \(0, 1\]"):
        PlaceboRelabel(0.0, fraction=0)
    out = subprocess.run([sys.executable, str(ROOT / "train.py"), "shaping=placebo", "shaping.fraction=1.5",
                          f"hydra.run.dir={tmp_path / 'x'}"], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 2 and "shaping.fraction=1.5" in out.stderr, out.stderr[-2000:]


@pytest.mark.slow
def test_a_placebo_run_holds_its_share_on_fetch_reach(tmp_path):
    run = tmp_path / "run"
    out = subprocess.run([sys.executable, str(ROOT / "train.py"), "+arm=placebo_0.02", "total_frames=1500",
                          "init_random_frames=500", "eval_every=1500", "eval_episodes=1", "batch_size=64",
                          "progress=false", f"hydra.run.dir={run}"], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    rows = list(csv.reader((run / "metrics" / "scalars" / "placebo" / "unlabelled_shaped_fraction.csv").open()))
    shares = [float(r[1]) for r in rows]
    assert len(shares) > 10 and abs(sum(shares) / len(shares) - 0.02) < 0.01  # FetchReach meets its reward at once


class _Run:
    """What ``paired.arm_name`` reads of a run: its shaping and config keys."""

    def __init__(self, shaping, **keys):
        self.shaping, self.keys = shaping, keys

    def get(self, key, default=None):
        return self.keys.get(key, default)


def test_the_analysis_names_the_confirmatory_arms_apart():
    from ssrs_torchrl.analysis.paired import arm_name

    supervised = {"shaping.beta": 0.0, "shaping.monotonicity": False}
    names = [arm_name(_Run("ssrs", **{"shaping.target_shaped_fraction": 0.02})),
             arm_name(_Run("ssrs", **supervised, **{"shaping.target_shaped_fraction": 0.02})),
             arm_name(_Run("ssrs", **supervised)), arm_name(_Run("ssrs")),
             arm_name(_Run("placebo", **{"shaping.fraction": 0.02})),
             arm_name(_Run("ssrs", **{"shaping.target_shaped_fraction": 0.005}))]
    assert names == ["ssrs_target_0.02", "supervised_target_0.02", "supervised", "ssrs", "placebo_0.02",
                     "ssrs_target_0.005"]
