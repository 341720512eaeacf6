"""The consensus matrix (paper, Analysis): repeated GMM clusterings, co-assignment frequencies, ordering."""
import numpy as np
import pytest
import torch
from conftest import make_batch, set_constant_logits

from ssrs_torchrl.analysis.consensus import consensus_matrix, embed, order_by, prepare, reorder


def two_blobs(n_a=25, n_b=35, seed=0):
    """Two well-separated Gaussian clusters in 3-D, rows shuffled; returns (points, membership)."""
    rng = np.random.default_rng(seed)
    x = np.concatenate([rng.normal(-10.0, 1.0, (n_a, 3)), rng.normal(10.0, 1.0, (n_b, 3))])
    member = np.array([0] * n_a + [1] * n_b)
    perm = rng.permutation(len(x))
    return x[perm], member[perm]


def test_two_separated_clusters_give_a_block_matrix():
    x, member = two_blobs()
    a = consensus_matrix(x, n_clusters=2, repeats=10, seed=0)
    assert a.shape == (60, 60)
    assert np.allclose(a, a.T) and np.allclose(np.diag(a), 1.0)
    same = member[:, None] == member[None, :]
    assert a[same].min() > 0.99  # always together within a cluster
    assert a[~same].max() < 0.01  # never across
    # entries are frequencies over the repeats
    assert np.allclose(a * 10, np.round(a * 10))


def test_ordering_by_estimated_reward_makes_the_blocks_contiguous():
    x, member = two_blobs()
    rng = np.random.default_rng(1)
    reward = np.where(member == 1, 0.0, -1.0) + rng.normal(0, 0.01, len(x))  # cluster 0 is the low-reward one
    a = consensus_matrix(x, n_clusters=2, repeats=5, seed=3)
    order = order_by(reward)
    ordered = reorder(a, order)
    assert np.all(np.diff(reward[order]) >= 0)  # ascending estimated reward
    assert np.array_equal(ordered, a[order][:, order])
    n_low = int((member == 0).sum())
    assert ordered[:n_low, :n_low].min() > 0.99 and ordered[n_low:, n_low:].min() > 0.99
    assert ordered[:n_low, n_low:].max() < 0.01 and ordered[n_low:, :n_low].max() < 0.01
    assert not (a[:n_low, :n_low].min() > 0.99)  # unordered, the shuffled rows are not one block


def test_order_is_stable_for_equal_rewards():
    assert order_by([0.0, -1.0, 0.0, -1.0]).tolist() == [1, 3, 0, 2]


def test_overlapping_data_gives_fractional_agreement():
    x = np.random.default_rng(0).normal(size=(80, 2))  # one blob split two ways: the split moves with the seed
    a = consensus_matrix(x, n_clusters=2, repeats=20, seed=0)
    off = a[~np.eye(80, dtype=bool)]
    assert ((off > 0.05) & (off < 0.95)).any()
    assert np.allclose(a, a.T) and np.allclose(np.diag(a), 1.0)


def test_bad_inputs_are_refused():
    with pytest.raises(ValueError, match="n_clusters"):
        consensus_matrix(np.zeros((3, 2)), n_clusters=4, repeats=1)
    with pytest.raises(ValueError, match="shape"):
        consensus_matrix(np.zeros(5), n_clusters=2, repeats=1)


def test_prepare_standardises_drops_constants_and_reduces():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(5.0, 3.0, (50, 4)), np.full((50, 1), 7.0)], 1)
    p = prepare(x)
    assert p.shape == (50, 4)
    assert np.allclose(p.mean(0), 0.0) and np.allclose(p.std(0), 1.0)
    assert prepare(x, pca=2).shape == (50, 2)
    assert prepare(np.ones((10, 3))).shape == (10, 1)  # all constant: one point, one column


def test_embeddings_of_the_estimator(estimator):
    batch = make_batch(n=12)
    feats, reward = embed(estimator, batch, "features")
    assert feats.shape == (12, 32 + 32)  # last hidden layer of R_Q and of R_V
    log_q, _ = embed(estimator, batch, "log_q")
    assert log_q.shape == (12, 3)  # the filled slots of Z = {0, 1, 5}
    raw, _ = embed(estimator, batch, "transition")
    assert raw.shape == (12, 4 + 2 + 4)
    assert reward.shape == (12,) and np.all((reward >= 0) & (reward <= 5))
    assert estimator.training  # embedding ran in eval mode and restored the mode
    set_constant_logits(estimator, [-20.0, -20.0, 20.0])  # q puts all its mass on z = 5
    _, reward = embed(estimator, batch, "log_q")
    assert np.allclose(reward, 5.0, atol=1e-4)
    with pytest.raises(ValueError, match="embedding"):
        embed(estimator, batch, "pixels")
    assert torch.is_grad_enabled()
