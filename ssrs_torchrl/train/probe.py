"""One fixed probe set of transitions per maze task, shared by every arm: what a learned reward ranks.

A learned reward's rank correlation with the dense twin's (ρ) means little when each arm is scored on its own
policy's states: an arm that never reaches the goal is scored on other data than one that sits there. The probe
set is drawn once per task, from a fixed seed that no run's seed enters: ``episodes`` (start cell, goal cell)
pairs over the maze's free cells (a quarter of them with the goal in the start cell, so that rewarded rows are
not rare), each played for ``steps`` uniform-random actions from gymnasium-robotics' own reset. Every arm, at
every seed and evaluation, is scored on these same transitions, normalised by its own run's state statistics.

Two references are scored on it with the learned rewards:

* ``oracle``: the dense twin's reward, exp(−distance to the goal) (PointMaze ``*Dense``);
* ``oracle_maze``: minus the shortest-path distance through the maze's free cells, which walls lengthen
  (exp(−distance) ignores them: a goal behind a wall looks near).

:func:`probe_baselines` gives the sparse indicator's own ρ against both (a smooth classifier of "within 0.45 of
the goal" ranks by distance, so ρ ≈ 0.8 alone shows little): a learned reward adds something only above it.
"""
from __future__ import annotations

from collections import deque

import numpy as np
import torch
from tensordict import TensorDict

from ssrs_torchrl.envs import FETCH_KEYS, STATE_KEY
from ssrs_torchrl.ssrs.diagnostics import rank_correlation

#: the probe's seed: fixed, so every run of a task (any arm, any seed) scores the same transitions
PROBE_SEED = 20_261_222
PROBE_KEYS = ("oracle", "oracle_maze")


def _free_cells(maze_map) -> list[tuple[int, int]]:
    return [(r, c) for r, row in enumerate(maze_map) for c, v in enumerate(row) if v != 1]


def _cell_steps(maze_map, goal: tuple[int, int]) -> dict[tuple[int, int], int]:
    """Breadth-first cell distances from ``goal`` through free cells (4-neighbourhood)."""
    free, steps, queue = set(_free_cells(maze_map)), {goal: 0}, deque([goal])
    while queue:
        r, c = queue.popleft()
        for nxt in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if nxt in free and nxt not in steps:
                steps[nxt] = steps[(r, c)] + 1
                queue.append(nxt)
    return steps


def maze_distance(maze, position: np.ndarray, goal: np.ndarray) -> float:
    """Shortest-path distance from ``position`` to ``goal`` through the free cells: straight within one cell,
    else to the cell's centre, cell centre to cell centre along the breadth-first path, and on to the goal.

    Examples:
        >>> import gymnasium as gym, gymnasium_robotics
        >>> gym.register_envs(gymnasium_robotics)
        >>> maze = gym.make("PointMaze_Medium-v3").unwrapped.maze
        >>> a, b = maze.cell_rowcol_to_xy(np.array([1, 1])), maze.cell_rowcol_to_xy(np.array([1, 2]))
        >>> float(maze_distance(maze, a, b))  # neighbours: one cell width
        1.0
        >>> c = maze.cell_rowcol_to_xy(np.array([2, 4]))  # 2.2 from (1, 2) as the crow flies, 5 cells around the wall
        >>> round(float(np.linalg.norm(b - c)), 2), float(maze_distance(maze, b, c))
        (2.24, 5.0)
    """
    cell_p = tuple(int(v) for v in maze.cell_xy_to_rowcol(position))
    cell_g = tuple(int(v) for v in maze.cell_xy_to_rowcol(goal))
    if cell_p == cell_g:
        return float(np.linalg.norm(position - goal))
    steps = _cell_steps(maze.maze_map, cell_g).get(cell_p)
    if steps is None:
        return float("inf")
    centre_p, centre_g = maze.cell_rowcol_to_xy(np.array(cell_p)), maze.cell_rowcol_to_xy(np.array(cell_g))
    return float(np.linalg.norm(position - centre_p) + steps * maze.maze_size_scaling + np.linalg.norm(centre_g - goal))


def make_probe(env_cfg, *, episodes: int = 200, steps: int = 10, same_cell: float = 0.25) -> TensorDict | None:
    """The task's probe transitions (raw, unnormalised), or ``None`` where the env is not a maze.

    Holds ``raw_state`` / ``("next", "raw_state")`` ([observation, achieved goal, desired goal], as the run's
    ``state`` before normalisation), ``action``, ``("next", "reward")`` (the sparse reward) and the references
    :data:`PROBE_KEYS`."""
    if env_cfg.get("family") != "maze":
        return None
    import gymnasium as gym

    from ssrs_torchrl.envs import _register_fetch

    _register_fetch()
    env = gym.make(env_cfg.id, continuing_task=bool(env_cfg.continuing_task), reset_target=False)
    maze, rng = env.unwrapped.maze, np.random.default_rng(PROBE_SEED)
    free = _free_cells(maze.maze_map)
    rows = {k: [] for k in ("s", "a", "s2", "r", "oracle", "oracle_maze")}
    flat = lambda obs: np.concatenate([obs[k] for k in FETCH_KEYS])  # noqa: E731
    for _ in range(episodes):
        start = free[rng.integers(len(free))]
        goal = start if rng.random() < same_cell else free[rng.integers(len(free))]
        obs, _ = env.reset(seed=int(rng.integers(2**31)), options={"reset_cell": np.array(start), "goal_cell": np.array(goal)})
        for _ in range(steps):
            action = rng.uniform(-1.0, 1.0, size=env.action_space.shape)
            nxt, reward, *_ = env.step(action)
            reached, wanted = nxt["achieved_goal"], nxt["desired_goal"]
            for key, value in (("s", flat(obs)), ("a", action), ("s2", flat(nxt)), ("r", [reward]),
                               ("oracle", np.exp(-np.linalg.norm(reached - wanted))),
                               ("oracle_maze", -maze_distance(maze, reached, wanted))):
                rows[key].append(value)
            obs = nxt
    env.close()
    t = {k: torch.as_tensor(np.array(v), dtype=torch.float32) for k, v in rows.items()}
    n = t["s"].shape[0]
    return TensorDict({"raw_state": t["s"], "action": t["a"], "oracle": t["oracle"], "oracle_maze": t["oracle_maze"],
                       "next": {"raw_state": t["s2"], "reward": t["r"].reshape(n, 1)}}, [n])


def normalise_probe(probe: TensorDict, stats: dict | None) -> TensorDict:
    """The probe with ``state`` / ``("next", "state")`` as the run's networks read it (its env's normaliser)."""
    probe = probe.clone()
    for prefix in ((), ("next",)):
        raw = probe.get((*prefix, "raw_state"))
        probe.set((*prefix, STATE_KEY), raw if stats is None else (raw - stats["loc"]) / stats["scale"])
    return probe


def probe_rank_corrs(score: torch.Tensor, probe: TensorDict, prefix: str) -> dict:
    """ρ of a learned score with each reference, named ``<prefix>/probe_rank_corr`` (the dense twin) and
    ``<prefix>/probe_rank_corr_maze`` (the shortest path)."""
    score = score.reshape(-1)
    return {f"{prefix}/probe_rank_corr": rank_correlation(score, probe.get("oracle")),
            f"{prefix}/probe_rank_corr_maze": rank_correlation(score, probe.get("oracle_maze"))}


def probe_baselines(probe: TensorDict) -> dict:
    """What the probe is and the sparse indicator's own ρ on it: the line a learned reward must clear.

    Examples:
        >>> from omegaconf import OmegaConf
        >>> cfg = OmegaConf.create({"family": "maze", "id": "PointMaze_Medium-v3", "continuing_task": True})
        >>> b = probe_baselines(make_probe(cfg, episodes=40))
        >>> b["transitions"], 0 < b["at_goal_share"] < 1, b["sparse_rank_corr"] > 0
        (400, True, True)
    """
    sparse = probe.get(("next", "reward")).reshape(-1)
    out = {"transitions": probe.shape[0], "seed": PROBE_SEED, "at_goal_share": float(sparse.mean())}
    out.update({k.replace("sparse/probe_", "sparse_"): float(v) for k, v in probe_rank_corrs(sparse, probe, "sparse").items()})
    return out
