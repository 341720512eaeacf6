import pytest
import torch

from ssrs_torchrl.ssrs.estimator import RewardSet


def test_holds_base_reward_from_the_start():
    z = RewardSet(4, base_reward=-1.0)
    assert len(z) == 1
    assert z.values[z.mask].tolist() == [-1.0]


def test_grows_in_order_of_first_appearance_and_ignores_duplicates():
    z = RewardSet(5, base_reward=0.0)
    assert z.update(torch.tensor([0.0, 200.0, 20.0, 200.0, 0.0])) == 2
    assert z.values[z.mask].tolist() == [0.0, 200.0, 20.0]
    assert z.update(torch.tensor([20.0, 0.0])) == 0
    assert len(z) == 3


def test_stops_at_capacity():
    z = RewardSet(3, base_reward=0.0)
    z.update(torch.tensor([1.0, 2.0, 3.0, 4.0]))
    assert z.is_full()
    assert z.values.tolist() == [0.0, 1.0, 2.0]
    assert z.update(torch.tensor([9.0])) == 0
    assert z.index_of(torch.tensor([3.0])).item() == -1


def test_masks_unused_slots():
    z = RewardSet(4, base_reward=0.0)
    z.update(torch.tensor([7.0]))
    assert z.mask.tolist() == [True, True, False, False]
    # the unused slots hold 0 like r0, but they are not a second base class
    assert z.index_of(torch.tensor([0.0])).item() == 0


def test_index_of_and_is_base():
    z = RewardSet(3, base_reward=-1.0)
    z.update(torch.tensor([0.0]))
    assert z.index_of(torch.tensor([[0.0], [-1.0], [3.0]])).tolist() == [[1], [0], [-1]]
    assert z.is_base(torch.tensor([-1.0, 0.0])).tolist() == [True, False]


def test_decode_applies_threshold():
    z = RewardSet(3, base_reward=0.0)
    z.update(torch.tensor([10.0, 20.0]))
    probs = torch.tensor([[0.05, 0.9, 0.05], [0.1, 0.5, 0.4], [0.0, 0.0, 1.0]])
    assert z.decode(probs, 0.8).tolist() == [10.0, 0.0, 20.0]
    # strictly above λ: exactly λ decodes to r0
    assert z.decode(torch.tensor([[0.2, 0.8, 0.0]]), 0.8).tolist() == [0.0]


def test_expectation_ignores_unused_slots():
    z = RewardSet(3, base_reward=-1.0)
    z.update(torch.tensor([0.0]))
    assert torch.allclose(z.expectation(torch.tensor([0.25, 0.75, 0.0])), torch.tensor(-0.25))


def test_state_dict_round_trip():
    z = RewardSet(4, base_reward=0.0)
    z.update(torch.tensor([3.0, 4.0]))
    z2 = RewardSet(4, base_reward=0.0)
    z2.load_state_dict(z.state_dict())
    assert len(z2) == 3 and z2.values.tolist() == z.values.tolist()
    z2.update(torch.tensor([5.0]))
    assert z2.values.tolist() == [0.0, 3.0, 4.0, 5.0]


@pytest.mark.parametrize("capacity", [0, 1])
def test_capacity_below_two_is_refused(capacity):
    with pytest.raises(ValueError, match=r"capacity=\d \(N_z\) is below 2"):
        RewardSet(capacity, base_reward=0.0)


def test_spread_is_the_largest_gap_to_r0():
    z = RewardSet(4, base_reward=0.0)
    assert z.spread().item() == 1.0  # only r0: unit spread
    z.update(torch.tensor([20.0, -200.0]))
    assert z.spread().item() == 200.0
