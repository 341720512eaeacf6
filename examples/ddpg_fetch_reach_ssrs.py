"""DDPG on FetchReach in a plain TorchRL loop, with SSRS added: the lines marked ``# SSRS`` are all it takes.

    python examples/ddpg_fetch_reach_ssrs.py --frames 20000

The collector, the replay buffer, ``DDPGLoss`` and ``SoftUpdate`` are torchrl's own; SSRS contributes a replay-buffer
transform (sampled batches carry the shaped reward where ``DDPGLoss`` reads it), ``observe`` after each collection
and ``step`` after each backbone update. docs/own_loop.md walks through it.
"""
import argparse
import logging

import gymnasium as gym
import gymnasium_robotics
import torch
from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.envs import CatTensors, Compose, DoubleToFloat, GymEnv, ObservationNorm, TransformedEnv
from torchrl.modules import MLP, AdditiveGaussianModule, ValueOperator
from torchrl.objectives import DDPGLoss, SoftUpdate, ValueEstimators

from ssrs_torchrl import SSRS

logging.getLogger("torchrl").setLevel(logging.WARNING)  # no INFO line per buffer
GOAL_KEYS = ["observation", "achieved_goal", "desired_goal"]


def make_env(seed: int) -> TransformedEnv:
    gym.register_envs(gymnasium_robotics)
    norm = ObservationNorm(in_keys=["state"], standard_normal=True)  # DDPG needs it on Fetch
    env = TransformedEnv(GymEnv("FetchReach-v4"),
                         Compose(DoubleToFloat(), CatTensors(GOAL_KEYS, "state", del_keys=False), norm))
    env.set_seed(seed)
    norm.init_stats(num_iter=1000, reduce_dim=0, cat_dim=0)  # statistics of 1000 random steps
    norm.scale.data.clamp_(min=0.01)  # a near-constant feature is not blown up
    return env


def main(total_frames: int = 20_000, init_random_frames: int = 1_000, frames_per_batch: int = 50, updates_per_batch: int = 25,
         batch_size: int = 256, seed: int = 0, **ssrs_options) -> dict:
    """Train; returns counts of what SSRS did. ``ssrs_options`` go to :class:`SSRS` (e.g. ``update_every=5``)."""
    torch.manual_seed(seed)
    torch.set_num_threads(1)
    env = make_env(seed)
    act_dim = env.action_spec.shape[-1]

    actor = TensorDictModule(nn.Sequential(MLP(out_features=act_dim, num_cells=[256, 256]), nn.Tanh()),
                             in_keys=["state"], out_keys=["action"])
    critic = ValueOperator(MLP(out_features=1, num_cells=[256, 256]), in_keys=["state", "action"])
    actor(env.reset())  # materialise the lazy layers
    critic(actor(env.reset()))
    explore = TensorDictSequential(actor, AdditiveGaussianModule(env.action_spec, sigma_init=0.2, sigma_end=0.2))
    loss = DDPGLoss(actor, critic, delay_actor=True, delay_value=True)
    loss.make_value_estimator(ValueEstimators.TD0, gamma=0.98)
    target = SoftUpdate(loss, tau=0.05)
    optim = torch.optim.Adam([*loss.actor_network_params.flatten_keys().values(),
                              *loss.value_network_params.flatten_keys().values()], lr=1e-3)

    ssrs = SSRS.from_env(env, base_reward=-1.0, obs_key="state", seed=seed, **ssrs_options)  # SSRS: r0 = -1, "not reached"
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(100_000), batch_size=batch_size)
    for transform in ssrs.transforms(loss):  # SSRS: sampled batches carry the shaped reward the loss reads
        rb.append_transform(transform)

    collector = Collector(env, explore, frames_per_batch=frames_per_batch, total_frames=total_frames,
                          init_random_frames=init_random_frames, auto_register_policy_transforms=False)
    stats = {"env_steps": 0, "sampled_rows": 0, "shaped_rows": 0, "estimator_losses": [], "successes": []}
    for data in collector:
        data = data.reshape(-1)
        ssrs.observe(data)  # SSRS: Z grows, rewarded transitions go to its labelled store
        rb.extend(data)
        stats["env_steps"] += data.numel()
        done = data["next", "done"].reshape(-1)
        stats["successes"] += (data["next", "reward"].reshape(-1)[done] == 0).tolist()
        if stats["env_steps"] < init_random_frames:
            continue
        for _ in range(updates_per_batch):
            batch = rb.sample()
            out = loss(batch)
            optim.zero_grad()
            (out["loss_actor"] + out["loss_value"]).backward()
            optim.step()
            target.step()
            metrics = ssrs.step(batch)  # SSRS: an estimator step when one is due (every 25 updates)
            stats["sampled_rows"] += batch.numel()
            stats["shaped_rows"] += int(batch["next", "shaped"].sum())
            if "ssrs/loss" in metrics:
                stats["estimator_losses"].append(float(metrics["ssrs/loss"]))
        if stats["env_steps"] % 2_000 == 0:
            recent = stats["successes"][-40:]
            print(f"env step {stats['env_steps']}: success rate {sum(recent) / max(len(recent), 1):.2f} (last 40 episodes), "
                  f"Z = {ssrs.reward_set.values[ssrs.reward_set.mask].tolist()}, "
                  f"shaped {stats['shaped_rows'] / max(stats['sampled_rows'], 1):.2%} of sampled rows", flush=True)
    collector.shutdown()
    env.close()
    stats.update(reward_set_size=len(ssrs.reward_set), estimator_steps=int(ssrs.estimator_updates),
                 labelled=len(ssrs.labelled))
    return stats


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20_000, help="env steps to collect")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    result = main(total_frames=args.frames, seed=args.seed)
    print(f"done: {result['env_steps']} env steps, |Z| = {result['reward_set_size']}, {result['estimator_steps']} estimator "
          f"steps, {result['shaped_rows']} of {result['sampled_rows']} sampled rows shaped")
