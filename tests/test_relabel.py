import pytest
import torch
from conftest import make_batch, set_constant_logits
from torchrl.data import LazyTensorStorage, TensorDictPrioritizedReplayBuffer, TensorDictReplayBuffer
from torchrl.envs import TransformedEnv
from torchrl.testing.mocking_classes import ContinuousActionVecMockEnv

from ssrs_torchrl.relabel import SSRSRelabel

REWARDS = [0.0] * 12 + [1.0, 5.0, 1.0, 5.0]  # r0 = 0; 4 labelled rows


def shaped(estimator, p_u, threshold=0.8, seed=0):
    t = SSRSRelabel(estimator, threshold=threshold, p_u=p_u, seed=seed)
    return t(make_batch(rewards=REWARDS))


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
    t = SSRSRelabel(estimator, threshold=0.8, p_u=0.3, seed=1)
    td = t(make_batch(rewards=torch.zeros(20_000)))
    assert abs(td["next", "shaped"].float().mean().item() - 0.3) < 0.02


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
    rb.append_transform(SSRSRelabel(estimator, threshold=0.8, p_u=1.0, seed=0))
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
    rb.append_transform(SSRSRelabel(estimator, threshold=0.3, p_u=1.0, seed=0))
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


@pytest.mark.parametrize("kwargs, match", [({"threshold": 0.0}, "threshold"), ({"threshold": 1.2}, "threshold"),
                                           ({"p_u": -0.1}, "p_u"), ({"p_u": 1.5}, "p_u")])
def test_bad_arguments(estimator, kwargs, match):
    with pytest.raises(ValueError, match=match):
        SSRSRelabel(estimator, **kwargs)
