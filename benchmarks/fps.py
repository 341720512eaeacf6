"""Throughput of plain vs SSRS training: now part of ``benchmarks/perf.py``, which this runs.

    python benchmarks/fps.py [--env fetch_reach|venture] [--algo ddpg|c51|discrete_sac] [--frames N] [--repeats R]

is ``python benchmarks/perf.py --only <config> --settings issue --learn N --rounds R --skip startup,checkpoint``.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

CONFIGS = {("fetch_reach", "ddpg"): "fetch_ddpg", ("venture", "c51"): "venture_c51",
           ("venture", "discrete_sac"): "venture_dsac"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="fetch_reach")
    parser.add_argument("--algo", default="ddpg")
    parser.add_argument("--frames", type=int, default=1000, help="learning-phase env steps (x4 on Venture)")
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    config = CONFIGS.get((args.env, args.algo))
    if config is None:
        raise SystemExit(f"no benchmark configuration for env={args.env} algo={args.algo}; choose one of {sorted(CONFIGS)}")
    perf = Path(__file__).resolve().with_name("perf.py")
    sys.exit(subprocess.call([sys.executable, str(perf), "--only", config, "--settings", "issue",
                              "--learn", str(args.frames), "--rounds", str(args.repeats), "--skip", "startup,checkpoint"]))


if __name__ == "__main__":
    main()
