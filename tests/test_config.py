"""Compose every config option (without running it) and check validation messages."""
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from ssrs_torchrl.train.config import ConfigError, validate_config

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
GROUPS = {g: sorted(p.stem for p in (CONF / g).glob("*.yaml")) for g in ("env", "algo", "shaping", "augment", "logger")}


def make_cfg(*overrides):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def test_defaults():
    cfg = make_cfg()
    assert (cfg.env.name, cfg.algo.name, cfg.shaping.name) == ("fetch_reach", "ddpg", "ssrs")
    for key in ("seed", "total_frames", "eval_every", "eval_episodes", "threads", "device"):
        assert key in cfg
    validate_config(cfg)


@pytest.mark.parametrize("group, option", [(g, o) for g, opts in GROUPS.items() for o in opts])
def test_every_option_composes_and_resolves(group, option):
    overrides = [f"{group}={option}"]
    if group == "env" and make_cfg(*overrides).env.action_type == "discrete":
        overrides.append("algo=c51")  # the default ddpg needs continuous actions
    if group == "algo" and make_cfg(*overrides).algo._registry_.get("requires", {}).get("actions") == ["discrete"]:
        overrides.append("env=venture")
    if group == "algo" and option == "rcp":
        overrides.append("shaping=none")  # RCP is a baseline to SSRS, not a backbone for it
    if group == "env" and make_cfg(*overrides).env.base_reward is None:
        overrides.append("shaping=none")  # a dense twin: the oracle of the test bed, no r0 for SSRS to infer from
    cfg = make_cfg(*overrides)
    OmegaConf.to_container(cfg, resolve=True)  # every interpolation resolves
    if group == "env":
        assert cfg.env.name == option
    if group in ("algo", "shaping"):
        assert cfg[group].name == option
    validate_config(cfg)


@pytest.mark.parametrize("preset", sorted(p.stem for p in (CONF / "experiment").glob("*.yaml")))
def test_every_experiment_preset_composes(preset):
    cfg = make_cfg(f"+experiment={preset}")
    OmegaConf.to_container(cfg, resolve=True)
    validate_config(cfg)


def test_paper_presets_follow_the_paper():
    for game, algo in [("kangaroo", "c51"), ("seaquest", "c51"), ("montezuma", "discrete_sac"),
                       ("venture", "discrete_sac"), ("hero", "discrete_sac")]:
        cfg = make_cfg(f"+experiment=paper_{game}")
        assert (cfg.env.name, cfg.algo.name, cfg.buffer_size) == (game, algo, 30000)
        assert cfg.total_frames * cfg.env.frame_skip == 1_000_000


def test_the_atari_grid_runs_each_game_on_its_paper_preset_with_seeds_outermost():
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    with initialize_config_dir(str(CONF), version_base="1.3"):
        params = compose("config", overrides=["+experiment=atari_grid"], return_hydra_config=True).hydra.sweeper.params
    (cells,) = BasicSweeper.split_arguments(OverridesParser.create().parse_overrides(
        [f"{k}={v}" for k, v in params.items()]), None)
    assert len(cells) == 27 and [c[0] for c in cells[:9]] == ["seed=0"] * 9  # one seed of every cell first
    shaping = {"+arm=plain": ("none", None), "+arm=ssrs": ("ssrs", None), "+arm=ssrs_target_0.02": ("ssrs", 0.02)}
    for cell in cells[:9]:
        cfg = make_cfg(*cell, "+experiment=atari_grid")  # a job's overrides: the sweep's cell, then the command's
        game = cell[1].removeprefix("+game=")
        preset = make_cfg(cell[2], f"+experiment=paper_{game}")  # the same cell from the game's own preset
        assert OmegaConf.to_container(cfg.env) == {**OmegaConf.to_container(preset.env), "eval_max_steps": 27_000}
        assert preset.env.eval_max_steps < 27_000  # the grid plays evaluations to ALE's own cap, as training's
        assert (cfg.algo, cfg.shaping, cfg.augment) == (preset.algo, preset.shaping, preset.augment)
        assert (cfg.shaping.name, cfg.shaping.get("target_shaped_fraction")) == shaping[cell[2]], cell
        assert (cfg.total_frames, cfg.eval_every, cfg.buffer_size) == (250_000, 25_000, 30_000)
        assert cfg.eval_exploration == "random"  # discrete SAC's argmax stood still in Hero
    assert {make_cfg(*c, "+experiment=atari_grid").algo.name for c in cells[:9]} == {"c51", "discrete_sac"}


def test_the_paper_protocol_presets_run_the_papers_code_setting():
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    for game, algo in [("hero", "discrete_sac"), ("seaquest", "c51")]:
        cfg = make_cfg(f"+experiment=paper_protocol_{game}")
        validate_config(cfg)
        paper = make_cfg(f"+experiment=paper_{game}")
        assert (cfg.env.name, cfg.algo.name, cfg.shaping.name, cfg.augment) == (game, algo, "ssrs", paper.augment)
        assert (cfg.env.sticky_actions, list(cfg.env.frame_skip)) == (0.0, [2, 5])  # v4's semantics, on v5's id
        assert cfg.env.id == f"ALE/{game.capitalize()}-v5"
        assert cfg.total_frames == 4 * paper.total_frames == 1_000_000  # agent steps: Tianshou's env_step
        for key in ("buffer_size", "init_random_frames", "frames_per_batch", "utd", "batch_size", "eval_episodes"):
            assert cfg[key] == paper[key], key  # the paper's settings as the project has them
        assert cfg.total_frames // cfg.eval_every == 20 and cfg.checkpoint.every > 0
        assert cfg.env.eval_max_steps * 2 >= 108_000  # ALE's own cap ends an evaluation episode, as a training one
        with initialize_config_dir(str(CONF), version_base="1.3"):
            params = compose("config", overrides=[f"+experiment=paper_protocol_{game}"],
                             return_hydra_config=True).hydra.sweeper.params
        assert list(params) == ["seed", "+arm"]  # seeds outermost
        (cells,) = BasicSweeper.split_arguments(OverridesParser.create().parse_overrides(
            [f"{k}={v}" for k, v in params.items()]), None)
        assert cells == [["seed=0", "+arm=plain"], ["seed=0", "+arm=ssrs"]]
        for cell, shaping in zip(cells, ("none", "ssrs")):
            job = make_cfg(*cell, f"+experiment=paper_protocol_{game}")
            assert (job.shaping.name, job.env.name, job.algo.name, job.total_frames) == (shaping, game, algo, 1_000_000)


@pytest.mark.parametrize("experiment", sorted(p.stem for p in (CONF / "experiment").glob("*.yaml")
                                               if "+arm:" in p.read_text()))
def test_every_arm_a_sweep_names_keeps_its_shaping(experiment):
    # In a job's overrides the sweep's +arm comes before +experiment: a preset that names a shaping would overrule
    # the arm's (atari_grid's plain arm once ran SSRS so).
    with initialize_config_dir(str(CONF), version_base="1.3"):
        params = compose("config", overrides=[f"+experiment={experiment}"], return_hydra_config=True).hydra.sweeper.params
    arms = str(params["+arm"]).split(",")
    assert len(arms) >= 2
    game = [f"+game={str(params['+game']).split(',')[0]}"] if "+game" in params else []  # a job's order
    for arm in arms:
        alone, in_sweep = make_cfg(f"+arm={arm}"), make_cfg(*game, f"+arm={arm}", f"+experiment={experiment}")
        assert in_sweep.shaping.name == alone.shaping.name, (experiment, arm)
        for key in ("target_shaped_fraction", "beta", "monotonicity"):
            assert in_sweep.shaping.get(key) == alone.shaping.get(key), (experiment, arm, key)
        if alone.algo.name != make_cfg().algo.name:  # an arm that is an algorithm of its own (rcp)
            assert in_sweep.algo.name == alone.algo.name, (experiment, arm)
        validate_config(in_sweep)  # and the job would start


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        out.update(_flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


COMMITTED = sorted((ROOT / "results").glob("*/*/config_history.yaml"))
#: presets renamed since a committed grid ran from them (results folder -> {the override then: the override now})
RENAMED = {"testbed_pointmaze_medium": {"+experiment=testbed_pointmaze_medium": "+experiment=testbed_pointmaze_medium_v1"}}
#: arm values changed since a committed grid ran (results folder -> {arm override: what reproduces it today}):
#: the first test bed's ssrs_potential ran before its arm named the pilot's scale
PINNED = {"testbed_pointmaze_medium": {"+arm=ssrs_potential": ["shaping.potential_scale=1"]}}


@pytest.mark.skipif(not COMMITTED, reason="no committed results in this checkout")
def test_a_preset_still_composes_to_the_runs_committed_from_it():
    # A new seed of a committed grid must pair with its runs: the preset they were started from, composed with
    # the same overrides today, gives every value they ran with (keys added since aside; registry metadata,
    # which says where code lives, aside). The paper presets' eval_every and the estimator period K changed
    # after some grids ran: those grids' presets pin the old values.
    import yaml

    ignored = ("seed", "resume", "device", "threads", "progress", "logger", "checkpoint", "hydra")
    checked = 0
    for path in COMMITTED:
        overrides = yaml.safe_load(path.read_text())[0]["overrides"]
        renamed = RENAMED.get(path.parent.parent.name, {})
        overrides = [renamed.get(o, o) for o in overrides]
        pinned = PINNED.get(path.parent.parent.name, {})
        overrides += [extra for o in overrides for extra in pinned.get(o, [])]
        if not any(o.startswith("+experiment=") for o in overrides):
            continue
        then = _flat(yaml.safe_load((path.parent / "config.yaml").read_text()))
        now = _flat(OmegaConf.to_container(make_cfg(*overrides), resolve=True))
        differ = {k: (then[k], now[k]) for k in then.keys() & now.keys()
                  if then[k] != now[k] and k.split(".")[0] not in ignored and "_registry_" not in k}
        assert not differ, f"{path.parent.relative_to(ROOT)}: {overrides} now composes {differ} (then, now)"
        checked += 1
    assert checked >= 50


def test_n_z_follows_the_env_unless_overridden():
    assert make_cfg().shaping.n_z == make_cfg().env.n_z
    assert make_cfg("shaping.n_z=5").shaping.n_z == 5


@pytest.mark.parametrize(
    "override, key",
    [
        ("total_frames=0", "total_frames"),
        ("total_frames=-5", "total_frames"),
        ("shaping.n_z=1", "shaping.n_z"),
        ("shaping.threshold=0", "shaping.threshold"),
        ("shaping.threshold=1.5", "shaping.threshold"),
        ("shaping.p_u=1.2", "shaping.p_u"),
        ("shaping.p_u=-0.1", "shaping.p_u"),
        ("shaping.beta=2", "shaping.beta"),
        ("shaping.base_supervision=sometimes", "shaping.base_supervision"),
        ("eval_episodes=0", "eval_episodes"),
        ("utd=0", "utd"),
        ("device=tpu", "device"),
        ("env.action_type=discrete", "algo=ddpg"),
        ("augment.strong.name=rotate", "augment.strong.name"),
        ("shaping.update_every=0", "shaping.update_every"),
        ("shaping.dropout=1.0", "shaping.dropout"),
        ("batch_size=0", "batch_size"),
        ("reward_scale=log", "reward_scale"),
        ("eval_exploration=greedy", "eval_exploration"),
        ("shaping.mode=online", "shaping.mode"),
        ("shaping.relabel_every=0", "shaping.relabel_every"),
    ],
)
def test_bad_values_are_refused_with_the_key_named(override, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        validate_config(make_cfg(override))


@pytest.mark.parametrize("frame_skip", ["[4,4]", "[5,2]", "[0,3]", "[2,3,4]", "[2.5,5]", "0", "four", "[2]"])
def test_a_bad_atari_frame_skip_is_refused_with_the_key_and_the_fix(frame_skip):
    with pytest.raises(ConfigError, match=r"env\.frame_skip=.* is not allowed: set an int >= 1 .* or a range \[low, "
                                          r"high\] .* high exclusive \(env\.frame_skip=\[2, 5\] is 2, 3 or 4 frames"):
        validate_config(make_cfg("env=hero", "algo=c51", f"env.frame_skip={frame_skip}"))


def test_atari_sticky_actions_must_be_a_probability_and_a_frame_skip_range_is_allowed():
    for bad in ("1.5", "-0.1", "often"):
        with pytest.raises(ConfigError, match=r"env\.sticky_actions=.* is not allowed: it must be a float in \[0, 1\]"):
            validate_config(make_cfg("env=seaquest", "algo=c51", f"env.sticky_actions={bad}"))
    validate_config(make_cfg("env=hero", "algo=c51", "env.sticky_actions=0", "env.frame_skip=[2,5]"))
    validate_config(make_cfg("env=hero", "algo=c51", "env.frame_skip=[4,5]"))  # always 4, as ALE allows


def test_the_ale_semantics_name_v5_v4_and_the_mean_frame_skip():
    from ssrs_torchrl.schema import ale_label, ale_semantics, mean_frame_skip

    v5 = ale_semantics(make_cfg("env=hero").env)
    assert v5 == {"id": "ALE/Hero-v5", "semantics": "v5", "sticky_actions": 0.25, "frame_skip": 4, "mean_frame_skip": 4,
                  "frames_exact": True}
    v4 = ale_semantics(make_cfg("env=hero", "env.sticky_actions=0", "env.frame_skip=[2,5]").env)
    assert (v4["semantics"], v4["frame_skip"], v4["mean_frame_skip"], v4["frames_exact"]) == ("v4", [2, 5], 3.0, False)
    assert (ale_label(v5), ale_label(v4)) == ("v5 (sticky 0.25, skip 4)", "v4 (sticky 0, skip 2–4)")
    assert ale_label(ale_semantics({"sticky_actions": 0.1, "frame_skip": [2, 4]})) == "(sticky 0.1, skip 2–3)"
    assert mean_frame_skip([2, 4]) == 2.5 and ale_semantics(make_cfg().env) is None  # Fetch: no ALE


def test_threshold_of_one_is_allowed():
    validate_config(make_cfg("shaping.threshold=1.0", "shaping.p_u=0", "shaping.beta=1"))


def test_every_registered_builder_and_schema_loads():
    from ssrs_torchrl.registry import AUGMENTATION_NAMES, load
    from ssrs_torchrl.ssrs.augment import AUGMENTATIONS

    assert sorted(AUGMENTATIONS) == sorted(AUGMENTATION_NAMES)
    for group in ("env", "algo", "shaping"):
        for option in GROUPS[group]:
            meta = make_cfg(f"{group}={option}")[group]._registry_
            assert callable(load(meta.builder)), (group, option)
            if meta.get("schema"):
                assert load(meta.schema).rules, (group, option)


def test_a_builder_that_does_not_exist_is_refused_by_name():
    from ssrs_torchrl.registry import load

    with pytest.raises(ConfigError, match=r"cannot load 'ssrs_torchrl.envs:make_mujoco_env'"):
        load("ssrs_torchrl.envs:make_mujoco_env")


def test_a_section_without_a_registry_entry_is_refused_with_the_fix():
    cfg = make_cfg()
    OmegaConf.set_struct(cfg, False)
    del cfg.algo["_registry_"]
    with pytest.raises(ConfigError, match=r"algo='ddpg' has no _registry_.builder .* docs/extending.md"):
        validate_config(cfg)


def test_validation_imports_no_torch():
    import subprocess
    import sys

    code = "import sys, ssrs_torchrl.train.config; print('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "False"


def test_the_ssrs_target_arm_is_the_variant_on_ssrs_one_preset_of_the_dial():
    arm = make_cfg("+arm=ssrs_target_0.02")
    variant = make_cfg("shaping=ssrs", "+variant=target_0.02")
    assert arm.shaping.target_shaped_fraction == 0.02 and arm.shaping == variant.shaping
    assert make_cfg("+experiment=testbed_pointmaze_medium", "+arm=ssrs_target_0.02").shaping == make_cfg(
        "+experiment=testbed_pointmaze_medium", "shaping=ssrs", "+variant=target_0.02").shaping
