"""Evaluate a saved policy: ``python -m ssrs_torchrl.evaluate <run dir> [key=value ...]``.

    python -m ssrs_torchrl.evaluate runs/fetch_reach/ddpg-ssrs/seed0_20261213-101500
    python -m ssrs_torchrl.evaluate <run dir> episodes=50 checkpoint=best
    python -m ssrs_torchrl.evaluate <run dir> video=true video_episodes=2

Options (``key=value``):
  episodes        episodes on the run's eval env (default: the run's eval_episodes), played as its
                  eval_exploration says (deterministic unless the run set random)
  checkpoint      latest (default) | best | a checkpoint directory (or its name under <run dir>/checkpoints)
  video           true: record episodes with torchrl's VideoRecorder through a CSVLogger (default false)
  video_episodes  how many of the episodes to record, from the first (default 1)
  video_format    pt (default) | memmap | mp4 (mp4 needs torchcodec and the FFmpeg libraries)
  out             where the result (and videos) go (default: <run dir>/evaluate); checked before anything runs
  searchpath      a config directory of your own methods (as train.py's hydra.searchpath): the modules beside
                  it may build the run; without it only ssrs_torchrl's own builders are allowed

The run's config.yaml is checked as resume= checks it, and nothing in the checkpoint is unpickled: a run
directory from someone else cannot choose the code that runs here (README, "What a run directory is trusted with").

The policy runs as in the run's evaluations (``eval_exploration``) on its separately seeded eval env, restored
with the rest of the checkpoint (read-only: nothing in the run directory but ``evaluate/`` is written).
The result goes to ``<run dir>/evaluate/<checkpoint name>.json``; videos to
``<run dir>/evaluate/<checkpoint name>/videos/episode_<i>_<env step>.<format>`` (a ``pt`` file holds a
uint8 tensor ``[1, T, 3, H, W]``: ``torch.load`` it; every second step at half resolution, 240 × 240 on
Fetch, ~4 MB per 50-step episode).
Fetch renders through MuJoCo: headless, ``MUJOCO_GL=egl`` is used unless it is already set.
"""
from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

from ssrs_torchrl.errors import ConfigError

OPTIONS = {"episodes", "checkpoint", "video", "video_episodes", "video_format", "out", "searchpath"}
VIDEO_FORMATS = ("pt", "memmap", "mp4")


class VideoError(RuntimeError):
    """Recording was asked for and cannot work here; the message says why and what to do."""


def parse_args(argv: list[str]) -> tuple[Path, dict]:
    """``<run dir> [key=value ...]`` → the run directory and the checked options."""
    if not argv or argv[0] in ("-h", "--help"):
        raise ConfigError(__doc__.strip())
    run_dir, opts = Path(argv[0]), {}
    for arg in argv[1:]:
        key, sep, value = arg.partition("=")
        if not sep or key not in OPTIONS:
            raise ConfigError(f"{arg!r}: expected key=value with key one of {sorted(OPTIONS)}")
        opts[key] = value
    out = {"checkpoint": opts.get("checkpoint", "latest"), "video_format": opts.get("video_format", "pt"),
           "out": opts.get("out")}
    for key in ("episodes", "video_episodes"):
        if key in opts:
            if not opts[key].isdigit() or int(opts[key]) < 1:
                raise ConfigError(f"{key}={opts[key]!r}: must be a positive integer")
            out[key] = int(opts[key])
    video = opts.get("video", "false").lower()
    if video not in ("true", "false", "1", "0", "yes", "no"):
        raise ConfigError(f"video={opts['video']!r}: must be true or false")
    out["video"] = video in ("true", "1", "yes")
    out.setdefault("video_episodes", 1)
    if out["video_format"] not in VIDEO_FORMATS:
        raise ConfigError(f"video_format={out['video_format']!r}: choose one of {VIDEO_FORMATS}")
    if not (run_dir / "config.yaml").is_file():
        raise ConfigError(f"{run_dir}: no config.yaml there; pass the directory of a run made by train.py")
    from ssrs_torchrl.registry import allow_search_paths
    from ssrs_torchrl.train.config import check_saved_run

    allow_search_paths([opts["searchpath"]] if opts.get("searchpath") else [])
    check_saved_run(run_dir)  # torch-free: a damaged or edited config is refused in a second
    from ssrs_torchrl.train.rundir import refuse_symlinks

    refuse_symlinks(run_dir)  # evaluate/ (and what it reads) never reached through a link
    check_writable(Path(out["out"]) if out["out"] else run_dir / "evaluate")
    return run_dir, out


def check_writable(folder: Path) -> None:
    """Refuse, before any episode runs, an output directory this process cannot create or write in. Nothing is
    created: a refusal later on (a damaged checkpoint) leaves no empty directory; the probe is a temporary file
    in the nearest directory that exists."""
    import errno
    import tempfile

    existing = next(p for p in (folder, *folder.absolute().parents) if p.exists())
    try:
        if not existing.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(existing))
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise ConfigError(f"cannot write the evaluation's result to {folder} ({err.strerror}): pass out=<a writable "
                          "directory> (a read-only run is evaluated as it is; only the result goes to out=)") from err


def enable_rendering(eval_env) -> None:
    """Let the eval env render ``rgb_array`` frames though :func:`~ssrs_torchrl.envs.make_env` built it
    without a ``render_mode``: MuJoCo (Fetch) and ALE envs read ``render_mode`` when they render."""
    from ssrs_torchrl.envs import gym_envs

    gym_env = gym_envs(eval_env)[0].unwrapped
    gym_env.render_mode = "rgb_array"
    try:
        frame = gym_env.render()
    except Exception as err:  # noqa: BLE001 - the message below says what to do
        raise VideoError(
            f"video=true: the env cannot render headless here ({type(err).__name__}: {err}). Fetch renders "
            f"through MuJoCo's OpenGL backends: set MUJOCO_GL=egl (needs libEGL) or MUJOCO_GL=osmesa (needs "
            f"libOSMesa); MUJOCO_GL is {os.environ.get('MUJOCO_GL')!r} now. Evaluate without video=true meanwhile."
        ) from err
    if frame is None or getattr(frame, "ndim", 0) != 3:
        raise VideoError(f"video=true: render() returned {type(frame).__name__}, not an RGB frame")


def half_resolution(frame):
    """Every second pixel of a rendered frame, as a contiguous copy (MuJoCo's have negative strides)."""
    import numpy as np

    return np.ascontiguousarray(frame[::2, ::2])


def attach_recorder(env, log_dir: Path, exp_name: str, video_format: str):
    """Append a render transform and a :class:`~torchrl.record.VideoRecorder` (writing through a
    :class:`~torchrl.record.loggers.csv.CSVLogger`) to a single env; returns (render switch, recorder)."""
    from torchrl.record import PixelRenderTransform, VideoRecorder
    from torchrl.record.loggers.csv import CSVLogger

    if video_format == "mp4":
        from torchrl.record.loggers.common import _has_torchcodec

        if not _has_torchcodec:
            raise VideoError("video_format=mp4 needs torchcodec (pip install 'torchcodec>=0.10') and the FFmpeg "
                               "shared libraries; video_format=pt needs neither")
    enable_rendering(env)
    logger = CSVLogger(exp_name=exp_name, log_dir=str(log_dir), video_format=video_format)
    render = PixelRenderTransform(preproc=half_resolution)
    recorder = VideoRecorder(logger, tag="episode", skip=2)
    recorder.set_missing_tolerance(True)  # frames stop once the render transform is switched off
    env.append_transform(render)
    env.append_transform(recorder)  # (each episode is seeded before it starts: the same ones as without video)
    return render, recorder


def evaluate_run(run_dir: str | Path, *, episodes: int | None = None, checkpoint: str = "latest", video: bool = False,
                 video_episodes: int = 1, video_format: str = "pt", out: str | Path | None = None) -> dict:
    """Evaluate a run's saved policy deterministically; write and return the result."""
    from torch import cat

    from ssrs_torchrl.envs import make_env, obs_norm_stats
    from ssrs_torchrl.train.loop import episode_returns, episode_successes, evaluate
    from ssrs_torchrl.train.runs import restore_run

    run = restore_run(run_dir, checkpoint=checkpoint, buffer=False)
    cfg = run.cfg
    episodes = int(episodes or cfg.eval_episodes)
    out_dir = Path(out) if out else Path(run_dir) / "evaluate"
    name = run.checkpoint_path.name
    policy, max_steps, seed = run.backbone.eval_policy, int(cfg.env.eval_max_steps), int(cfg.seed)
    exploration = cfg.get("eval_exploration", "deterministic")  # a run from before the key: deterministic
    videos = []
    if video:  # one episode at a time on a single env that renders; the same episodes as the batched eval env
        single = make_env(cfg.env, device=str(cfg.device), obs_stats=obs_norm_stats(run.env))
        render, recorder = attach_recorder(single, out_dir, name, video_format)
        rollouts = []
        for i in range(episodes):
            if i == video_episodes:
                render.switch(False)
            episode = evaluate(single, policy, 1, max_steps, seed=seed, first=i, exploration=exploration)[1]
            rollouts.append(episode.exclude("pixels", ("next", "pixels")))
            if i < video_episodes:
                recorder.dump(suffix=str(i), step=int(run.state.env_steps))
                videos.extend(str(p) for p in sorted((out_dir / name / "videos").glob(f"episode_{i}_{run.state.env_steps}.*")))
        rollout = cat(rollouts)
    else:  # the run's eval env: its copies play the episodes side by side
        rollout = evaluate(run.eval_env, policy, episodes, max_steps, seed=seed, exploration=exploration)[1]
    returns = episode_returns(rollout)
    successes = episode_successes(rollout)
    result = {
        "run_dir": str(run_dir), "checkpoint": name, "checkpoint_path": str(run.checkpoint_path),
        "requested": str(checkpoint), "env": cfg.env.name, "algo": cfg.algo.name, "shaping": cfg.shaping.name,
        "seed": int(cfg.seed), "env_steps": int(run.state.env_steps), "frames": round(int(run.state.env_steps) * run.frame_skip),
        "episodes": episodes, "return": sum(returns) / episodes, "returns": returns,
    }
    if successes:
        result.update(success_rate=sum(successes) / episodes, successes=successes)
    heldout = run.shaping.evaluate(rollout)  # the estimator on these episodes (SSRS only)
    result["shaping_metrics"] = {k: float(v) for k, v in heldout.items()}
    if videos:
        result["videos"] = videos
    path = out_dir / f"{name}.json"
    try:
        from ssrs_torchrl.train.rundir import write_atomic

        out_dir.mkdir(parents=True, exist_ok=True)
        write_atomic(path, json.dumps(result, indent=2))  # its draft opened without following a link
        result["path"] = str(path)
    except OSError as err:  # became unwritable while it ran: the result is still printed
        result["path"] = f"nowhere ({path}: {err.strerror})"
    return result


def main(argv: list[str] | None = None) -> int:
    try:
        run_dir, opts = parse_args(sys.argv[1:] if argv is None else argv)
        if opts["video"]:
            os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported; headless rendering
        from ssrs_torchrl.quiet import quiet_libraries

        quiet_libraries()  # before torchrl and gymnasium_robotics are imported
        result = evaluate_run(run_dir, **opts)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except VideoError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    line = (f"{result['checkpoint']} (env step {result['env_steps']}): return {result['return']:.3f} "
            f"over {result['episodes']} episodes")
    if "success_rate" in result:
        line += f", success rate {result['success_rate']:.3f}"
    print(line)
    for key, value in result["shaping_metrics"].items():
        if math.isfinite(value):
            print(f"  {key} {value:.3f}")
    for video in result.get("videos", []):
        print(f"  video: {video}")
    print(f"written to {result['path']}")
    return 0

