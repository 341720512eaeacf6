"""End to end on the real FetchReach env: the reward the SSRS pipeline shapes is the reward the backbone's loss
uses. The run is built as training builds it (``make_run``: env, DDPG, SSRS plug-in, replay buffer and its
transforms), filled with real transitions, and the estimator is forced to decode every transition to z = 0
(the "success" reward) with p_u = 1, so every unlabelled row (env reward −1) must reach the loss as 0."""
import torch
from conftest import set_constant_logits
from test_config import make_cfg

from ssrs_torchrl.train.loop import make_run

BASE = ["env.norm_init_steps=200", "batch_size=64", "shaping.p_u=1.0", "logger=none", "progress=false"]


def collect(run, steps=100):
    """Real random-action transitions, one of them turned into a success so Z = {−1, 0} and the labelled
    store is not empty (what a rewarded step does)."""
    data = run.env.rollout(steps, break_when_any_done=False)
    data["next", "reward"][7] = 0.0
    run.shaping.observe(data)
    run.rb.extend(data)
    assert run.shaping.reward_set.values.tolist() == [-1.0, 0.0]
    set_constant_logits(run.shaping.estimator, [0.0, 10.0])  # q ≈ 1 on z = 0 for every transition
    return data


def bootstrapped_target(loss, batch, reward, gamma):
    """r + γ·(1 − terminated)·Q'(s', π'(s')) by hand, with the target actor and critic."""
    nxt = batch.get("next").select("state").clone()
    with torch.no_grad():
        with loss.target_actor_network_params.to_module(loss.actor_network):
            loss.actor_network(nxt)
        with loss.target_value_network_params.to_module(loss.value_network):
            loss.value_network(nxt)
    q_next = nxt["state_action_value"].squeeze(-1)
    terminated = batch["next", "terminated"].squeeze(-1).float()
    return reward.squeeze(-1) + gamma * (1 - terminated) * q_next


def check_loss_reads(run, batch, shaped_key, env_key, gamma):
    backbone = run.backbone
    backbone.update(batch.clone())  # one real step first, so the online and target networks differ
    loss = backbone.loss
    shaped, env = batch["next", shaped_key].squeeze(-1), batch["next", env_key].squeeze(-1)
    unlabelled = env == -1.0
    assert unlabelled.sum() > batch.numel() // 2
    assert (shaped[unlabelled] == 0.0).all() and torch.equal(shaped[~unlabelled], env[~unlabelled])

    out = loss(batch.clone())
    expected = bootstrapped_target(loss, batch, batch["next", shaped_key], gamma)
    assert torch.allclose(out["target_value"], expected, atol=1e-5)  # the shaped r in r + γ·Q'(s', π'(s'))
    pred = out["pred_value"]
    assert torch.allclose(out["loss_value"], (pred - expected).pow(2).mean(), rtol=1e-5)

    # the same batch with the env reward where the loss reads: the target moves by exactly r_shaped − r_env
    as_env = batch.clone()
    as_env.set(("next", shaped_key), batch["next", env_key].clone())
    out_env = loss(as_env)
    assert torch.allclose(out["target_value"] - out_env["target_value"], shaped - env, atol=1e-5)
    assert (out["target_value"] - out_env["target_value"])[unlabelled].min() > 0.99
    assert not torch.allclose(out["loss_value"], out_env["loss_value"])


def test_ddpg_value_target_consumes_the_sample_mode_shaped_reward(tmp_path):
    cfg = make_cfg(*BASE)
    assert (cfg.algo.name, cfg.shaping.name, cfg.shaping.mode) == ("ddpg", "ssrs", "sample")
    run = make_run(cfg, tmp_path)
    assert run.backbone.reward_key == ("next", "reward")
    data = collect(run)
    batch = run.shaping.post_sample(run.rb.sample())  # views + relabel ran inside sample()
    assert batch["next", "shaped"].sum() > 0
    check_loss_reads(run, batch, "reward", "reward_env", float(cfg.algo.gamma))
    assert torch.equal(run.rb.storage.get(slice(0, len(data)))["next", "reward"], data["next", "reward"])  # storage kept


def test_ddpg_value_target_consumes_the_buffer_mode_shaped_reward(tmp_path):
    cfg = make_cfg(*BASE, "shaping.mode=buffer", "shaping.relabel_every=100")
    run = make_run(cfg, tmp_path)
    assert run.backbone.reward_key == ("next", "reward_shaped")
    data = collect(run)
    run.shaping.after_extend(run.rb, len(data), 0.5)  # the scheduled relabel pass writes storage
    assert int(run.shaping.relabel_passes) == 1
    batch = run.shaping.post_sample(run.rb.sample())
    env = batch["next", "reward"].squeeze(-1)
    assert (env[env != 0] == -1).all()  # the env reward is untouched in storage and in the sample
    check_loss_reads(run, batch, "reward_shaped", "reward", float(cfg.algo.gamma))
