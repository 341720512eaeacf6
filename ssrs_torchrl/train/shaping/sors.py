"""SORS (Memarian et al., IROS 2021): a reward model learned by ranking trajectories, replacing the env reward.

A trajectory store keeps the last complete episodes with their sparse returns. An ensemble of reward
models r_θ(s, a) is trained with a Bradley–Terry loss on random pairs of stored trajectories: the one
with the higher sparse return should have the higher predicted sum of rewards. **Ties** (equal sparse
returns, the common case with sparse rewards) get the soft target ½ by default, so they pull the two
sums together instead of being ignored; ``ties="skip"`` drops them. The ensemble mean, squashed to
(−1, 1) per step, replaces the env reward in sampled batches through :class:`SORSReward`, in the same
replay-buffer slot as the SSRS relabel transform.
"""
from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torch import nn
from torch.nn import functional as F
from torchrl.envs.transforms import Transform

from ssrs_torchrl.envs import STATE_KEY
from ssrs_torchrl.models import DEFAULT_NETWORK, NetworkFactory
from ssrs_torchrl.optim import make_adam
from ssrs_torchrl.seeding import stream_seed
from ssrs_torchrl.ssrs.buffers import BufferTransform
from ssrs_torchrl.ssrs.diagnostics import oracle_reward, rank_correlation
from ssrs_torchrl.ssrs.estimator import encode_action
from ssrs_torchrl.train.shaping.base import Shaping

TIES = ("half", "skip")


class RewardEnsemble(nn.Module):
    """``members`` MLPs r_k(s, a) ∈ (−1, 1); ``forward`` gives ``[members, ...]`` per-member rewards."""

    def __init__(self, obs_dim: int, action_dim: int, *, members: int = 4, hidden=(64, 64), discrete_actions=False,
                 network: NetworkFactory = DEFAULT_NETWORK):
        super().__init__()
        if int(members) < 1:
            raise ValueError(f"RewardEnsemble members={members} must be >= 1; set shaping.ensemble.")
        self.action_dim, self.discrete_actions = action_dim, discrete_actions
        self.members = nn.ModuleList(
            network(in_features=obs_dim + action_dim, out_features=1, num_cells=hidden) for _ in range(int(members))
        )

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        x = torch.cat([obs, encode_action(action, obs, self.discrete_actions, self.action_dim)], -1)
        return torch.stack([torch.tanh(m(x)).squeeze(-1) for m in self.members])

    @torch.no_grad()
    def reward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The learned reward: the ensemble mean, shape ``obs.shape[:-1] + (1,)``."""
        return self(obs, action).mean(0).unsqueeze(-1)


def ranking_loss(sums_i: torch.Tensor, sums_j: torch.Tensor, returns_i: torch.Tensor, returns_j: torch.Tensor,
                 ties: str = "half") -> torch.Tensor:
    """Bradley–Terry loss: −[y log σ(R_i − R_j) + (1 − y) log σ(R_j − R_i)], y = 1[G_i > G_j] (½ on ties).

    ``sums_*``: predicted trajectory sums ``[members, pairs]``; ``returns_*``: sparse returns ``[pairs]``.
    """
    target = (returns_i > returns_j).float() + 0.5 * (returns_i == returns_j).float()
    keep = torch.ones_like(target, dtype=torch.bool) if ties == "half" else returns_i != returns_j
    if not keep.any():
        return sums_i.sum() * 0.0
    logits = sums_i - sums_j
    loss = F.binary_cross_entropy_with_logits(logits, target.expand_as(logits), reduction="none")
    return loss[:, keep].mean(-1).sum()  # each member its own mean; summed so each learns at full rate


class TrajectoryStore:
    """The last ``capacity`` complete trajectories, as one flat table of (s, a) rows plus per-trajectory
    lengths and sparse returns; a trajectory still running at the end of a batch waits for the next."""

    def __init__(self, capacity: int = 200):
        self.capacity = int(capacity)
        self.rows: list[TensorDict] = []
        self.returns: list[float] = []
        self._partial: list[TensorDictBase] = []

    def __len__(self) -> int:
        return len(self.rows)

    def add(self, data: TensorDictBase) -> None:
        data = data.select(STATE_KEY, "action", ("next", "reward"), ("next", "done")).reshape(-1)
        ends = data["next", "done"].reshape(-1).nonzero().squeeze(-1).tolist()
        start = 0
        for end in ends:  # one iteration per finished episode
            episode = torch.cat([*self._partial, data[start : end + 1]]) if self._partial else data[start : end + 1]
            self._partial, start = [], end + 1
            self.rows.append(episode.select(STATE_KEY, "action").clone())
            self.returns.append(float(episode["next", "reward"].sum()))
        if start < len(data):
            self._partial.append(data[start:])
        del self.rows[: -self.capacity], self.returns[: -self.capacity]

    def sample_pairs(self, n: int, generator: torch.Generator):
        """``n`` random pairs of distinct trajectories: (rows of all, trajectory id per row, i, j, returns)."""
        i = torch.randint(len(self), (n,), generator=generator)
        j = (i + torch.randint(1, len(self), (n,), generator=generator)) % len(self)
        used = torch.cat([i, j]).unique()
        rows = torch.cat([self.rows[k] for k in used.tolist()])
        seg = torch.cat([torch.full((len(self.rows[k]),), pos) for pos, k in enumerate(used.tolist())])
        position = torch.full((len(self),), -1, dtype=torch.long)
        position[used] = torch.arange(used.numel())
        returns = torch.tensor(self.returns)
        return rows, seg, position[i], position[j], returns[i], returns[j]

    def state_dict(self) -> dict:
        if not self.rows:
            return {"lengths": torch.zeros(0, dtype=torch.long), "returns": torch.zeros(0)}
        flat = torch.cat(self.rows)
        return {"obs": flat[STATE_KEY], "action": flat["action"], "lengths": torch.tensor([len(r) for r in self.rows]),
                "returns": torch.tensor(self.returns)}

    def load_state_dict(self, state: dict) -> None:
        lengths = state["lengths"].tolist()
        self.returns = state["returns"].tolist()
        self.rows, self._partial = [], []
        if lengths:
            flat = TensorDict({STATE_KEY: state["obs"], "action": state["action"]}, [sum(lengths)])
            self.rows = list(flat.split(lengths))


class SORSReward(BufferTransform):
    """Replay-buffer transform: the learned reward replaces the env reward in sampled batches. Its keys
    mean what :class:`~ssrs_torchrl.ssrs.relabel.SSRSRelabel`'s do: the env reward is read at ``reward_key``,
    the learned one written to ``shaped_reward_key`` (both ``("next", "reward")`` by default) and the
    env reward kept at ``reward_env_key``. Refuses to be attached to an env.

    Examples:
        >>> model = RewardEnsemble(3, 2)
        >>> t = SORSReward(model)
        >>> td = TensorDict({"state": torch.randn(4, 3), "action": torch.randn(4, 2),
        ...                  ("next", "reward"): torch.zeros(4, 1)}, [4])
        >>> t(td)["next", "reward"].shape
        torch.Size([4, 1])
    """

    ENV_ERR = "SORSReward rewrites sampled replay-buffer rewards and cannot be attached to an env."

    def __init__(self, model: RewardEnsemble, *, reward_key=("next", "reward"), shaped_reward_key=("next", "reward"),
                 reward_env_key=("next", "reward_env")):
        super().__init__(in_keys=[STATE_KEY, "action"], out_keys=[shaped_reward_key, reward_env_key])
        self.__dict__["_model"] = model  # a reference: the buffer must not own (or eval()) the live model
        self.reward_key, self.shaped_reward_key, self.reward_env_key = reward_key, shaped_reward_key, reward_env_key

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        model = self.__dict__["_model"]
        reward = tensordict.get(self.reward_key)
        learned = model.reward(tensordict.get(STATE_KEY), tensordict.get("action")).to(reward.dtype)
        tensordict.set(self.reward_env_key, reward)
        tensordict.set(self.shaped_reward_key, learned.reshape(reward.shape))
        return tensordict


class SORSShaping(Shaping):
    """The SORS plug-in: trajectory store, reward ensemble, its optimiser and the reward transform.

    Every ``update_every`` env steps (P_r), ``updates`` ranking steps (N_r) of ``pairs`` trajectory pairs.
    """

    name = "sors"
    rescale_reward = False  # the ensemble mean lies in (-1, 1) already; sign-clipping would make it ±1

    def __init__(self, cfg, ctx):
        super().__init__()
        info, seed = ctx.info, ctx.seed
        if cfg.ties not in TIES:
            raise ValueError(f"shaping.ties={cfg.ties!r}; choose one of {TIES}.")
        self.model = RewardEnsemble(info.obs_dim, info.action_dim, members=int(cfg.ensemble), hidden=list(cfg.hidden),
                                    discrete_actions=info.discrete_actions, network=ctx.network)
        self.store = TrajectoryStore(int(cfg.trajectories))
        self.optimizer = make_adam(self.model.parameters(), lr=float(cfg.lr))
        self.transform = SORSReward(self.model)
        self.update_every, self.updates, self.pairs = int(cfg.update_every), int(cfg.updates), int(cfg.pairs)
        self.ties = cfg.ties
        self.register_buffer("next_update", torch.tensor(self.update_every))  # a buffer: checkpointed
        self.register_buffer("rounds", torch.zeros((), dtype=torch.long))
        self.generator = torch.Generator().manual_seed(stream_seed(seed, "sors"))

    def transforms(self) -> list[Transform]:
        return [self.transform]

    def generators(self) -> list[torch.Generator]:
        return [self.generator]

    def checkpoint_components(self) -> dict:
        return {"shaping_optimizer": self.optimizer, "trajectories": self.store}

    def observe(self, data: TensorDictBase) -> None:
        self.store.add(data)

    def train_step(self) -> torch.Tensor:
        rows, seg, i, j, g_i, g_j = self.store.sample_pairs(self.pairs, self.generator)
        per_row = self.model(rows[STATE_KEY], rows["action"])  # [members, rows]
        sums = torch.zeros(per_row.shape[0], int(seg.max()) + 1).index_add(1, seg, per_row)
        loss = ranking_loss(sums[:, i], sums[:, j], g_i, g_j, self.ties)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        return loss.detach()

    def after_extend(self, rb, env_steps: int, progress: float) -> dict:
        if env_steps < int(self.next_update) or len(self.store) < 2:
            return {}
        self.next_update.fill_((env_steps // self.update_every + 1) * self.update_every)  # on schedule, no catch-up burst
        self.rounds += 1
        losses = torch.stack([self.train_step() for _ in range(self.updates)])
        return {"sors/loss": losses.mean().item(), "sors/trajectories": float(len(self.store))}

    def counters(self) -> dict:
        return {"sors/rounds": float(self.rounds)} if self.rounds > 0 else {}

    @torch.no_grad()
    def evaluate(self, rollout: TensorDictBase) -> dict:
        """On goal tasks, the rank correlation of the learned reward with the dense twin's on held-out
        evaluation transitions (``sors/oracle_rank_corr``)."""
        rollout = rollout.reshape(-1)
        oracle = oracle_reward(rollout)
        if oracle is None or not self.rounds:
            return {}
        learned = self.model.reward(rollout.get(STATE_KEY), rollout.get("action")).reshape(-1)
        return {"sors/oracle_rank_corr": rank_correlation(learned, oracle)}

