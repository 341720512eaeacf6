import math

import pytest
import torch
from conftest import make_batch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from ssrs_torchrl.ssrs.augment import (
    Cutout,
    EntropyAugmentation,
    GaussianNoise,
    Smooth,
    Translate,
    chunk_entropy,
    chunk_entropy_histogram,
    chunk_ids,
    make_view,
)

VIEWS = [
    lambda seed: GaussianNoise(sigma=0.1, seed=seed),
    lambda seed: EntropyAugmentation(n_chunks=3, seed=seed),
    lambda seed: EntropyAugmentation(n_chunks=3, mode="histogram", bins=4, seed=seed),
    lambda seed: Cutout(seed=seed),
    lambda seed: Smooth(window=3, seed=seed),
    lambda seed: Translate(max_fraction=0.3, seed=seed),
]


@pytest.mark.parametrize("make", VIEWS)
def test_shape_and_keys(make):
    td = make(0)(make_batch(10, obs_dim=7))
    out_keys = make(0).out_keys
    for key in out_keys:
        assert td[key].shape == (10, 7)


@pytest.mark.parametrize("make", VIEWS)
def test_source_batch_untouched(make):
    td = make_batch(10, obs_dim=7)
    before = td.clone()
    out = make(0)(td)
    assert torch.equal(out["state"], before["state"])
    assert torch.equal(out["next", "state"], before["next", "state"])
    assert not torch.equal(out[make(0).out_keys[0]], before["state"])


@pytest.mark.parametrize("make", VIEWS)
def test_seeded_determinism(make):
    a = make(3)(make_batch(10, obs_dim=7))
    b = make(3)(make_batch(10, obs_dim=7))
    key = make(3).out_keys[0]
    assert torch.equal(a[key], b[key])


def test_gaussian_differs_across_seeds_and_scales_with_feature_std():
    td = make_batch(512, obs_dim=2)
    td["state"][:, 1] *= 100.0
    a = GaussianNoise(sigma=0.1, seed=0)(td.clone())["state_weak"]
    b = GaussianNoise(sigma=0.1, seed=1)(td.clone())["state_weak"]
    assert not torch.equal(a, b)
    noise_std = (a - td["state"]).std(0)
    ratio = noise_std / td["state"].std(0)
    assert torch.allclose(ratio, torch.full((2,), 0.1), rtol=0.15)


def test_chunk_ids_last_chunk_takes_remainder():
    assert chunk_ids(7, 3).tolist() == [0, 0, 1, 1, 2, 2, 2]
    assert chunk_ids(4, 16).tolist() == [0, 1, 2, 3]  # never more chunks than features


def test_entropy_matches_hand_computation():
    # chunk 0: [[1],[3]] -> p = (1/4, 3/4); chunk 1: [[2,2],[2,6]] -> p = (1/6, 1/6, 1/6, 1/2)
    s = torch.tensor([[1.0, 2.0, 2.0], [3.0, 2.0, 6.0]])
    h0 = -(0.25 * math.log(0.25) + 0.75 * math.log(0.75))
    h1 = -(3 * (1 / 6) * math.log(1 / 6) + 0.5 * math.log(0.5))
    ids = chunk_ids(3, 2)
    assert torch.allclose(chunk_entropy(s, ids), torch.tensor([h0, h1]))
    td = TensorDict({"state": s, ("next", "state"): 2 * s}, [2])
    out = EntropyAugmentation(n_chunks=2)(td)
    expected = torch.tensor([[h0 * 1, h1 * 2, h1 * 2], [h0 * 3, h1 * 2, h1 * 6]])
    assert torch.allclose(out["state_strong"], expected)
    # s' is augmented separately: scaling a chunk leaves its entropy unchanged
    assert torch.allclose(out["next", "state_strong"], 2 * expected)


def test_entropy_shifts_negative_chunks_and_zero_chunk_has_zero_entropy():
    s = torch.tensor([[-1.0, 0.0], [1.0, 0.0]])  # shifted chunk 0: (0, 2) -> entropy 0
    h = chunk_entropy(s, chunk_ids(2, 2))
    assert torch.allclose(h, torch.zeros(2))
    s = torch.tensor([[-1.0], [0.0], [1.0]])  # shifted: (0, 1, 2) -> p = (0, 1/3, 2/3)
    expected = -(1 / 3 * math.log(1 / 3) + 2 / 3 * math.log(2 / 3))
    assert torch.allclose(chunk_entropy(s, chunk_ids(1, 1)), torch.tensor([expected]))


@pytest.mark.parametrize("make", VIEWS)
def test_works_as_replay_buffer_transform(make):
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(64), batch_size=8)
    t = make(0)
    rb.append_transform(t)
    data = make_batch(32, obs_dim=7)
    rb.extend(data)
    sample = rb.sample()
    assert sample[t.out_keys[0]].shape == (8, 7)
    assert t.out_keys[0] not in rb.storage[:32].keys(True)  # views exist in samples only
    assert torch.equal(rb.storage[:32]["state"], data["state"])


def test_make_view_names_and_errors():
    v = make_view("entropy", "state", view="strong", n_chunks=4)
    assert v.out_keys == ["state_strong", ("next", "state_strong")]
    with pytest.raises(ValueError, match="Unknown augmentation"):
        make_view("rotate", "state", view="strong")
    with pytest.raises(ValueError, match="n_chunks"):
        EntropyAugmentation(n_chunks=0)
    with pytest.raises(ValueError, match="sigma"):
        GaussianNoise(sigma=-1)


def test_cutout_zeroes_exactly_the_chosen_features():
    x = torch.rand(50, 16) + 1.0  # no zeros before cutout
    out = Cutout(seed=4).augment(x)
    mask = Cutout(seed=4).draw_mask(x.shape)  # the same draw
    assert (mask.sum(-1) == 4).all()  # floor(log2 16)
    assert (out[mask] == 0).all() and torch.equal(out[~mask], x[~mask])
    assert Cutout(n_features=3, seed=0).draw_mask(torch.Size([5, 10])).sum(-1).tolist() == [3] * 5


def test_smoothing_preserves_a_constant_vector_and_averages_neighbours():
    assert torch.equal(Smooth(window=5).augment(torch.full((3, 9), 2.5)), torch.full((3, 9), 2.5))
    out = Smooth(window=3).augment(torch.tensor([[0.0, 0.0, 3.0, 0.0, 6.0]]))
    assert torch.allclose(out, torch.tensor([[0.0, 1.0, 1.0, 3.0, 4.0]]))  # edges replicated
    with pytest.raises(ValueError, match="window"):
        Smooth(window=2)


def test_translation_shifts_by_the_drawn_offset():
    x = torch.arange(1.0, 21.0).repeat(64, 1)  # d = 20, max shift 2
    out = Translate(max_fraction=0.1, seed=7).augment(x)
    offsets = Translate(max_fraction=0.1, seed=7).draw_offsets(x.shape)
    assert set(offsets.tolist()) == {-2, -1, 0, 1, 2}
    for row, k in zip(out, offsets.tolist()):
        expected = torch.zeros(20)
        if k >= 0:
            expected[k:] = x[0, : 20 - k]
        else:
            expected[:k] = x[0, -k:]
        assert torch.equal(row, expected)


def test_histogram_entropy_matches_hand_computation():
    # one chunk of 4 values over 2 bins between min 0 and max 1: {0, 0.2} -> bin 0, {0.9, 1} -> bin 1: 1 bit
    x = torch.tensor([[0.0], [0.2], [0.9], [1.0]])
    assert torch.allclose(chunk_entropy_histogram(x, chunk_ids(1, 1), bins=2), torch.tensor([1.0]))
    # 3 of 4 in one bin: -(3/4 log2 3/4 + 1/4 log2 1/4)
    x = torch.tensor([[0.0], [0.1], [0.2], [1.0]])
    h = -(0.75 * math.log2(0.75) + 0.25 * math.log2(0.25))
    assert torch.allclose(chunk_entropy_histogram(x, chunk_ids(1, 1), bins=2), torch.tensor([h]))
    assert chunk_entropy_histogram(torch.ones(5, 2), chunk_ids(2, 2)).tolist() == [0.0, 0.0]
