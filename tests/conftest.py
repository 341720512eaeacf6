import os
import re

import pytest
import torch
from tensordict import TensorDict

from ssrs_torchrl.ssrs.estimator import RewardEstimator, RewardSet

os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")
torch.set_num_threads(1)


@pytest.fixture(autouse=True, scope="session")
def _obs_stats_cache(tmp_path_factory):
    """The observation-statistics cache of the tests (and of the runs they start) lives in a fresh directory,
    not the user's ~/.cache."""
    os.environ["SSRS_TORCHRL_CACHE"] = str(tmp_path_factory.mktemp("ssrs_cache"))


def child_env(root) -> dict:
    """The environment of a child process the tests start (train.py, ``-m ssrs_torchrl.…``, tests/_killer.py):
    quiet torchrl, and this checkout's package first on the path, so that a child run from elsewhere does not import
    whatever checkout the environment has installed, editable."""
    paths = (str(root), os.environ.get("PYTHONPATH"))
    return {**os.environ, "RL_LOGGING_LEVEL": "WARNING", "PYTHONPATH": os.pathsep.join(p for p in paths if p)}


#: run a child Python with these flags and pass its stderr to :func:`imported_torch`: a check that a refusal came
#: "before anything heavy starts" without a clock (a timed assertion fails on a loaded machine)
IMPORT_LOG = ["-X", "importtime"]


def imported_torch(stderr: str) -> bool:
    """Whether a child run with :data:`IMPORT_LOG` imported torch (at any depth of its import tree)."""
    return re.search(r"^import time:.*\|\s+torch$", stderr, flags=re.M) is not None


def set_constant_logits(estimator: RewardEstimator, logits) -> None:
    """Make both heads output ``logits`` for every input (zero last-layer weights, bias = logits)."""
    logits = torch.as_tensor(logits, dtype=torch.float32)
    for head in (estimator.net.q_head, estimator.net.v_head):
        last = [m for m in head.modules() if isinstance(m, torch.nn.Linear)][-1]
        with torch.no_grad():
            last.weight.zero_()
            last.bias.copy_(logits)


@pytest.fixture
def reward_set():
    z = RewardSet(3, base_reward=0.0)
    z.update(torch.tensor([1.0, 5.0]))
    return z


@pytest.fixture
def estimator(reward_set):
    torch.manual_seed(0)
    return RewardEstimator(4, 2, reward_set)


def make_batch(n=16, obs_dim=4, action_dim=2, rewards=None, seed=0):
    g = torch.Generator().manual_seed(seed)
    if rewards is None:
        rewards = torch.zeros(n)
    rewards = torch.as_tensor(rewards, dtype=torch.float32).reshape(-1, 1)
    n = rewards.shape[0]
    return TensorDict(
        {
            "state": torch.randn(n, obs_dim, generator=g),
            "action": torch.randn(n, action_dim, generator=g),
            ("next", "state"): torch.randn(n, obs_dim, generator=g),
            ("next", "reward"): rewards,
            ("next", "done"): torch.zeros(n, 1, dtype=torch.bool),
        },
        [n],
    )


@pytest.fixture
def batch():
    return make_batch
