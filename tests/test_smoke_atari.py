"""Tiny real-env training runs on every Atari game, backbone and shaping (in-process, to save start-up)."""
import math

import pytest
from test_config import make_cfg

from ssrs_torchrl.trainer import train

GAMES = ["venture", "montezuma", "kangaroo", "seaquest", "hero"]
TINY = ["total_frames=200", "init_random_frames=100", "frames_per_batch=50", "eval_every=200", "eval_episodes=1",
        "batch_size=32", "env.eval_max_steps=100", "progress=false", "logger=none", "shaping.labelled_batch_size=8"]


def check(summary, game, algo):
    assert (summary["env"], summary["algo"]) == (game, algo)
    assert summary["env_steps"] == 200 and summary["frames"] == 800  # 4 emulator frames per env step
    assert math.isfinite(summary["best_eval_return"]) and math.isfinite(summary["fps"])
    assert "best_eval_success_rate" not in summary  # ALE reports no success


@pytest.mark.slow
@pytest.mark.parametrize("shaping", ["ssrs", "none"])
@pytest.mark.parametrize("algo", ["c51", "discrete_sac"])
@pytest.mark.parametrize("game", GAMES)
def test_every_game_backbone_and_shaping(tmp_path, game, algo, shaping):
    overrides = [f"env={game}", f"algo={algo}", f"shaping={shaping}", *TINY]
    if shaping == "none":
        overrides.remove("shaping.labelled_batch_size=8")
    check(train(make_cfg(*overrides), tmp_path), game, algo)
    assert (tmp_path / "summary.json").exists()


@pytest.mark.slow
@pytest.mark.parametrize("augment", ["cutout", "smooth", "translate", "entropy_histogram"])
def test_every_augmentation_trains(tmp_path, augment):
    check(train(make_cfg("env=venture", "algo=dqn", f"augment={augment}", *TINY), tmp_path), "venture", "dqn")


@pytest.mark.slow
def test_buffer_mode_with_adaptive_p_u_trains(tmp_path):
    cfg = make_cfg("env=kangaroo", "algo=c51", "+experiment=buffer_mode", "shaping.relabel_every=100", *TINY)
    assert cfg.shaping.mode == "buffer" and cfg.shaping.adaptive_p_u
    check(train(cfg, tmp_path), "kangaroo", "c51")


@pytest.mark.slow
def test_paper_preset_composes_and_trains_with_a_tiny_budget(tmp_path):
    cfg = make_cfg("+experiment=[paper_seaquest,ablation_nst]", *TINY)
    assert (cfg.algo.name, cfg.buffer_size, cfg.shaping.monotonicity) == ("c51", 30000, False)
    check(train(cfg, tmp_path), "seaquest", "c51")
