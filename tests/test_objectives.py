import math

import pytest
import torch
from tensordict import TensorDict
from torch import nn

from ssrs_torchrl.ssrs.augment import EntropyAugmentation, GaussianNoise
from ssrs_torchrl.ssrs.estimator import RewardEstimator, RewardSet
from ssrs_torchrl.ssrs.objectives import SSRSLoss

EYE = torch.eye(4)
STRONG = EYE[[1, 2, 3, 0]]  # the strong view of row i is the one-hot of row i + 1
NEXT_WEAK = EYE[[2, 3, 0, 1]]
NEXT_STRONG = EYE[[3, 0, 1, 2]]
REWARD = torch.tensor([[1.0], [0.0], [0.0], [0.0]])  # r0 = 0, row 0 labelled


def total(out):
    """What an optimiser minimises, by torchrl's rule: the sum of the ``loss_*`` entries."""
    return sum(v for k, v in out.items() if k.startswith("loss_"))


def linear_estimator(seed=0, scale=3.0):
    """An estimator whose heads are bias-free linear maps, so every logit is a column of a weight."""
    z = RewardSet(2, base_reward=0.0)
    z.update(torch.tensor([1.0]))
    est = RewardEstimator(4, 1, z, dropout=0.0)
    g = torch.Generator().manual_seed(seed)
    est.net.q_head = nn.Linear(5, 2, bias=False)
    est.net.v_head = nn.Linear(4, 2, bias=False)
    with torch.no_grad():
        est.net.q_head.weight.copy_(scale * torch.randn(2, 5, generator=g))
        est.net.v_head.weight.copy_(scale * torch.randn(2, 4, generator=g))
    return est


def four_row_batch():
    return TensorDict(
        {"state_weak": EYE, "state_strong": STRONG, "action": torch.zeros(4, 1),
         ("next", "state_weak"): NEXT_WEAK, ("next", "state_strong"): NEXT_STRONG, ("next", "reward"): REWARD},
        [4],
    ).clone()  # tests write into it: never into the module constants


def hand_loss(wq, wv, lam, beta, base="balanced", monotonicity=True):
    """Row-by-row reference computation, written independently of SSRSLoss."""
    z = [0.0, 1.0]

    def softmax(v):
        e = torch.exp(v - v.max())
        return e / e.sum()

    def head_q(s):
        return softmax(wq @ torch.cat([s, torch.zeros(1)]))

    def head_v(s):
        return softmax(wv @ s)

    q_w = [0.5 * (head_q(EYE[i]) + head_v(NEXT_WEAK[i])) for i in range(4)]
    q_s = [0.5 * (head_q(STRONG[i]) + head_v(NEXT_STRONG[i])) for i in range(4)]
    ce = [-torch.log(q_w[i][int(REWARD[i])]) for i in range(4)]
    if base == "balanced":  # two classes present: row 0 alone, rows 1-3 together
        loss_r = 0.5 * ce[0] + 0.5 * (ce[1] + ce[2] + ce[3]) / 3
    elif base == "none":
        loss_r = ce[0]
    else:
        loss_r = sum(ce) / 4
    mask, terms = [], []
    for i in (1, 2, 3):
        conf, target = q_w[i].detach().max(0)
        m = bool(conf >= lam)
        mask.append(m)
        terms.append(-torch.log(q_s[i][target]) if m else torch.zeros(()))
    loss_s = sum(terms) / 3
    deltas = [sum(zk * p for zk, p in zip(z, head_q(EYE[i]))) - sum(zk * p for zk, p in zip(z, head_v(EYE[i]))) for i in range(4)]
    loss_qv = sum(min(d, torch.zeros(())) ** 2 for d in deltas) / 4 if monotonicity else torch.zeros(())
    total = loss_qv + beta * loss_s + (1 - beta) * loss_r
    return {"loss": total, "loss_r": loss_r, "loss_s": loss_s, "loss_qv": loss_qv}, mask, deltas


def pick_threshold(est):
    """λ halfway between the unlabelled rows' lowest and highest weak confidence: a mixed mask."""
    with torch.no_grad():
        conf = est.net(EYE, torch.zeros(4, 1), NEXT_WEAK).log_q.exp().max(-1).values[1:]
    return float(conf.min() + conf.max()) / 2


@pytest.mark.parametrize("base", ["balanced", "uniform", "none"])
def test_terms_match_hand_computation(base):
    est = linear_estimator(seed=1)
    lam = est.threshold = pick_threshold(est)
    out = SSRSLoss(est, beta=0.3, base_supervision=base)(four_row_batch())
    ref, mask, deltas = hand_loss(est.net.q_head.weight, est.net.v_head.weight, lam, 0.3, base)
    assert 0 < sum(mask) < 3, "the example should exercise both sides of the mask"
    assert any(d < 0 for d in deltas) and any(d > 0 for d in deltas), "and both signs of δ"
    for key, weight in (("loss_r", 0.7), ("loss_s", 0.3), ("loss_qv", 1.0)):  # torchrl's rule: L = sum of loss_*
        assert torch.allclose(out[key], weight * ref[key], atol=1e-6), key
    assert torch.allclose(out["term_r"], ref["loss_r"], atol=1e-6) and torch.allclose(out["term_s"], ref["loss_s"], atol=1e-6)
    assert torch.allclose(total(out), ref["loss"], atol=1e-6)
    assert math.isclose(out["mask_rate"].item(), sum(mask) / 3, abs_tol=1e-6)
    assert out["n_labelled"].item() == 1


def test_gradients_match_hand_computation_and_reach_both_heads():
    est = linear_estimator(seed=1)
    lam = est.threshold = pick_threshold(est)
    total(SSRSLoss(est, beta=0.5)(four_row_batch())).backward()
    wq = est.net.q_head.weight.detach().clone().requires_grad_()
    wv = est.net.v_head.weight.detach().clone().requires_grad_()
    hand_loss(wq, wv, lam, 0.5)[0]["loss"].backward()
    assert est.net.q_head.weight.grad.abs().sum() > 0 and est.net.v_head.weight.grad.abs().sum() > 0
    assert torch.allclose(est.net.q_head.weight.grad, wq.grad, atol=1e-6)
    assert torch.allclose(est.net.v_head.weight.grad, wv.grad, atol=1e-6)


def test_each_term_has_gradient_on_its_own():
    # the authors' code built L_r and L_QV from decoded floats, so only L_s had gradients
    est = linear_estimator(seed=1)
    est.threshold = pick_threshold(est)
    out = SSRSLoss(est)(four_row_batch())
    for key in ("loss_r", "loss_s", "loss_qv"):
        est.zero_grad()
        out[key].backward(retain_graph=True)
        assert est.net.q_head.weight.grad.abs().sum() > 0, key


def _set_heads(est, q_logits, v_logits):
    with torch.no_grad():
        est.net.q_head.weight.zero_()
        est.net.v_head.weight.zero_()
    est.net.q_head = nn.Sequential(est.net.q_head, _Bias(q_logits))
    est.net.v_head = nn.Sequential(est.net.v_head, _Bias(v_logits))


class _Bias(nn.Module):
    def __init__(self, logits):
        super().__init__()
        self.b = nn.Parameter(torch.tensor(logits))

    def forward(self, x):
        return x + self.b


def test_loss_qv_is_zero_when_delta_nonnegative_and_delta_squared_otherwise():
    est = linear_estimator()
    _set_heads(est, [0.0, 5.0], [5.0, 0.0])  # E_RQ[z] ≈ 1 > E_RV[z] ≈ 0: δ > 0
    assert SSRSLoss(est)(four_row_batch())["loss_qv"].item() == 0.0
    est = linear_estimator()
    _set_heads(est, [5.0, 0.0], [0.0, 5.0])  # δ ≈ −1
    p = torch.softmax(torch.tensor([5.0, 0.0]), 0)[1]
    delta = p - (1 - p)
    assert torch.allclose(SSRSLoss(est)(four_row_batch())["loss_qv"], delta ** 2, atol=1e-6)
    assert SSRSLoss(est, monotonicity=False)(four_row_batch())["loss_qv"].item() == 0.0


def test_strong_mask_also_requires_confident_strong_view():
    est = linear_estimator(seed=1)
    lam = est.threshold = pick_threshold(est)
    loose = SSRSLoss(est)(four_row_batch())
    strict = SSRSLoss(est, strong_mask=True)(four_row_batch())
    assert strict["mask_rate"] <= loose["mask_rate"]
    with torch.no_grad():
        q_s = est.net(STRONG, torch.zeros(4, 1), NEXT_STRONG).log_q.exp().max(-1).values[1:]
    q_w = est.net(EYE, torch.zeros(4, 1), NEXT_WEAK).log_q.exp().max(-1).values[1:]
    expected = ((q_w >= lam) & (q_s >= lam)).float().mean()
    assert torch.allclose(strict["mask_rate"], expected)


def test_env_reward_key_wins_over_shaped_reward():
    est = linear_estimator(seed=1)
    td = four_row_batch()
    base = SSRSLoss(est)(td.clone())
    td.set(("next", "reward_env"), td["next", "reward"].clone())
    td.set(("next", "reward"), torch.ones(4, 1))  # as if every row had been shaped
    assert torch.allclose(total(SSRSLoss(est)(td)), total(base))


def test_bad_arguments_are_refused():  # (a reward outside Z is left out: tests/test_long_runs.py)
    est = linear_estimator()
    bad = [({"beta": 1.1}, "beta"), ({"base_supervision": "x"}, "base_supervision"), ({"base_weight": -0.1}, "base_weight")]
    for kwargs, match in bad:
        with pytest.raises(ValueError, match=match):
            SSRSLoss(est, **kwargs)
    for lam in (0.0, 1.5):  # λ is the estimator's: refused where it is set, for the loss and every relabel
        with pytest.raises(ValueError, match=r"RewardEstimator threshold=.* \(λ\) must lie in \(0, 1\]"):
            est.threshold = lam
    assert SSRSLoss(est).threshold == est.threshold == 0.8


def _synthetic(n, g):
    s = torch.rand(n, 2, generator=g) * 2 - 1
    s_next = s + 0.05 * torch.randn(n, 2, generator=g)
    reward = (s_next.norm(dim=-1, keepdim=True) < 0.25).float()  # ≈ 5 % rewarded
    return TensorDict({"state": s, "action": torch.zeros(n, 1), ("next", "state"): s_next, ("next", "reward"): reward}, [n])


def _train(base_supervision, steps=300, seed=0):
    torch.manual_seed(seed)
    g = torch.Generator().manual_seed(seed)
    z = RewardSet(2, base_reward=0.0)
    z.update(torch.tensor([1.0]))
    est = RewardEstimator(2, 1, z, hidden=(64, 64), dropout=0.0)
    loss_fn = SSRSLoss(est, base_supervision=base_supervision)
    opt = torch.optim.Adam(est.parameters(), lr=3e-3)
    views = [GaussianNoise(sigma=0.05, seed=seed), EntropyAugmentation(n_chunks=2)]
    data = _synthetic(20_000, g)
    labelled = data[data["next", "reward"].squeeze(-1) > 0]
    for _ in range(steps):
        batch = torch.cat([data[torch.randint(len(data), (256,), generator=g)],
                           labelled[torch.randint(len(labelled), (64,), generator=g)]])
        for v in views:
            batch = v(batch)
        opt.zero_grad()
        total(loss_fn(batch)).backward()
        opt.step()
    test = _synthetic(4000, g)
    decoded = est.infer(test["state"], test["action"], test["next", "state"])
    far = test["next", "state"].norm(dim=-1) > 0.5
    rewarded = test["next", "reward"].squeeze(-1) > 0
    return decoded[far].mean().item(), decoded[rewarded].mean().item()


def test_literal_paper_variant_collapses_while_default_does_not():
    false_pos_literal, _ = _train("none")
    false_pos_default, recall_default = _train("balanced")
    assert false_pos_literal > 0.9  # "every state is rewarded"
    assert false_pos_default < 0.05
    assert recall_default > 0.5


def test_loss_qv_is_measured_in_units_of_the_reward_spread():
    # the same heads over Z = {0, 1} and Z = {0, 200}: L_QV must not grow with the reward scale
    def qv(reward_value):
        est = linear_estimator()
        est.reward_set.values[1] = reward_value
        _set_heads(est, [5.0, 0.0], [0.0, 5.0])
        td = four_row_batch()
        td["next", "reward"] = td["next", "reward"] * reward_value
        return SSRSLoss(est)(td)["loss_qv"]

    assert torch.allclose(qv(1.0), qv(200.0))
