import pytest
import torch
from conftest import make_batch, set_constant_logits
from torch import nn
from torchrl.data import LazyTensorStorage, TensorDictPrioritizedReplayBuffer, TensorDictReplayBuffer
from torchrl.envs import TransformedEnv
from torchrl.testing.mocking_classes import ContinuousActionVecMockEnv

from ssrs_torchrl.ssrs.relabel import SSRSRelabel

REWARDS = [0.0] * 12 + [1.0, 5.0, 1.0, 5.0]  # r0 = 0; 4 labelled rows


def shaped(estimator, p_u, threshold=0.8, seed=0):
    estimator.threshold = threshold
    t = SSRSRelabel(estimator, p_u=p_u, seed=seed)
    return t(make_batch(rewards=REWARDS))


def set_feature_decoder(estimator, q_feature: int, v_feature: int, k: float = 100.0) -> None:
    """Make the class of each head follow the sign of one input feature x: class 1 if x > ½, class 2 if
    x < −½, else class 0 (logits k·(½, relu(x), relu(−x))), R_Q on feature ``q_feature`` of [s, a] and
    R_V on feature ``v_feature`` of its state. With q = ½(R_Q(s, a) + R_V(s')), max q ≈ 1 where both heads
    agree and ≈ ½ where they disagree."""
    for head, feature in ((estimator.net.q_head, q_feature), (estimator.net.v_head, v_feature)):
        linears = [m for m in head.modules() if isinstance(m, nn.Linear)]
        with torch.no_grad():
            for m in linears:
                m.weight.zero_()
                m.bias.zero_()
            linears[0].weight[0, feature], linears[0].weight[1, feature] = 1.0, -1.0  # relu(x), relu(−x)
            for m in linears[1:-1]:
                m.weight[0, 0] = m.weight[1, 1] = 1.0  # carried through (already ≥ 0)
            linears[-1].weight[1, 0] = linears[-1].weight[2, 1] = k
            linears[-1].bias[0] = 0.5 * k


def decodable_batch(rewards, seed=0, obs_dim=4):
    """``make_batch`` with a[0] and s'[0] drawn from {−2, 0, 2} per row, and the value each row's own
    transition decodes to under :func:`set_feature_decoder` (λ = 0.8, Z = {0, 1, 5}): Z[class] where the
    class of a[0] equals the class of s'[0], else r0 = 0."""
    td = make_batch(rewards=rewards, obs_dim=obs_dim, seed=seed)
    g = torch.Generator().manual_seed(seed + 1)
    levels = torch.tensor([-2.0, 0.0, 2.0])
    a0, s0 = levels[torch.randint(3, (len(td),), generator=g)], levels[torch.randint(3, (len(td),), generator=g)]
    td["action"][:, 0], td["next", "state"][:, 0] = a0, s0
    td["state"][:, 0] = -s0  # s itself would decode otherwise: R_V must read s', not s
    cls = lambda x: torch.where(x > 0.5, 1, torch.where(x < -0.5, 2, 0))  # noqa: E731
    z = torch.tensor([0.0, 1.0, 5.0])
    expected = torch.where(cls(a0) == cls(s0), z[cls(s0)], 0.0)
    return td, expected


def test_p_u_zero_changes_nothing(estimator):
    set_constant_logits(estimator, [0.0, 10.0, 0.0])
    td = shaped(estimator, p_u=0.0)
    assert torch.equal(td["next", "reward"], td["next", "reward_env"])
    assert not td["next", "shaped"].any()


def test_p_u_one_shapes_every_confident_unlabelled_row_and_no_labelled_row(estimator):
    set_constant_logits(estimator, [0.0, 10.0, 0.0])  # q ≈ 1 on z = 1
    td = shaped(estimator, p_u=1.0)
    reward = td["next", "reward"].squeeze(-1)
    assert reward[:12].tolist() == [1.0] * 12
    assert reward[12:].tolist() == [1.0, 5.0, 1.0, 5.0]  # labelled rows keep their true reward
    assert td["next", "shaped"].squeeze(-1).tolist() == [True] * 12 + [False] * 4
    assert td["next", "reward_env"].squeeze(-1).tolist() == REWARDS


def test_below_threshold_gives_r0(estimator):
    set_constant_logits(estimator, [0.0, 1.0, 0.5])  # max q ≈ 0.5 < λ
    td = shaped(estimator, p_u=1.0)
    assert td["next", "reward"].squeeze(-1)[:12].tolist() == [0.0] * 12
    assert not td["next", "shaped"].any()


def test_fraction_shaped_follows_p_u(estimator):
    set_constant_logits(estimator, [0.0, 10.0, 0.0])
    t = SSRSRelabel(estimator, p_u=0.3, seed=1)
    td = t(make_batch(rewards=torch.zeros(20_000)))
    assert abs(td["next", "shaped"].float().mean().item() - 0.3) < 0.02


def test_each_row_is_shaped_from_its_own_transition(estimator):
    set_feature_decoder(estimator, q_feature=4, v_feature=0)  # R_Q reads a[0] (after the 4 state features)
    rewards = torch.zeros(400)
    rewards[::10], rewards[5::10] = 1.0, 5.0  # 80 labelled rows
    td, expected = decodable_batch(rewards, seed=3)
    env = td["next", "reward"].squeeze(-1).clone()
    unlabelled = env == 0
    assert {0.0, 1.0, 5.0} <= set(expected[unlabelled].tolist())  # rows decode differently
    assert (expected[~unlabelled] != env[~unlabelled]).any()  # labelled rows whose transition decodes elsewhere

    out = SSRSRelabel(estimator, p_u=1.0, seed=0)(td.clone())
    reward = out["next", "reward"].squeeze(-1)
    assert torch.equal(reward, torch.where(unlabelled, expected, env))  # each row its own α(q, λ); labelled kept
    assert torch.equal(out["next", "shaped"].squeeze(-1), unlabelled & (expected != 0))
    assert torch.equal(out["next", "reward_env"].squeeze(-1), env)

    out = SSRSRelabel(estimator, p_u=0.5, seed=0)(td.clone())
    reward, flag = out["next", "reward"].squeeze(-1), out["next", "shaped"].squeeze(-1)
    eligible = unlabelled & (expected != 0)
    assert 0.3 < flag[eligible].float().mean() < 0.7 and not flag[~eligible].any()
    assert torch.equal(reward[flag], expected[flag])  # a shaped row got its own transition's value
    assert torch.equal(reward[~flag], env[~flag])  # unpicked (and labelled) rows kept theirs


# torchrl 0.14.1's C++ extension (segment trees) is built against another torch ABI than 2.13:
# the prioritized sampler cannot be constructed there, so that case is skipped, not faked.
try:
    from torchrl._torchrl import SumSegmentTreeFp32  # noqa: F401

    HAS_SEGMENT_TREE = True
except ImportError:
    HAS_SEGMENT_TREE = False
PRIORITIZED = pytest.param(
    TensorDictPrioritizedReplayBuffer,
    marks=pytest.mark.skipif(not HAS_SEGMENT_TREE, reason="torchrl C++ extension unavailable for this torch"),
)


@pytest.mark.parametrize("buffer_cls", [TensorDictReplayBuffer, PRIORITIZED])
def test_in_replay_buffers_stored_rewards_never_change(estimator, buffer_cls):
    set_constant_logits(estimator, [0.0, 10.0, 0.0])
    kwargs = {"alpha": 0.7, "beta": 0.5} if buffer_cls is TensorDictPrioritizedReplayBuffer else {}
    rb = buffer_cls(storage=LazyTensorStorage(100), batch_size=32, **kwargs)
    rb.append_transform(SSRSRelabel(estimator, p_u=1.0, seed=0))
    data = make_batch(rewards=REWARDS)
    rb.extend(data)
    assert estimator.training  # appending did not switch the live estimator to eval
    assert not any("q_head" in k for k in rb.state_dict().__repr__().split("'"))
    n_shaped = 0
    for _ in range(50):
        sample = rb.sample()
        env_r = sample["next", "reward_env"]
        unl = env_r == 0
        assert (sample["next", "reward"][unl] == 1.0).all()
        assert torch.equal(sample["next", "reward"][~unl], env_r[~unl])
        n_shaped += int(sample["next", "shaped"].sum())
    assert n_shaped > 0
    assert torch.equal(rb.storage[: len(data)]["next", "reward"], data["next", "reward"])
    assert "reward_env" not in rb.storage[: len(data)]["next"].keys()


def test_no_gradient_reaches_the_estimator(estimator):
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(100), batch_size=16)
    estimator.threshold = 0.3
    rb.append_transform(SSRSRelabel(estimator, p_u=1.0, seed=0))
    rb.extend(make_batch(rewards=REWARDS))
    sample = rb.sample()
    assert not sample["next", "reward"].requires_grad
    # a backbone-style loss on the shaped reward leaves the estimator without gradients
    w = torch.ones(1, requires_grad=True)
    (w * sample["next", "reward"]).sum().backward()
    assert all(p.grad is None for p in estimator.parameters())


def test_refuses_to_be_attached_to_an_env(estimator):
    with pytest.raises(ValueError, match="cannot be attached to an env"):
        TransformedEnv(ContinuousActionVecMockEnv(), SSRSRelabel(estimator))


@pytest.mark.parametrize("kwargs, match", [({"p_u": -0.1}, "p_u"), ({"p_u": 1.5}, "p_u")])
def test_bad_arguments(estimator, kwargs, match):
    with pytest.raises(ValueError, match=match):
        SSRSRelabel(estimator, **kwargs)


def test_lambda_is_the_estimators_for_the_loss_and_both_relabels(estimator):
    """One λ: set on the estimator, the loss's mask and both relabels' decoding follow it."""
    from ssrs_torchrl.ssrs.objectives import SSRSLoss
    from ssrs_torchrl.ssrs.relabel import BufferRelabel

    set_constant_logits(estimator, [0.0, 2.0, 0.0])  # max q = e²/(e² + 2) ≈ 0.79 on every row, on value z1
    loss, relabel, buffer_relabel = SSRSLoss(estimator), SSRSRelabel(estimator, p_u=1.0, seed=0), BufferRelabel(estimator)
    for lam, n_shaped in ((0.7, 12), (0.9, 0)):
        estimator.threshold = lam
        assert loss.threshold == relabel.threshold == lam and f"threshold={lam}" in repr(buffer_relabel)
        out = relabel(make_batch(rewards=REWARDS))
        assert int(out["next", "shaped"].sum()) == n_shaped  # the 12 unlabelled rows, or none
