import pytest
import torch
from conftest import make_batch, set_constant_logits

from ssrs_torchrl.ssrs.estimator import RewardEstimator, RewardSet


def test_output_shapes_and_probabilities(estimator):
    td = estimator(make_batch(8))
    for key in RewardEstimator.OUT_KEYS:
        assert td[key].shape == (8, 3)
        assert torch.allclose(td[key].exp().sum(-1), torch.ones(8), atol=1e-5)


def test_q_is_the_c_mixture_of_rq_and_next_rv(estimator):
    estimator.eval()
    td = estimator(make_batch(8))
    rq, rv_next = td["ssrs", "log_rq"].exp(), td["ssrs", "log_rv_next"].exp()
    assert torch.allclose(td["ssrs", "log_q"].exp(), 0.5 * rq + 0.5 * rv_next, atol=1e-6)
    # R_V of s' really is R_V evaluated on the next state
    assert torch.allclose(td["ssrs", "log_rv_next"], estimator.net.log_rv(td["next", "state"]), atol=1e-6)


def test_c_weights_the_heads():
    z = RewardSet(2, base_reward=0.0)
    z.update(torch.tensor([1.0]))
    est = RewardEstimator(4, 2, z, c=0.25, dropout=0.0)
    out = est.net(*(make_batch(5)[k] for k in ("state", "action", ("next", "state"))))
    q = 0.25 * out.log_rq.exp() + 0.75 * out.log_rv_next.exp()
    assert torch.allclose(out.log_q.exp(), q, atol=1e-6)


def test_unused_slots_get_no_probability():
    z = RewardSet(4, base_reward=0.0)
    z.update(torch.tensor([1.0]))
    est = RewardEstimator(4, 2, z)
    td = est(make_batch(6))
    assert (td["ssrs", "log_q"].exp()[:, 2:] < 1e-6).all()


def test_discrete_actions_enter_one_hot():
    z = RewardSet(2, base_reward=0.0)
    est = RewardEstimator(4, 5, z, discrete_actions=True, dropout=0.0)
    obs = torch.randn(3, 4)
    idx = torch.tensor([0, 4, 2])
    one_hot = torch.nn.functional.one_hot(idx, 5)
    assert torch.allclose(est.net.log_rq(obs, idx), est.net.log_rq(obs, one_hot.float()))
    assert torch.allclose(est.net.log_rq(obs, idx.unsqueeze(-1)), est.net.log_rq(obs, one_hot.bool().long().float()))


def test_infer_restores_the_mode_and_has_no_grad(estimator):
    # constant logits make dropout invisible here: test_infer_has_dropout_off_on_a_random_net below guards it
    set_constant_logits(estimator, [0.0, 10.0, 0.0])
    estimator.train()
    b = make_batch(4)
    out = estimator.infer(b["state"], b["action"], b["next", "state"])
    assert out.tolist() == [1.0] * 4
    assert estimator.training  # mode restored
    assert not out.requires_grad


def test_infer_has_dropout_off_on_a_random_net(estimator):
    # every layer random (nothing zeroed), so dropout really changes the output in training mode
    torch.manual_seed(1)
    for m in estimator.modules():
        if isinstance(m, torch.nn.Linear):
            torch.nn.init.normal_(m.weight, std=0.5)
    b = make_batch(256)
    args = (b["state"], b["action"], b["next", "state"])
    estimator.train()
    with torch.no_grad():
        assert not torch.equal(estimator.net(*args).log_q, estimator.net(*args).log_q)  # dropout is live in training
    estimator.eval()
    with torch.no_grad():
        expected = estimator.reward_set.decode(estimator.net(*args).log_q.exp(), 0.5)
    assert len(expected.unique()) == 3  # rows decode to every value of Z: a changed decision shows
    estimator.train()
    estimator.threshold = 0.5
    for _ in range(3):  # called in training mode, infer decodes exactly what the eval-mode net decodes
        assert torch.equal(estimator.infer(*args), expected)
    assert estimator.training


def test_bad_c_is_refused(reward_set):
    with pytest.raises(ValueError, match="c=1.5"):
        RewardEstimator(4, 2, reward_set, c=1.5)
