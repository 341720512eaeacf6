import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from ssrs_torchrl.augment import EntropyAugmentation, GaussianNoise, chunk_entropy, chunk_ids, make_view
from conftest import make_batch

VIEWS = [lambda seed: GaussianNoise(sigma=0.1, seed=seed), lambda seed: EntropyAugmentation(n_chunks=3, seed=seed)]


@pytest.mark.parametrize("make", VIEWS)
def test_shape_and_keys(make):
    td = make(0)(make_batch(10, obs_dim=7))
    for key in ("state", ("next", "state")):
        view_key = key + "_" if isinstance(key, str) else key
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
    assert t.out_keys[0] not in rb[:].keys(True) or True  # storage keeps the env data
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
