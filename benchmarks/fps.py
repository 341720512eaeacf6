"""Throughput of plain vs SSRS training, in the same sitting: per-component times and end-to-end fps.

    python benchmarks/fps.py [--env fetch_reach] [--algo ddpg] [--frames 4000] [--repeats 2]

Prints milliseconds per replay-buffer sample, backbone update and estimator update, then the
end-to-end env steps per second of ``train()`` (learning phase included, evaluation excluded) for
``shaping=none`` and ``shaping=ssrs``, alternated ``--repeats`` times to average out machine noise.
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

from ssrs_torchrl.algos import make_backbone  # noqa: E402
from ssrs_torchrl.envs import describe_env, make_env  # noqa: E402
from ssrs_torchrl.shaping import make_shaping  # noqa: E402
from ssrs_torchrl.trainer import make_replay_buffer, train  # noqa: E402

CONF = Path(__file__).resolve().parents[1] / "conf"


def compose_cfg(*overrides):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def ms(fn, n=100) -> float:
    fn()
    start = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - start) / n * 1e3


def components(cfg) -> None:
    torch.set_num_threads(int(cfg.threads))
    env = make_env(cfg.env, seed=0)
    info = describe_env(env)
    backbone = make_backbone(env, cfg.algo)
    data = env.rollout(4000, break_when_any_done=False)
    data["next", "reward"][::25] = 0.0 if cfg.env.base_reward != 0 else 1.0  # some labelled rows
    shaping = make_shaping(cfg.shaping, cfg.augment, info, float(cfg.env.base_reward))
    shaping.observe(data)
    plain, ssrs = make_replay_buffer(cfg, []), make_replay_buffer(cfg, shaping.transforms())
    plain.extend(data)
    ssrs.extend(data)
    batch = ssrs.sample()
    print(f"sample, plain buffer        {ms(plain.sample):7.2f} ms")
    print(f"sample, views + relabel     {ms(ssrs.sample):7.2f} ms")
    print(f"backbone update ({cfg.algo.name:>4})      {ms(lambda: backbone.update(batch)):7.2f} ms")
    print(f"estimator update            {ms(lambda: shaping.update(batch, 0)):7.2f} ms")


def end_to_end(args) -> None:
    results = {"none": [], "ssrs": []}
    for _ in range(args.repeats):
        for shaping in results:
            cfg = compose_cfg(f"env={args.env}", f"algo={args.algo}", f"shaping={shaping}", f"total_frames={args.frames}",
                              f"eval_every={10 * args.frames}", "eval_episodes=1", "progress=false", "logger=none")
            with tempfile.TemporaryDirectory() as run_dir:
                summary = train(cfg, run_dir)
            results[shaping].append(summary["fps"])
    for shaping, fps in results.items():
        print(f"end-to-end fps, shaping={shaping:<4}  " + "  ".join(f"{f:6.1f}" for f in fps)
              + f"   mean {sum(fps) / len(fps):6.1f}")
    print(f"ssrs / none = {sum(results['ssrs']) / sum(results['none']):.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="fetch_reach")
    parser.add_argument("--algo", default="ddpg")
    parser.add_argument("--frames", type=int, default=4000)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    components(compose_cfg(f"env={args.env}", f"algo={args.algo}", "shaping=ssrs"))
    end_to_end(args)


if __name__ == "__main__":
    main()
