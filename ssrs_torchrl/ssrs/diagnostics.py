"""Where shaped rewards land: the distance from each unlabelled transition to the next env reward of its
episode, the shaped share per distance, and the lift over transitions with no reward ahead.

Useful shaping concentrates just before rewards: a lift well above 1 at small distances says the
estimator marks the approach to a reward, a lift near 1 says it shapes at random.
"""
from __future__ import annotations

import torch

#: upper edges of the distance bins (steps to the next reward); past the last: ``32+``; no reward: ``never``
EDGES = (1, 2, 4, 8, 16, 31)
BINS = ("d1", "d2", "d3-4", "d5-8", "d9-16", "d17-31", "d32+", "never")
LIFT_AT = (1, 4, 16)


def steps_to_next_reward(rewarded: torch.Tensor, done: torch.Tensor) -> torch.Tensor:
    """For each step of concatenated episodes, the steps until the next rewarded transition of the same
    episode (1: the next transition is rewarded), ``inf`` where none follows. ``done`` marks episode ends.

    Examples:
        >>> rewarded = torch.tensor([0, 0, 1, 0, 0, 0, 1, 0], dtype=torch.bool)
        >>> done = torch.tensor([0, 0, 0, 1, 0, 0, 0, 1], dtype=torch.bool)
        >>> steps_to_next_reward(rewarded, done)
        tensor([2., 1., inf, inf, 2., 1., inf, inf])
    """
    rewarded, done = rewarded.reshape(-1), done.reshape(-1)
    t = torch.arange(rewarded.numel())
    # each step's sentinel is one past its episode's end: nothing later in another episode can be smaller
    ends = torch.where(done, t + 1, torch.full_like(t, rewarded.numel()))
    episode_end = ends.flip(0).cummin(0).values.flip(0)
    candidate = torch.where(rewarded, t, episode_end)
    nxt = torch.cat([candidate[1:], candidate.new_tensor([rewarded.numel()])])  # strictly after t
    nxt = torch.minimum(nxt.flip(0).cummin(0).values.flip(0), episode_end)
    return torch.where(nxt < episode_end, (nxt - t).float(), torch.full_like(t, torch.inf, dtype=torch.float))


def landing_metrics(shaped: torch.Tensor, unlabelled: torch.Tensor, distance: torch.Tensor) -> dict[str, float]:
    """Shaped share of the unlabelled transitions per distance bin (``landing/<bin>``, empty bins left
    out) and ``lift_d<k>`` = P(shaped | d ≤ k) / P(shaped | no reward ahead), each share smoothed
    as (shaped + 1) / (n + 2) so that an unshaped bin gives a finite ratio; a lift is left out when
    either side has no transition (no reward in the rollouts, or a reward ahead of every step)."""
    shaped, unlabelled, distance = shaped.reshape(-1), unlabelled.reshape(-1), distance.reshape(-1)
    shaped, distance = shaped[unlabelled].float(), distance[unlabelled]
    finite = torch.isfinite(distance)
    index = torch.where(finite, torch.bucketize(distance.clamp_max(1e6), torch.tensor(EDGES, dtype=distance.dtype)),
                        torch.full_like(distance, len(BINS) - 1, dtype=torch.long))
    counts = torch.bincount(index, minlength=len(BINS)).float()
    hits = torch.bincount(index, weights=shaped, minlength=len(BINS))
    metrics = {f"landing/{name}": float(hits[i] / counts[i]) for i, name in enumerate(BINS) if counts[i] > 0}
    if counts[-1] == 0:  # no transition without a reward ahead: no baseline to lift over
        return metrics
    never = (hits[-1] + 1) / (counts[-1] + 2)
    for k in LIFT_AT:
        near = finite & (distance <= k)
        if near.any():
            metrics[f"lift_d{k}"] = float((shaped[near].sum() + 1) / (near.sum() + 2) / never)
    return metrics


def rank_correlation(x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """Spearman's ρ of two 1-d tensors: Pearson's r of their ranks, ties given their average rank (as
    ``scipy.stats.spearmanr``); NaN where either side is constant.

    Examples:
        >>> rank_correlation(torch.tensor([1.0, 2.0, 3.0, 4.0]), torch.tensor([10.0, 20.0, 30.0, 1000.0]))
        tensor(1.)
        >>> rank_correlation(torch.tensor([1.0, 2.0, 2.0, 3.0]), torch.tensor([3.0, 2.0, 1.0, 0.0]))
        tensor(-0.9487)
    """
    def ranks(v: torch.Tensor) -> torch.Tensor:
        _, inverse, counts = torch.unique(v.reshape(-1).double(), return_inverse=True, return_counts=True)
        ends = counts.cumsum(0)
        return ((ends - counts + ends + 1) / 2)[inverse]  # 1-based average rank of each tie group

    rx, ry = ranks(x), ranks(y)
    rx, ry = rx - rx.mean(), ry - ry.mean()
    return ((rx * ry).sum() / (rx.norm() * ry.norm())).float()


def oracle_reward(rollout) -> torch.Tensor | None:
    """The dense twin's reward of each transition up to a monotone map: minus the distance from the goal
    reached after the step to the desired goal (FetchPushDense rewards it as is, PointMaze's Dense twins
    exp(−distance): ranks, and so :func:`rank_correlation`, are the same). ``None`` without goal keys."""
    keys = rollout.keys(True)
    if ("next", "achieved_goal") not in keys or "desired_goal" not in keys:
        return None
    return -(rollout.get(("next", "achieved_goal")) - rollout.get("desired_goal")).norm(dim=-1).reshape(-1)
