"""The training loop: collect → extend → sample (views, relabel) → backbone and estimator updates → evaluate → log."""
from __future__ import annotations

import json
import random
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.envs import EnvBase, ExplorationType, set_exploration_type
from torchrl.envs.transforms import Compose, RewardScaling, SignTransform
from torchrl.record.loggers import get_logger
from tqdm.auto import tqdm

import ssrs_torchrl
from ssrs_torchrl.algos import make_backbone
from ssrs_torchrl.config import validate_config
from ssrs_torchrl.envs import check_base_reward, describe_env, make_env, obs_norm_stats
from ssrs_torchrl.shaping import make_shaping


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def make_reward_scale(cfg: DictConfig, reward_key) -> list:
    """What the backbone sees after shaping: sign (``clip``), ``× reward_scale_factor`` (``scale``) or raw.

    Appended after the relabel transform, so Z and the estimator keep the raw env rewards.
    """
    mode = cfg.reward_scale
    if mode == "clip":
        return [SignTransform(in_keys=[reward_key])]
    if mode == "scale":
        return [RewardScaling(loc=0.0, scale=float(cfg.reward_scale_factor), in_keys=[reward_key])]
    return []


def make_replay_buffer(cfg: DictConfig, transforms) -> TensorDictReplayBuffer:
    return TensorDictReplayBuffer(
        storage=LazyTensorStorage(int(cfg.buffer_size)),
        batch_size=int(cfg.batch_size),
        transform=Compose(*transforms) if transforms else None,
    )


def make_collector(cfg: DictConfig, env: EnvBase, policy) -> Collector:
    return Collector(
        env,
        policy,
        frames_per_batch=int(cfg.frames_per_batch),
        total_frames=int(cfg.total_frames),
        init_random_frames=int(cfg.init_random_frames),
        device=cfg.device,
        auto_register_policy_transforms=False,
    )


def make_logger(cfg: DictConfig, run_dir: Path):
    """torchrl logger writing under ``<run dir>/metrics`` (``None`` when ``logger.backend`` is empty)."""
    if not cfg.logger.backend:
        return None
    options = OmegaConf.to_container(cfg.logger.options) if "options" in cfg.logger else {}
    return get_logger(cfg.logger.backend, logger_name=str(run_dir), experiment_name="metrics", **options)


@torch.no_grad()
def evaluate(env: EnvBase, policy, episodes: int, max_steps: int = 100_000) -> tuple[dict, TensorDictBase]:
    """Deterministic evaluation: mean episode return and, where reported, the final-step success rate."""
    returns, successes, rollouts = [], [], []
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        for _ in range(episodes):
            rollout = env.rollout(max_steps, policy, break_when_any_done=True)
            returns.append(rollout["next", "reward"].sum().item())
            if ("next", "is_success") in rollout.keys(True):
                successes.append(float(rollout["next", "is_success"][-1]))
            rollouts.append(rollout)
    metrics = {"eval/return": float(np.mean(returns))}
    if successes:
        metrics["eval/success_rate"] = float(np.mean(successes))
    return metrics, torch.cat(rollouts)


def _episode_metrics(data: TensorDictBase) -> dict:
    done = data["next", "done"].reshape(-1)
    if not done.any():
        return {}
    metrics = {"train/episode_return": data["next", "episode_reward"].reshape(-1)[done].mean()}
    if ("next", "is_success") in data.keys(True):
        metrics["train/success_rate"] = data["next", "is_success"].reshape(-1)[done].float().mean()
    return metrics


def _versions() -> dict:
    import tensordict
    import torchrl

    return {"torch": torch.__version__, "torchrl": torchrl.__version__, "tensordict": tensordict.__version__,
            "ssrs_torchrl": ssrs_torchrl.__version__}


def train(cfg: DictConfig, run_dir: str | Path) -> dict:
    """Run one training job described by ``cfg`` and write metrics and ``summary.json`` to ``run_dir``."""
    validate_config(cfg)  # before anything heavy
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(int(cfg.threads))
    seed = int(cfg.seed)
    seed_everything(seed)

    env = make_env(cfg.env, seed=seed, device=cfg.device)
    eval_env = make_env(cfg.env, seed=seed + 10_000, device=cfg.device, obs_stats=obs_norm_stats(env))
    check_base_reward(eval_env, float(cfg.env.base_reward))
    frame_skip = int(cfg.env.get("frame_skip", 1))
    info = describe_env(env, frame_skip)

    backbone = make_backbone(env, cfg.algo)
    shaping = make_shaping(cfg.shaping, cfg.augment, info, float(cfg.env.base_reward), seed=seed)
    if shaping.backbone_reward_key != backbone.reward_key:
        backbone.use_reward_key(shaping.backbone_reward_key)
    rb = make_replay_buffer(cfg, shaping.transforms() + make_reward_scale(cfg, backbone.reward_key))
    collector = make_collector(cfg, env, backbone.explore_policy)
    logger = make_logger(cfg, run_dir)
    OmegaConf.save(cfg, run_dir / "config.yaml", resolve=True)

    # locals for the hot loop
    updates_per_batch = max(1, round(int(cfg.frames_per_batch) * float(cfg.utd)))
    init_random, eval_every, eval_episodes = int(cfg.init_random_frames), int(cfg.eval_every), int(cfg.eval_episodes)
    eval_max_steps = int(cfg.env.eval_max_steps)
    env_steps, updates, next_eval = 0, 0, eval_every
    history, best = [], {"eval/return": -float("inf"), "eval/success_rate": -float("inf")}
    start = time.perf_counter()
    pbar = tqdm(total=int(cfg.total_frames), unit="step", disable=not cfg.progress, dynamic_ncols=True)

    for data in collector:
        data = data.reshape(-1)
        shaping.observe(data)
        rb.extend(data)
        env_steps += data.numel()
        shaping_metrics = shaping.after_extend(rb, env_steps, env_steps / int(cfg.total_frames))
        backbone.step_exploration(data.numel())
        sums = defaultdict(float)
        n = defaultdict(int)
        if env_steps >= init_random and len(rb) >= int(cfg.batch_size):
            for _ in range(updates_per_batch):
                batch = rb.sample()
                metrics = backbone.update(batch)
                metrics.update(shaping.update(batch, updates))
                updates += 1
                for k, v in metrics.items():
                    sums[k] += float(v)
                    n[k] += 1
        metrics = {k: sums[k] / n[k] for k in sums}
        metrics.update(shaping_metrics)
        metrics.update({k: float(v) for k, v in _episode_metrics(data).items()})
        elapsed = time.perf_counter() - start
        metrics["time/fps"] = env_steps / elapsed
        metrics["train/updates"] = updates
        if env_steps >= next_eval or env_steps >= int(cfg.total_frames):
            next_eval += eval_every
            eval_metrics, rollout = evaluate(eval_env, backbone.eval_policy, eval_episodes, eval_max_steps)
            eval_metrics.update({k: float(v) for k, v in shaping.evaluate(rollout).items()})
            for key in ("eval/return", "eval/success_rate"):
                if key in eval_metrics:
                    best[key] = max(best[key], eval_metrics[key])
                    eval_metrics[key.replace("eval/", "eval/best_")] = best[key]
            history.append({"env_steps": env_steps, **eval_metrics})
            metrics.update(eval_metrics)
            pbar.set_postfix(
                {"fps": f"{metrics['time/fps']:.0f}", "return": f"{eval_metrics['eval/return']:.1f}",
                 **({"success": f"{eval_metrics['eval/success_rate']:.2f}"} if "eval/success_rate" in eval_metrics else {})}
            )
        if logger is not None:
            for k, v in metrics.items():
                logger.log_scalar(k, v, step=env_steps)
        pbar.update(data.numel())
    pbar.close()
    collector.shutdown()
    wall = time.perf_counter() - start
    summary = _summary(cfg, history, env_steps, frame_skip, wall, updates)
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _summary(cfg, history, env_steps, frame_skip, wall, updates) -> dict:
    final = history[-1]
    summary = {
        "env": cfg.env.name, "algo": cfg.algo.name, "shaping": cfg.shaping.name, "seed": int(cfg.seed),
        "env_steps": env_steps, "frames": env_steps * frame_skip, "updates": updates,
        "best_eval_return": max(h["eval/return"] for h in history),
        "final_eval_return": final["eval/return"],
    }
    if "eval/success_rate" in final:
        rates = [h["eval/success_rate"] for h in history]
        summary["best_eval_success_rate"] = max(rates)
        summary["final_eval_success_rate"] = final["eval/success_rate"]
        hit = [h["env_steps"] for h in history if h["eval/success_rate"] >= 0.9]
        summary["env_steps_to_success_0.9"] = hit[0] if hit else None
    summary.update({"wall_time_s": wall, "fps": env_steps / wall, "versions": _versions(),
                    "eval_history": history})
    return summary
