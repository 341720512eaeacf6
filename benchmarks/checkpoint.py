"""Checkpoint size and write time with and without the replay buffer, and the time to resume.

    python benchmarks/checkpoint.py [--transitions 100000]

Fills a FetchReach DDPG + SSRS training state with ``--transitions`` collected transitions (random
policy, so this measures storage, not learning), then saves it through the same code path as
``train.py`` (torchrl.checkpoint + integrity record) and restores it into freshly built objects.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")

import torch  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402
from torchrl.checkpoint import CheckpointRotation  # noqa: E402

from ssrs_torchrl.algos import (
    make_backbone,  # noqa: E402
    make_network_factory,  # noqa: E402
)
from ssrs_torchrl.envs import describe_env, make_env  # noqa: E402
from ssrs_torchrl.train.checkpointing import RunState, load_latest_good, make_checkpoint, save_checkpoint  # noqa: E402
from ssrs_torchrl.train.loop import make_replay_buffer  # noqa: E402
from ssrs_torchrl.train.shaping import make_shaping  # noqa: E402

CONF = Path(__file__).resolve().parents[1] / "conf"


def build(cfg):
    env = make_env(cfg.env, seed=0)
    eval_env = make_env(cfg.env, seed=1, obs_stats=None)
    network = make_network_factory(cfg.model)
    backbone = make_backbone(env, cfg.algo, network)
    shaping = make_shaping(cfg.shaping, cfg.augment, describe_env(env), float(cfg.env.base_reward), network=network)
    rb = make_replay_buffer(cfg, shaping.transforms())
    return env, eval_env, backbone, shaping, rb


def dir_size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--transitions", type=int, default=100_000)
    args = parser.parse_args()
    torch.set_num_threads(1)
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=[f"buffer_size={args.transitions}", "env.norm_init_steps=200"])
    env, eval_env, backbone, shaping, rb = build(cfg)
    data = env.rollout(1000, break_when_any_done=False).reshape(-1)
    while len(rb) < args.transitions:  # tile one rollout: the content does not matter for size or speed
        shaping.observe(data)
        rb.extend(data)
    print(f"replay buffer: {len(rb)} transitions")
    for save_buffer in (True, False):
        with tempfile.TemporaryDirectory() as tmp:
            state = RunState()
            ck = make_checkpoint(backbone=backbone, shaping=shaping, rb=rb, envs=[env, eval_env], state=state,
                                 save_buffer=save_buffer)
            rotation = CheckpointRotation(tmp, keep_last=2)
            start = time.perf_counter()
            path = save_checkpoint(rotation, ck, step=1, metadata={})
            write = time.perf_counter() - start
            size = dir_size(path)
            fresh = build(cfg)
            ck2 = make_checkpoint(backbone=fresh[2], shaping=fresh[3], rb=fresh[4], envs=[fresh[0], fresh[1]],
                                  state=RunState(), save_buffer=save_buffer)
            start = time.perf_counter()
            load_latest_good(CheckpointRotation(tmp, keep_last=2), ck2)
            read = time.perf_counter() - start
            print(f"save_buffer={save_buffer!s:<5}  size {size / 2**20:7.1f} MiB   write {write:6.2f} s   "
                  f"verify + restore {read:6.2f} s   restored buffer {len(fresh[4])}")


if __name__ == "__main__":
    main()
