import pytest
import torch
from conftest import make_batch, set_constant_logits
from test_relabel import decodable_batch, set_feature_decoder
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from ssrs_torchrl.ssrs.relabel import BufferRelabel, adaptive_p_u

N_UNLABELLED, N_LABELLED = 300, 20


def filled_buffer(relabel):
    rewards = torch.cat([torch.zeros(N_UNLABELLED), torch.full((N_LABELLED,), 5.0)])
    data = relabel.init_keys(make_batch(rewards=rewards))
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(1000), batch_size=32)
    rb.extend(data)
    return rb, data


def stored(rb, key):
    return rb.storage.get(slice(0, len(rb))).get(key).squeeze(-1)


def test_exactly_the_chosen_fraction_of_unlabelled_rows_is_shaped(estimator):
    set_constant_logits(estimator, [0.0, 10.0, 0.0])  # every chosen row decodes to z = 1
    relabel = BufferRelabel(estimator, p_u=0.1, seed=0)
    rb, data = filled_buffer(relabel)
    chosen = relabel(rb)
    assert chosen.numel() == 30 and chosen.unique().numel() == 30 and (chosen < N_UNLABELLED).all()
    shaped = stored(rb, ("next", "reward_shaped"))
    assert (shaped[chosen] == 1.0).all()
    assert int((shaped[:N_UNLABELLED] != 0).sum()) == 30
    assert stored(rb, ("next", "shaped")).sum() == 30
    # labelled rows and the env reward are never touched
    assert (shaped[N_UNLABELLED:] == 5.0).all()
    assert torch.equal(stored(rb, ("next", "reward")), data["next", "reward"].squeeze(-1))


def test_a_new_pass_with_a_new_estimator_replaces_the_labels(estimator):
    set_constant_logits(estimator, [0.0, 10.0, 0.0])
    relabel = BufferRelabel(estimator, p_u=0.5, seed=0)
    rb, _ = filled_buffer(relabel)
    first = relabel(rb)
    set_constant_logits(estimator, [0.0, 0.0, 10.0])  # the estimator now says z = 5
    second = relabel(rb)
    shaped = stored(rb, ("next", "reward_shaped"))
    assert (shaped[second] == 5.0).all()
    stale = first[~torch.isin(first, second)]
    assert stale.numel() > 0 and (shaped[stale] == 0.0).all()  # old labels reset to r0
    assert (shaped[:N_UNLABELLED] == 1.0).sum() == 0


def test_below_threshold_keeps_r0_and_samples_carry_the_key(estimator):
    set_constant_logits(estimator, [0.0, 0.5, 0.0])
    relabel = BufferRelabel(estimator, p_u=1.0, seed=0)
    rb, _ = filled_buffer(relabel)
    assert relabel(rb).numel() == N_UNLABELLED
    assert (stored(rb, ("next", "reward_shaped"))[:N_UNLABELLED] == 0).all()
    assert ("next", "reward_shaped") in rb.sample().keys(True)


def test_chunked_inference_shapes_each_row_from_its_own_transition(estimator):
    set_feature_decoder(estimator, q_feature=4, v_feature=0)  # each row's decision depends on its own a and s'
    rewards = torch.cat([torch.zeros(N_UNLABELLED), torch.full((N_LABELLED,), 5.0)])
    data, expected = decodable_batch(rewards, seed=5)
    assert {0.0, 1.0, 5.0} <= set(expected[:N_UNLABELLED].tolist())  # rows really differ
    results = []
    for chunk_size in (65536, 7):  # one pass, and 22 chunks of the 150 drawn rows (the last one short)
        relabel = BufferRelabel(estimator, p_u=0.5, seed=0, chunk_size=chunk_size)
        rb = TensorDictReplayBuffer(storage=LazyTensorStorage(1000), batch_size=32)
        rb.extend(relabel.init_keys(data.clone()))
        chosen = relabel(rb)
        shaped = stored(rb, ("next", "reward_shaped"))
        want = torch.zeros(N_UNLABELLED)
        want[chosen] = expected[chosen]  # a drawn row gets its own α(q, λ), an undrawn one r0
        assert torch.equal(shaped[:N_UNLABELLED], want)
        assert torch.equal(stored(rb, ("next", "shaped"))[:N_UNLABELLED], want != 0)
        assert (shaped[N_UNLABELLED:] == 5.0).all()  # labelled rows keep their reward
        results.append(shaped)
    assert torch.equal(results[0], results[1])


@pytest.mark.parametrize(
    "n_labelled, n_stored, progress, expected",
    [(10, 1000, 0.1, 0.01), (49, 100, 0.9, 0.01), (50, 10_000, 0.2, 0.05), (50, 10_000, 0.5, 0.04), (500, 1000, 0.1, 0.1)],
)
def test_adaptive_p_u(n_labelled, n_stored, progress, expected):
    assert adaptive_p_u(n_labelled, n_stored, progress) == pytest.approx(expected)
