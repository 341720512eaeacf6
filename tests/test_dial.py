"""How much SSRS shapes: the base-weight dial, the φ* controller, and where shaped rewards land."""
import pytest
import torch
from conftest import make_batch, set_constant_logits
from test_config import make_cfg

from ssrs_torchrl.analysis.inference import Variant, make_pu_task, score, train_estimator
from ssrs_torchrl.ssrs.control import ShapedFractionController, threshold_offsets
from ssrs_torchrl.ssrs.diagnostics import landing_metrics, steps_to_next_reward
from ssrs_torchrl.ssrs.objectives import SSRSLoss
from ssrs_torchrl.ssrs.relabel import BufferRelabel
from ssrs_torchrl.train.config import ConfigError, validate_config
from ssrs_torchrl.train.loop import make_replay_buffer

TEST = make_pu_task(20_000, torch.Generator().manual_seed(99))


def test_the_dial_moves_the_shaped_share_monotonically():
    shares = []
    for weight in (1.0, 0.3, 0.1, 0.03, 0.0):
        est, ctrl, _ = train_estimator(Variant(f"w={weight}", {"base_weight": weight}), steps=300)
        shares.append(score(est, ctrl, TEST)["shaped"])
    assert shares == sorted(shares), shares
    assert shares[0] < 0.1 and shares[-1] > 0.9  # from "the false positives" to the literal paper's "everything"


def test_base_weight_zero_is_the_literal_paper_and_one_is_balanced(estimator):
    td = make_batch(rewards=[0.0] * 12 + [1.0, 5.0, 1.0, 5.0])
    for prefix in ((), ("next",)):
        td[(*prefix, "state_weak")], td[(*prefix, "state_strong")] = td[(*prefix, "state")], 2 * td[(*prefix, "state")]
    estimator.eval()
    literal = SSRSLoss(estimator, base_supervision="none")(td)["loss_r"]
    balanced = SSRSLoss(estimator)(td)["loss_r"]
    torch.testing.assert_close(SSRSLoss(estimator, base_weight=0.0)(td)["loss_r"], literal)
    torch.testing.assert_close(SSRSLoss(estimator, base_weight=1.0)(td)["loss_r"], balanced)
    with pytest.raises(ValueError, match=r"SSRSLoss base_weight=1.5 must lie in \[0, 1\]"):
        SSRSLoss(estimator, base_weight=1.5)


@pytest.mark.slow
@pytest.mark.parametrize("target, steps", [(0.0, 400), (0.02, 2000), (0.1, 2000)])
def test_the_controller_holds_the_target_share_for_thousands_of_updates(target, steps):
    _, ctrl, shares = train_estimator(Variant("φ*", target=target), steps=steps, p_u=0.5, trace=True)
    shares = torch.tensor(shares[200:])  # after a short settling
    if target == 0:
        assert shares.max() == 0  # shapes nothing, ever
        return
    windows = shares.reshape(-1, 100).mean(1)  # 100 updates each
    assert abs(shares.mean() - target) < 0.1 * target, shares.mean()
    assert ((windows - target).abs() < 0.25 * target).all(), windows  # no drift, no runaway


@pytest.mark.parametrize("threshold", [0.3, 0.4, 0.7])
def test_threshold_offsets_are_where_decoding_flips(threshold):
    torch.manual_seed(0)
    log_q = (torch.randn(2000, 3).log_softmax(-1) * 3).log_softmax(-1)
    from ssrs_torchrl.ssrs.estimator import RewardSet

    z = RewardSet(3, base_reward=0.0)
    z.update(torch.tensor([1.0, 2.0]))
    delta = threshold_offsets(log_q, threshold)
    finite = delta.abs() < 20
    q = log_q.exp()
    argmax_binds = (q[:, 0].log() - q[:, 1:].max(-1).values.log()) > delta - 1e-6  # where "beats q_0" decides
    if threshold < 0.5:  # below ½ the argmax condition decides some rows: dropping it must show
        assert (argmax_binds & finite).sum() > 100
    for eps, expect in ((-1e-3, False), (1e-3, True)):  # just below each row's offset: not shaped; just above: shaped
        ctrl = ShapedFractionController()
        shifted = (log_q + torch.tensor([0.0, 1.0, 1.0]) * (delta.clamp(-20, 20) + eps).unsqueeze(-1)).log_softmax(-1)
        shaped = ctrl.decode(shifted, z, threshold, update=False) != 0
        assert (shaped[finite] == expect).all()


def _candidate_log_q(n: int, g: torch.Generator) -> torch.Tensor:
    """log q of ``n`` candidate rows of a two-value Z, P(rewarded) spread over (0, 1) on a logit scale."""
    p = torch.sigmoid(torch.randn(n, generator=g) * 2.5 - 3.0)
    return torch.stack([1 - p, p], -1).log()


def _drive(ctrl, z, batches: int, g, *, p_u: float = 0.1, batch_size: int = 256, threshold: float = 0.8):
    """Feed the controller ``batches`` sampled batches (each unlabelled row a candidate with probability p_u) and
    return, after each, the share of the whole unlabelled population its offset shapes (with the p_u thinning)."""
    population = _candidate_log_q(100_000, g)
    flips = threshold_offsets(population, threshold)
    held = []
    for _ in range(batches):
        n = int(torch.binomial(torch.tensor(float(batch_size)), torch.tensor(p_u), generator=g))
        ctrl.decode(_candidate_log_q(n, g), z, threshold, p_u=p_u)
        held.append(p_u * float((flips < ctrl.offset).float().mean()))
    return torch.tensor(held)


def _two_value_set(rewarded: bool):
    from ssrs_torchrl.ssrs.estimator import RewardSet

    z = RewardSet(2, base_reward=0.0)
    if rewarded:
        z.update(torch.tensor([1.0]))
    return z


def test_the_controller_starts_at_the_first_reward():
    g = torch.Generator().manual_seed(0)
    ctrl, z = ShapedFractionController(0.02, p_u=0.1), _two_value_set(rewarded=False)
    for _ in range(300):  # Z = {r0}: every row's offset is +inf, nothing can be shaped, nothing is learnt
        log_q = torch.stack([torch.zeros(25), torch.full((25,), -torch.inf)], -1)
        assert (ctrl.decode(log_q, z, 0.8, p_u=0.1) == 0).all()
    assert float(ctrl.offset) == 0.0 and int(ctrl.filled) == 0
    z.update(torch.tensor([1.0]))  # the first reward
    held = _drive(ctrl, z, 200, g)
    assert abs(held[10:].mean() - 0.02) < 0.25 * 0.02, held[:20]
    assert abs(held[10:60].mean() - 0.02) < 0.25 * 0.02  # from the tenth batch on, not only in the long run


@pytest.mark.parametrize("target", [0.001, 0.005, 0.02, 0.1])
def test_the_controller_holds_small_targets(target):
    g = torch.Generator().manual_seed(1)
    ctrl = ShapedFractionController(target, p_u=0.1)
    settle = 2 * ctrl.window.numel() // 25 + 10  # two windows' worth of batches (~25.6 candidates each)
    held = _drive(ctrl, _two_value_set(rewarded=True), settle + 1500, g)[settle:]
    assert abs(held.mean() - target) < 0.25 * target, (held.mean(), target)


def test_a_target_too_small_for_the_batch_is_refused_with_the_fix():
    with pytest.raises(ConfigError, match=r"cannot be held at batch_size=256 and shaping.p_u=0.1.*"
                                          r"target_shaped_fraction=0.0002 or more"):
        validate_config(make_cfg("shaping.target_shaped_fraction=0.0001"))
    validate_config(make_cfg("shaping.target_shaped_fraction=0.0002"))
    validate_config(make_cfg("shaping.target_shaped_fraction=0.0001", "shaping.mode=buffer"))  # a pass sees the buffer


def test_buffer_mode_holds_the_target_share_of_stored_unlabelled_rows_pass_after_pass(estimator):
    from omegaconf import OmegaConf

    ctrl = ShapedFractionController(0.05, p_u=0.5)
    relabel = BufferRelabel(estimator, p_u=0.5, controller=ctrl, seed=0, chunk_size=500)  # 4 decodes a pass
    rb = make_replay_buffer(OmegaConf.create({"buffer_size": 5000, "batch_size": 64}), [])
    data = make_batch(n=4000, rewards=[0.0] * 3900 + [1.0] * 100)
    relabel.init_keys(data)
    rb.extend(data)
    offsets = []
    for scale in (30.0, 3.0, 10.0):  # the estimator changes between passes: each pass must follow it
        torch.manual_seed(int(scale))
        with torch.no_grad():  # sharp random heads: a row whose non-base mass is split evenly between
            for head in (estimator.net.q_head, estimator.net.v_head):  # two values cannot pass λ at any offset
                head[-1].weight.normal_(0, scale)
        relabel(rb)
        offsets.append(float(ctrl.offset))
        stored = rb.storage.get(slice(0, len(rb)))
        unlabelled = stored["next", "reward"].reshape(-1) == 0
        share = stored["next", "shaped"].reshape(-1)[unlabelled].float().mean()
        assert abs(share - 0.05) < 0.005, (scale, share)  # 5 % of all stored unlabelled rows: 10 % of the p_u = 0.5 drawn
        assert not stored["next", "shaped"].reshape(-1)[~unlabelled].any()
    assert len(set(offsets)) == 3  # a new offset each pass


def test_a_target_above_p_u_is_refused_with_the_fix():
    with pytest.raises(ConfigError, match=r"set shaping.p_u=0.2 or more"):
        validate_config(make_cfg("shaping.target_shaped_fraction=0.2", "shaping.p_u=0.1"))
    validate_config(make_cfg("shaping.target_shaped_fraction=0.05"))
    validate_config(make_cfg("shaping.target_shaped_fraction=0.5", "shaping.adaptive_p_u=true"))  # capped at p_u


def test_steps_to_next_reward_and_landing_on_a_hand_built_rollout():
    # two episodes: rewards at steps 3 and 40 of the first (50 steps), none in the second (10 steps)
    rewarded = torch.zeros(60, dtype=torch.bool)
    rewarded[[3, 40]] = True
    done = torch.zeros(60, dtype=torch.bool)
    done[[49, 59]] = True
    d = steps_to_next_reward(rewarded, done)
    assert d[:3].tolist() == [3.0, 2.0, 1.0]
    assert d[4].item() == 36.0 and d[39].item() == 1.0 and d[8].item() == 32.0
    assert torch.isinf(d[40:]).all()  # nothing ahead in episode 1 after step 40, nothing in episode 2

    shaped = torch.zeros(60, dtype=torch.bool)
    shaped[[2, 39, 38, 50]] = True  # three just before a reward (d = 1, 1, 2), one with no reward ahead
    m = landing_metrics(shaped, ~rewarded, d)
    assert m["landing/d1"] == 1.0 and m["landing/d2"] == 0.5  # d = 1: steps 2 and 39; d = 2: steps 1 and 38
    n_never = int((torch.isinf(d) & ~rewarded).sum())  # 9 + 10 = 19
    assert m["landing/never"] == pytest.approx(1 / n_never)
    assert m["lift_d1"] == pytest.approx(((2 + 1) / (2 + 2)) / ((1 + 1) / (n_never + 2)))
    assert "landing/d17-31" in m and m["landing/d17-31"] == 0.0


def test_the_plug_in_logs_the_unlabelled_share_and_the_offset(estimator):
    from ssrs_torchrl.envs import EnvInfo
    from ssrs_torchrl.train.shaping import make_shaping

    cfg = make_cfg("env=venture", "algo=c51", "augment=gaussian", "shaping.p_u=1.0", "shaping.target_shaped_fraction=0.25")
    info = EnvInfo(obs_dim=4, action_dim=2, discrete_actions=False, has_success=False, frame_skip=1)
    shaping = make_shaping(cfg.shaping, cfg.augment, info, 0.0, seed=0)
    from omegaconf import OmegaConf

    rb = shaping.make_replay_buffer(OmegaConf.create({"buffer_size": 1000, "batch_size": 400}), shaping.transforms())
    data = make_batch(n=800, rewards=[0.0] * 790 + [1.0] * 10)
    shaping.observe(data)
    rb.extend(data)
    set_constant_logits(shaping.estimator, torch.zeros(shaping.reward_set.capacity))  # the offset decides
    shaping.estimator.net.q_head[-1].weight.data.normal_()  # ... row by row
    batch = rb.sample()
    metrics = shaping.update(batch, step=1)  # not an estimator step (update_every = 2): the shaping metrics only
    assert set(metrics) == {"ssrs/shaped_fraction", "ssrs/unlabelled_shaped_fraction", "ssrs/logit_offset"}
    assert metrics["ssrs/unlabelled_shaped_fraction"] == pytest.approx(0.25, abs=0.03)
    assert float(metrics["ssrs/logit_offset"]) == float(shaping.controller.offset) != 0
    assert "controller.offset" in shaping.state_dict()  # checkpointed with the plug-in
