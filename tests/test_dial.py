"""How much SSRS shapes: the base-weight dial, the φ* controller, and where shaped rewards land."""
import pytest
import torch
from conftest import make_batch, set_constant_logits
from test_config import make_cfg

from ssrs_torchrl.analysis.inference import Variant, make_pu_task, score, train_estimator
from ssrs_torchrl.config import ConfigError, validate_config
from ssrs_torchrl.control import ShapedFractionController, threshold_offsets
from ssrs_torchrl.diagnostics import landing_metrics, steps_to_next_reward
from ssrs_torchrl.objectives import SSRSLoss
from ssrs_torchrl.relabel import BufferRelabel
from ssrs_torchrl.trainer import make_replay_buffer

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
    with pytest.raises(ValueError, match="shaping.base_weight"):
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


def test_threshold_offsets_are_where_decoding_flips():
    torch.manual_seed(0)
    log_q = torch.randn(500, 3).log_softmax(-1) * 3
    log_q = log_q.log_softmax(-1)
    from ssrs_torchrl.estimator import RewardSet

    z = RewardSet(3, base_reward=0.0)
    z.update(torch.tensor([1.0, 2.0]))
    delta = threshold_offsets(log_q, 0.7)
    for eps, expect in ((-1e-3, False), (1e-3, True)):  # just below each row's offset: not shaped; just above: shaped
        ctrl = ShapedFractionController()
        shifted = (log_q + torch.tensor([0.0, 1.0, 1.0]) * (delta.clamp(-20, 20) + eps).unsqueeze(-1)).log_softmax(-1)
        finite = delta.abs() < 20
        shaped = ctrl.decode(shifted, z, 0.7, update=False) != 0
        assert (shaped[finite] == expect).all()


def test_buffer_mode_holds_the_target_share_of_stored_unlabelled_rows(estimator):
    with torch.no_grad():  # sharpen the random heads: a row whose non-base mass is split evenly between
        for head in (estimator.net.q_head, estimator.net.v_head):  # two values cannot pass λ at any offset
            head[-1].weight.mul_(30)
    ctrl = ShapedFractionController(0.05)
    relabel = BufferRelabel(estimator, p_u=0.5, controller=ctrl, seed=0)
    from omegaconf import OmegaConf

    rb = make_replay_buffer(OmegaConf.create({"buffer_size": 5000, "batch_size": 64}), [])
    data = make_batch(n=4000, rewards=[0.0] * 3900 + [1.0] * 100)
    relabel.init_keys(data)
    rb.extend(data)
    relabel(rb)
    stored = rb.storage.get(slice(0, len(rb)))
    unlabelled = stored["next", "reward"].reshape(-1) == 0
    share = stored["next", "shaped"].reshape(-1)[unlabelled].float().mean()
    assert abs(share - 0.05) < 0.005  # 5 % of all stored unlabelled rows: 10 % of the p_u = 0.5 drawn
    assert not stored["next", "shaped"].reshape(-1)[~unlabelled].any()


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
    from ssrs_torchrl.shaping import make_shaping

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
