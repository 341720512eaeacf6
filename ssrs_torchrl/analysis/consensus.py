"""The consensus matrix of the paper's Analysis section (Hero): how consistently transitions cluster.

    python -m ssrs_torchrl.analysis.consensus <run dir> [--samples 1000 --repeats 100 --clusters K
                                                         --embedding features|log_q|transition
                                                         --checkpoint latest|best|<dir> --out consensus.png]

A sample of the run's replay buffer (raw stored transitions, without the views or the relabelling) is
embedded, clustered ``repeats`` times with scikit-learn's :class:`~sklearn.mixture.GaussianMixture`
(a different seed each time), and a_ij is the fraction of the repeats in which transitions i and j fall
in the same cluster. Rows and columns are ordered by the estimated reward E_q[z] (ascending), the
expected value of the estimator's q over Z, as the paper orders its figure by estimated reward.

Embeddings (``--embedding``):

* ``features`` (default): the estimator's penultimate activations of both heads, [h_Q(s, a), h_V(s')]
  (the last hidden layer of R_Q and R_V, eval mode): the space the estimator separates rewards in.
* ``log_q``: log q over the filled slots of Z: clusters of the estimator's output (on a binary Z this
  is a one-dimensional embedding, so the matrix mostly restates the ordering).
* ``transition``: the raw [s, a, s'] the estimator reads: whether the data itself clusters by reward.

Each embedding is standardised per feature (constant features dropped) and, with ``--pca k``, reduced
to its first k principal components before clustering. Writes the PNG, the ordered matrix as ``.npy``
and a ``.json`` beside it (settings, checkpoint, the buffer indices and estimated rewards in matrix order).
"""
from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

EMBEDDINGS = ("features", "log_q", "transition")


def consensus_matrix(features, n_clusters: int, repeats: int = 100, seed: int = 0, *,
                     covariance_type: str = "full", threads: int | None = 1) -> np.ndarray:
    """a_ij: the fraction of ``repeats`` Gaussian-mixture clusterings (seeds ``seed``, ``seed + 1``, …)
    that put rows i and j of ``features`` ``[n, d]`` in the same cluster. Symmetric, unit diagonal.

    ``threads`` caps the BLAS threads of the fits (``None``: no cap): on a shared 2-core machine one
    fit of 1000 × 64 points took 2 s with the default threads and 0.04 s with one.
    """
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.mixture import GaussianMixture
    from threadpoolctl import threadpool_limits

    x = np.asarray(features, dtype=np.float64)
    if x.ndim != 2 or len(x) < n_clusters:
        raise ValueError(f"features must be [n, d] with n >= n_clusters={n_clusters}; got shape {x.shape}")
    if n_clusters < 1 or repeats < 1:
        raise ValueError(f"n_clusters={n_clusters} and repeats={repeats} must be positive")
    together = np.zeros((len(x), len(x)))
    short = 0  # fits that found fewer distinct clusters than asked (duplicate points) or did not converge
    for r in range(repeats):
        gmm = GaussianMixture(n_clusters, covariance_type=covariance_type, random_state=seed + r)
        with warnings.catch_warnings(record=True) as caught, threadpool_limits(threads):
            warnings.simplefilter("always", ConvergenceWarning)
            labels = gmm.fit_predict(x)
        short += any(issubclass(w.category, ConvergenceWarning) for w in caught)
        onehot = np.eye(n_clusters)[labels]
        together += onehot @ onehot.T
    if short:
        warnings.warn(f"{short} of {repeats} GaussianMixture fits warned (fewer distinct points than "
                      f"n_clusters={n_clusters}, or no convergence)", RuntimeWarning, stacklevel=2)
    return together / repeats


def order_by(values) -> np.ndarray:
    """The permutation sorting ``values`` ascending (stable: ties keep their sample order)."""
    return np.argsort(np.asarray(values), kind="stable")


def reorder(matrix: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Rows and columns of ``matrix`` permuted by ``order``."""
    return matrix[np.ix_(order, order)]


def prepare(features, pca: int = 0) -> np.ndarray:
    """Standardise each feature (constant ones dropped) and optionally keep the first ``pca`` components."""
    x = np.asarray(features, dtype=np.float64)
    std = x.std(0)
    keep = std > 1e-8 * max(1.0, float(np.abs(x).max(initial=0.0)))
    if not keep.any():  # every feature constant: one point repeated; cluster it as it is
        return np.zeros((len(x), 1))
    x = (x[:, keep] - x[:, keep].mean(0)) / std[keep]
    if pca and pca < x.shape[1]:
        from sklearn.decomposition import PCA

        x = PCA(pca, random_state=0).fit_transform(x)
    return x


def sample_transitions(rb, n: int, seed: int = 0):
    """Up to ``n`` distinct stored transitions, as stored (the buffer's sample-time transforms do not
    run), and their buffer indices."""
    import torch

    if len(rb) == 0:
        raise ValueError("the replay buffer is empty (was the run saved with checkpoint.save_buffer=false?)")
    idx = np.sort(np.random.default_rng(seed).choice(len(rb), size=min(n, len(rb)), replace=False))
    return rb.storage.get(torch.as_tensor(idx)), idx


def _penultimate(mlp, x):
    """The input of an MLP's last layer: its last hidden activations."""
    for layer in list(mlp)[:-1]:
        x = layer(x)
    return x


def embed(estimator, batch, kind: str = "features") -> tuple[np.ndarray, np.ndarray]:
    """The embedding ``kind`` of each transition and its estimated reward E_q[z], in eval mode."""
    import torch

    net = estimator.net
    obs, action, next_obs = (batch.get(k) for k in (estimator.obs_key, estimator.action_key, estimator.next_obs_key))
    was_training = estimator.training
    estimator.eval()
    try:
        with torch.no_grad():
            log_q = net(obs, action, next_obs).log_q
            reward = net.reward_set.expectation(log_q.exp())
            if kind == "features":
                x = torch.cat([_penultimate(net.q_head, torch.cat([obs, net._encode_action(action, obs)], -1)),
                               _penultimate(net.v_head, next_obs)], -1)
            elif kind == "log_q":
                x = log_q[:, net.reward_set.mask]
            elif kind == "transition":
                x = torch.cat([obs, net._encode_action(action, obs), next_obs], -1)
            else:
                raise ValueError(f"embedding {kind!r}: choose one of {EMBEDDINGS}")
    finally:
        estimator.train(was_training)
    return x.double().numpy(), reward.double().numpy()


def plot_consensus(matrix: np.ndarray, reward: np.ndarray, path: str | Path, title: str = "") -> None:
    """The ordered matrix with the estimated reward of each row above it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, ax) = plt.subplots(2, 1, figsize=(6, 6.8), height_ratios=[1, 6], sharex=True)
    top.plot(np.arange(len(reward)), reward, lw=1)
    top.set_ylabel("E_q[z]")
    im = ax.imshow(matrix, vmin=0.0, vmax=1.0, cmap="viridis", interpolation="nearest", aspect="auto")
    ax.set_xlabel("transitions, by estimated reward")
    ax.set_ylabel("transitions, by estimated reward")
    fig.colorbar(im, ax=[top, ax], label="a_ij: fraction of runs in the same cluster", shrink=0.8)
    if title:
        top.set_title(title, fontsize=9)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run_consensus(run_dir: str | Path, *, samples: int = 1000, repeats: int = 100, clusters: int | None = None,
                  embedding: str = "features", pca: int = 0, checkpoint: str = "latest", seed: int = 0,
                  out: str | Path | None = None) -> dict:
    """Restore the run (read-only), build its ordered consensus matrix, write PNG, ``.npy`` and ``.json``."""
    from ssrs_torchrl.errors import ConfigError
    from ssrs_torchrl.train.runs import load_run_config, restore_run

    shaping = load_run_config(run_dir).shaping.name
    if shaping != "ssrs":  # refused before anything is built
        raise ConfigError(f"{run_dir}: shaping={shaping} has no SSRS reward estimator; the consensus matrix is "
                          "ordered by its estimated reward (use a run with shaping=ssrs)")
    run = restore_run(run_dir, checkpoint=checkpoint, buffer=True)
    estimator = run.shaping.estimator
    try:
        batch, idx = sample_transitions(run.rb, samples, seed)
    except ValueError as err:
        raise ConfigError(f"{run_dir}: {err}") from err
    x, reward = embed(estimator, batch, embedding)
    z = estimator.reward_set
    k = int(clusters) if clusters else max(2, len(z))
    matrix = consensus_matrix(prepare(x, pca), k, repeats, seed)
    order = order_by(reward)
    matrix = reorder(matrix, order)

    name = run.checkpoint_path.name
    out = Path(out) if out else Path(run_dir) / "analysis" / f"consensus-{name}.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    cfg = run.cfg
    title = (f"{cfg.env.name} {cfg.algo.name}-{cfg.shaping.name} seed {cfg.seed}, env step {run.state.env_steps}\n"
             f"{len(idx)} transitions, GMM K={k} × {repeats}, {embedding}")
    plot_consensus(matrix, reward[order], out, title)
    np.save(out.with_suffix(".npy"), matrix)
    env_reward = batch.get(("next", "reward")).reshape(-1).double().numpy()
    off = ~np.eye(len(matrix), dtype=bool)
    result = {
        "run_dir": str(run_dir), "checkpoint": name, "env_steps": int(run.state.env_steps),
        "samples": len(idx), "repeats": repeats, "clusters": k, "embedding": embedding, "pca": pca, "seed": seed,
        "embedding_dim": int(x.shape[1]), "reward_set": z.values[z.mask].tolist(),
        "labelled_in_sample": int((~z.is_base(batch.get(("next", "reward")).reshape(-1))).sum()),
        # how decided the clusterings are: 1 when every pair is always or never together, 0 when all are 0.5
        "decisiveness": float(np.mean(np.abs(2 * matrix[off] - 1))) if off.any() else 1.0,
        "order": "ascending estimated reward",
        "buffer_index": idx[order].tolist(), "estimated_reward": reward[order].tolist(),
        "env_reward": env_reward[order].tolist(),
        "png": str(out), "npy": str(out.with_suffix(".npy")),
    }
    out.with_suffix(".json").write_text(json.dumps(result, indent=1))
    result["json"] = str(out.with_suffix(".json"))
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", help="a run directory written by train.py")
    parser.add_argument("--samples", type=int, default=1000, help="transitions drawn from the replay buffer")
    parser.add_argument("--repeats", type=int, default=100, help="GMM clusterings, one seed each")
    parser.add_argument("--clusters", type=int, help="GMM components (default: |Z|, at least 2)")
    parser.add_argument("--embedding", choices=EMBEDDINGS, default="features")
    parser.add_argument("--pca", type=int, default=0, help="keep this many principal components (0: all)")
    parser.add_argument("--checkpoint", default="latest", help="latest | best | a checkpoint directory")
    parser.add_argument("--seed", type=int, default=0, help="seeds the sample and the clusterings")
    parser.add_argument("--out", help="PNG path (default <run dir>/analysis/consensus-<checkpoint>.png)")
    args = parser.parse_args(argv)
    for key in ("samples", "repeats"):
        if getattr(args, key) < 1:
            parser.error(f"--{key} must be positive")
    if args.clusters is not None and args.clusters < 1:
        parser.error("--clusters must be positive")
    from ssrs_torchrl.errors import ConfigError
    from ssrs_torchrl.quiet import quiet_libraries

    quiet_libraries()  # before torchrl and gymnasium_robotics are imported
    try:
        result = run_consensus(args.run_dir, samples=args.samples, repeats=args.repeats, clusters=args.clusters,
                               embedding=args.embedding, pca=args.pca, checkpoint=args.checkpoint, seed=args.seed,
                               out=args.out)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    rewards = result["estimated_reward"]
    print(f"{result['checkpoint']} (env step {result['env_steps']}): {result['samples']} transitions "
          f"({result['labelled_in_sample']} rewarded), Z = {result['reward_set']}, embedding {result['embedding']} "
          f"[{result['embedding_dim']}], K = {result['clusters']}, {result['repeats']} repeats")
    print(f"  estimated reward {min(rewards):.3f} … {max(rewards):.3f}; decisiveness {result['decisiveness']:.3f}")
    print(f"  written {result['png']}, {result['npy']}, {result['json']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
