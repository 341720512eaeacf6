"""The SSRS component (ssrs_torchrl.ssrs.SSRS) and the public API: what a TorchRL user's own loop relies on --
the wiring, the cadence (backbone updates or env steps), errors that name the missing key or the wrong argument,
and checkpoints written before the component existed."""
import pytest
import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.testing.mocking_classes import ContinuousActionVecMockEnv, DiscreteActionVecMockEnv

import ssrs_torchrl
from ssrs_torchrl import SSRS, SSRSLoss, SSRSRelabel
from ssrs_torchrl.ssrs import RewardEstimator, RewardSet


def transitions(n=32, obs_dim=3, action_dim=2, rewarded=4, obs_key="observation", seed=0):
    g = torch.Generator().manual_seed(seed)
    reward = torch.zeros(n, 1)
    reward[:rewarded] = 1.0
    return TensorDict({obs_key: torch.randn(n, obs_dim, generator=g), "action": torch.randn(n, action_dim, generator=g),
                       ("next", obs_key): torch.randn(n, obs_dim, generator=g), ("next", "reward"): reward}, [n])


def make_ssrs(**kwargs):
    torch.manual_seed(0)
    return SSRS(3, 2, base_reward=0.0, **{"labelled_batch_size": 4, "seed": 0, **kwargs})


def test_the_public_api_is_importable_from_the_package_and_lists_its_names():
    for name in ssrs_torchrl.__all__:
        assert getattr(ssrs_torchrl, name) is not None, name
    assert {"SSRS", "RewardSet", "RewardEstimator", "SSRSLoss", "SSRSRelabel", "PotentialShaping", "GaussianNoise",
            "EntropyAugmentation"} <= set(ssrs_torchrl.__all__)
    with pytest.raises(AttributeError):
        ssrs_torchrl.NotAName  # noqa: B018


def test_importing_the_package_does_not_import_torch():
    import subprocess
    import sys

    code = "import sys, ssrs_torchrl, ssrs_torchrl.schema; print('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "False"


def test_from_env_reads_the_specs():
    ssrs = SSRS.from_env(ContinuousActionVecMockEnv(), base_reward=0.0)
    assert (ssrs.estimator.net.obs_dim, ssrs.estimator.net.action_dim, ssrs.estimator.net.discrete_actions) == (7, 7, False)
    discrete = SSRS.from_env(DiscreteActionVecMockEnv(), base_reward=0.0)
    assert discrete.estimator.net.discrete_actions and discrete.estimator.net.action_dim == 7
    with pytest.raises(KeyError, match=r"no observation 'state' \(argument obs_key\).*observation"):
        SSRS.from_env(ContinuousActionVecMockEnv(), base_reward=0.0, obs_key="state")


def test_observe_grows_z_and_keeps_the_rewarded_transitions():
    ssrs = make_ssrs()
    ssrs.observe(transitions(rewarded=0))
    assert len(ssrs.reward_set) == 1 and len(ssrs.labelled) == 0
    ssrs.observe(transitions(rewarded=5))
    assert len(ssrs.reward_set) == 2 and len(ssrs.labelled) == 5 and int(ssrs.env_steps) == 64


def test_a_buffer_with_the_transform_gives_batches_the_step_trains_on():
    ssrs = make_ssrs(update_every=1, p_u=1.0, threshold=0.5)
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(100), batch_size=16)
    for t in ssrs.transforms():
        rb.append_transform(t)
    data = transitions()
    ssrs.observe(data)
    rb.extend(data)
    batch = rb.sample()
    assert {("next", "reward_env"), ("next", "shaped")} <= set(batch.keys(True))
    before = [p.clone() for p in ssrs.estimator.parameters()]
    metrics = ssrs.step(batch)
    assert int(ssrs.estimator_updates) == 1 and all(torch.isfinite(metrics[f"ssrs/loss_{k}"]) for k in ("r", "s", "qv"))
    assert any(not torch.equal(a, b) for a, b in zip(before, ssrs.estimator.parameters()))
    assert not ssrs.estimator.training  # eval between steps: relabelling needs no mode round trip


def test_cadence_in_backbone_updates():
    ssrs = make_ssrs(update_every=3)
    ssrs.observe(transitions())
    batch = ssrs.transforms()[0](transitions())
    for _ in range(7):
        ssrs.step(batch)
    assert int(ssrs.estimator_updates) == 3  # updates 0, 3 and 6
    assert int(ssrs.backbone_updates) == 7


def test_cadence_in_env_steps():
    ssrs = make_ssrs(update_every_env_steps=50)
    batch = ssrs.transforms()[0](transitions())
    ssrs.observe(transitions(n=120))  # 120 env steps: two estimator steps due
    for _ in range(10):
        ssrs.step(batch)
    assert int(ssrs.estimator_updates) == 2
    ssrs.observe(transitions(n=30))  # 150: one more
    for _ in range(10):
        ssrs.step(batch)
    assert int(ssrs.estimator_updates) == 3


def test_env_steps_observed_without_updates_do_not_pile_up():
    ssrs = make_ssrs(update_every_env_steps=50)
    batch = ssrs.transforms()[0](transitions())
    for _ in range(10):  # a warm-up of 1000 env steps, no backbone update yet
        ssrs.observe(transitions(n=100))
    ssrs.observe(transitions(n=50))  # learning starts: one step due, not 21
    for _ in range(25):
        ssrs.step(batch)
    assert int(ssrs.estimator_updates) == 1


def test_no_estimator_step_before_a_rewarded_transition():
    ssrs = make_ssrs(update_every=1)
    ssrs.observe(transitions(rewarded=0))
    ssrs.step(ssrs.transforms()[0](transitions(rewarded=0)))
    assert int(ssrs.estimator_updates) == 0


# ---- errors that name what is missing -------------------------------------------------------------------------

def test_the_loss_without_the_views_names_the_missing_key():
    z = RewardSet(2, base_reward=0.0)
    z.update(torch.tensor([1.0]))
    loss = SSRSLoss(RewardEstimator(3, 2, z))
    data = transitions(obs_key="state")
    with pytest.raises(KeyError, match=r"no entry 'state_weak' \(the weak view of the state.*GaussianNoise"):
        loss(data)


def test_a_wrong_observation_key_is_named_by_the_relabel():
    z = RewardSet(2, base_reward=0.0)
    z.update(torch.tensor([1.0]))
    est = RewardEstimator(3, 2, z, obs_key="state")
    with pytest.raises(KeyError, match=r"SSRSRelabel: the batch has no entry 'state' .*obs_key='state'.*observation"):
        SSRSRelabel(est, p_u=1.0, seed=0)(transitions())


def test_a_wrong_observation_key_is_named_by_observe():
    ssrs = make_ssrs(obs_key="state")
    with pytest.raises(KeyError, match=r"SSRS.observe: the batch has no entry 'state'.*obs_key='state'"):
        ssrs.observe(transitions())


def test_a_wrong_action_size_names_the_argument_and_the_shape():
    ssrs = make_ssrs(update_every=1)
    ssrs.observe(transitions())
    with pytest.raises(ValueError, match=r"action_dim=2, but the action has shape \(\d+, 5\): expected \[\.\.\., 2\]"):
        ssrs.step(ssrs.transforms()[0](transitions(action_dim=5)))
    est = RewardEstimator(3, 4, RewardSet(2, base_reward=0.0), discrete_actions=True)
    with pytest.raises(ValueError, match=r"action_dim=4.*one-hot"):
        est.net.log_rq(torch.zeros(5, 3), torch.zeros(5, 3))
    with pytest.raises(ValueError, match=r"obs_dim=3, but the state has shape \(5, 6\)"):
        est.net.log_rv(torch.zeros(5, 6))


def test_a_batch_without_the_transform_is_named_by_step():
    ssrs = make_ssrs()
    with pytest.raises(KeyError, match=r"no entry \('next', 'shaped'\).*append ssrs.transforms\(\)"):
        ssrs.step(transitions())


@pytest.mark.parametrize("kwargs, match", [
    ({"n_z": 1}, r"^SSRS n_z=1 is not allowed: it must be an int >= 2\.$"),
    ({"p_u": 1.5}, r"^SSRS p_u=1.5 is not allowed: it must be a float in \[0, 1\]\.$"),
    ({"threshold": 0.0}, r"^SSRS threshold=0.0 is not allowed: it must be a float in \(0, 1\]\.$"),
    ({"beta": 2.0}, r"^SSRS beta=2.0 is not allowed"),
    ({"update_every": 0}, r"^SSRS update_every=0 is not allowed: it must be an int >= 1\.$"),
    ({"update_every_env_steps": 0}, r"^SSRS update_every_env_steps=0 is not allowed: .* or null\.$"),
    ({"mode": "nope"}, r"^SSRS mode='nope' is not allowed: it must be one of sample, buffer, potential\.$"),
    ({"target_shaped_fraction": 2.0}, r"^SSRS target_shaped_fraction=2.0 is not allowed"),
    ({"hidden": [64, 0]}, r"^SSRS hidden=\[64, 0\] is not allowed: it must be a non-empty list of int >= 1\.$"),
])
def test_range_errors_name_the_argument_and_what_it_must_be(kwargs, match):
    """The library's own words (an own-loop user has no Hydra keys); the trainer's schema names shaping.<key>."""
    with pytest.raises(ValueError, match=match):
        make_ssrs(**kwargs)
    from ssrs_torchrl.ssrs import SSRSConfig

    with pytest.raises(ValueError, match=match):
        SSRSConfig(**kwargs)


def test_an_unknown_knob_is_named_with_the_known_ones():
    with pytest.raises(TypeError, match=r"unexpected argument 'p_U'; its knobs are the fields of SSRSConfig: n_z, "):
        make_ssrs(p_U=0.2)


def test_a_config_and_keywords_combine_the_keywords_on_top():
    from ssrs_torchrl.ssrs import SSRSConfig

    ssrs = make_ssrs(config=SSRSConfig(p_u=0.3, update_every=7), update_every=3)
    assert (ssrs.config.p_u, ssrs.update_every, ssrs.relabel.p_u) == (0.3, 3, 0.3)


def test_a_knob_is_its_dataclass_field_and_its_yaml_line():
    """The trainer's yaml holds every SSRSConfig field (gamma and potential_scale in ssrs_potential.yaml) at the
    same default (N_z is the env's), and the schema of shaping=ssrs is derived from the dataclass."""
    from pathlib import Path

    from omegaconf import OmegaConf

    from ssrs_torchrl import schema
    from ssrs_torchrl.ssrs import SSRSConfig

    conf = Path(__file__).resolve().parents[1] / "conf" / "shaping"
    def load(name):  # OmegaConf reads the yaml as Hydra does (1e-3 is a float), interpolations left as written
        return OmegaConf.to_container(OmegaConf.load(conf / name), resolve=False)

    section = {k: v for k, v in load("ssrs.yaml").items() if k not in ("name", "_registry_")}
    potential = load("ssrs_potential.yaml")
    defaults = SSRSConfig.defaults()
    assert set(section) | {"gamma", "potential_scale"} == set(defaults)
    for key, value in section.items():
        expected = list(defaults[key]) if isinstance(defaults[key], tuple) else defaults[key]
        assert value == expected or key == "n_z", (key, value, expected)
    assert potential["potential_scale"] == defaults["potential_scale"] and potential["gamma"] == "${algo.gamma}"
    assert {r.key for r in schema.SSRS.rules} == set(section)
    assert {r.key for r in schema.SSRS_POTENTIAL.rules} == set(defaults)


# ---- state ------------------------------------------------------------------------------------------------------

def test_a_state_dict_without_the_cadence_counts_still_loads():
    """Checkpoints written before the component had its own counts (the trainer's, until then) load unchanged."""
    ssrs = make_ssrs()
    ssrs.observe(transitions())
    state = ssrs.state_dict()
    for name in ("backbone_updates", "env_steps", "estimator_steps_due"):
        state.pop(name)
    fresh = make_ssrs()
    fresh.load_state_dict(state)  # strict
    assert len(fresh.reward_set) == 2 and int(fresh.env_steps) == 0


def test_the_trainer_plugin_is_the_component():
    from ssrs_torchrl.train.shaping.her_ssrs import HERSSRSShaping
    from ssrs_torchrl.train.shaping.potential import SSRSPotentialShaping
    from ssrs_torchrl.train.shaping.ssrs import SSRSShaping

    assert all(issubclass(cls, SSRS) for cls in (SSRSShaping, SSRSPotentialShaping, HERSSRSShaping))


def test_the_env_step_cadence_is_a_config_key_off_by_default_and_checked():
    from omegaconf import open_dict
    from test_config import make_cfg

    from ssrs_torchrl.errors import ConfigError
    from ssrs_torchrl.train.config import validate_config

    assert make_cfg().shaping.update_every_env_steps is None
    validate_config(make_cfg("shaping.update_every_env_steps=50"))
    with pytest.raises(ConfigError, match="shaping.update_every_env_steps=0"):
        validate_config(make_cfg("shaping.update_every_env_steps=0"))
    saved = make_cfg()  # a config saved before the key existed still validates
    with open_dict(saved):
        del saved.shaping["update_every_env_steps"]
    validate_config(saved)


# ---- mis-wirings: each a named error or a warning, at the user's call ------------------------------------------

def test_repr_shows_the_component_and_its_loss_with_the_keys_it_reads():
    ssrs = make_ssrs()
    text = repr(ssrs)
    assert "SSRSLoss(" in text and "RewardEstimator(" in text
    assert "in_keys=['observation_weak', 'observation_strong', ('next', 'observation_weak')" in repr(ssrs.loss)


def test_the_method_package_exports_functions_that_do_not_shadow_its_modules():
    import ssrs_torchrl.ssrs as method

    assert callable(method.state_potential) and "potential" not in method.__all__
    assert method.PotentialShaping.__module__ == "ssrs_torchrl.ssrs.potential"
    assert method.potential.state_potential is method.state_potential  # the submodule, whatever was imported first


def test_float64_states_are_named_where_the_user_passes_them():
    ssrs = make_ssrs()
    data = transitions()
    data["observation"], data["next", "observation"] = data["observation"].double(), data["next", "observation"].double()
    with pytest.raises(TypeError, match=r"SSRS.observe: the states at 'observation' are torch.float64.*DoubleToFloat"):
        ssrs.observe(data)


@pytest.mark.parametrize("action, match", [
    (torch.full((32,), 7), r"indices at 'action' run from 7 to 7, outside \[0, 4\): build SSRS with action_dim"),
    (torch.randn(32, 4), r"neither indices nor one-hot vectors: build SSRS with discrete_actions=False"),
    (torch.rand(32, 1) * 3, r"floats that are not indices: build SSRS with discrete_actions=False"),
])
def test_actions_a_discrete_ssrs_cannot_read_are_named_at_observe(action, match):
    ssrs = SSRS(3, 4, base_reward=0.0, discrete_actions=True, seed=0)
    data = transitions()
    data["action"] = action
    with pytest.raises(ValueError, match=match):
        ssrs.observe(data)
    data["action"] = torch.arange(32) % 4  # indices in range: fine
    ssrs.observe(data)
    one_hot = SSRS(3, 4, base_reward=0.0, discrete_actions=True, seed=0)
    data["action"] = torch.nn.functional.one_hot(torch.arange(32) % 4, 4).float()  # one-hot rows: fine
    one_hot.observe(data)
    assert int(ssrs.env_steps) == int(one_hot.env_steps) == 32


def test_action_indices_given_to_a_continuous_ssrs_name_discrete_actions():
    ssrs = SSRS(3, 6, base_reward=0.0, seed=0)
    data = transitions()
    data["action"] = torch.arange(32) % 6
    with pytest.raises(ValueError, match=r"int64 of shape \(32,\), but SSRS was built for continuous actions of "
                                         r"action_dim=6 features. Discrete actions need discrete_actions=True"):
        ssrs.observe(data)


@pytest.mark.parametrize("r0", [1.0, -1.0])
def test_a_base_reward_that_is_not_the_common_reward_is_named(r0, caplog):
    """On a 0/1 task, r0 = 1 would make most rows 'labelled'; r0 = −1 fills Z with 0 and leaves 1 out: both say
    that r0 is wrong and which value it should be (not that N_z is too small)."""
    ssrs = SSRS(3, 2, base_reward=r0, seed=0)
    for seed in range(10):  # 320 rows, 4 of each 32 rewarded
        ssrs.observe(transitions(seed=seed))
    messages = [r.getMessage() for r in caplog.records]
    assert any(f"base_reward={r0:g}" in m and "Build SSRS with base_reward=0." in m for m in messages), messages
    assert not any("Set n_z" in m for m in messages)
    assert sum("base_reward=" in m for m in messages) == 1  # once


def test_a_right_base_reward_gives_no_warning(caplog):
    ssrs = make_ssrs()
    for seed in range(10):
        ssrs.observe(transitions(seed=seed))
    assert not [r for r in caplog.records if r.levelno >= 30]


def test_step_without_observe_warns_once(caplog):
    ssrs = make_ssrs()
    batch = ssrs.transforms()[0](transitions())
    ssrs.step(batch)
    ssrs.step(batch)
    warned = [r.getMessage() for r in caplog.records if "observe() has never been called" in r.getMessage()]
    assert len(warned) == 1 and "Call ssrs.observe(data) on every collected batch" in warned[0]


def test_sampling_without_step_warns(caplog):
    from ssrs_torchrl.ssrs.component import STEP_CHECK_BATCHES

    ssrs = make_ssrs()
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(100), batch_size=8)
    rb.append_transform(ssrs.transforms()[0])
    ssrs.observe(transitions())
    rb.extend(transitions())
    for _ in range(STEP_CHECK_BATCHES):
        rb.sample()
    assert not [r for r in caplog.records if r.levelno >= 30]
    ssrs.observe(transitions())
    assert "SSRS.step() was never called" in caplog.records[-1].getMessage()


def test_a_reward_key_of_ones_own_is_read_kept_and_shaped_under_its_name():
    """``reward_key="sparse"``: Z grows from ("next", "sparse"), the transform shapes it there and keeps the env's
    at ("next", "sparse_env"), the loss reads both, and ("next", "reward") is never touched: step for step the same
    rewards, flags and losses as the default key given the same data under ("next", "reward")."""
    from tensordict import TensorDict

    def make(**keys):
        torch.manual_seed(0)
        return SSRS(3, 2, base_reward=0.0, update_every=1, labelled_batch_size=4, p_u=1.0, threshold=0.5, seed=0, **keys)

    custom, default = make(reward_key="sparse"), make()
    assert custom.reward_key == ("next", "sparse") and custom.backbone_reward_key == ("next", "sparse")
    gen = torch.Generator().manual_seed(1)
    sparse = (torch.rand(64, 1, generator=gen) < 0.2).float()
    base = {"observation": torch.randn(64, 3, generator=gen), "action": torch.randn(64, 2, generator=gen),
            ("next", "observation"): torch.randn(64, 3, generator=gen)}
    ours = TensorDict({**base, ("next", "sparse"): sparse, ("next", "reward"): torch.full((64, 1), -5.0)}, [64])
    theirs = TensorDict({**base, ("next", "reward"): sparse}, [64])
    custom.observe(ours)
    default.observe(theirs)
    assert sorted(custom.reward_set.values.tolist()) == [0.0, 1.0] and len(custom.labelled) == len(default.labelled) > 0
    shaped_rows = 0
    for k in range(20):  # the labelled draw and dropout use torch's global generator: the same state for each
        a, b = custom.transforms()[0](ours.clone()), default.transforms()[0](theirs.clone())
        assert torch.equal(a["next", "sparse_env"], sparse) and torch.equal(a["next", "reward"], ours["next", "reward"])
        assert torch.equal(a["next", "sparse"], b["next", "reward"]) and torch.equal(a["next", "shaped"], b["next", "shaped"])
        shaped_rows += int(a["next", "shaped"].sum())
        la = (torch.manual_seed(k), custom.step(a))[1]["ssrs/loss"]
        lb = (torch.manual_seed(k), default.step(b))[1]["ssrs/loss"]
        assert torch.isfinite(la) and torch.allclose(la, lb)
    assert int(custom.estimator_updates) == 20 and shaped_rows > 0, shaped_rows  # the comparison saw shaping
    with pytest.raises(KeyError, match="reward_key"):
        custom.observe(ours.exclude(("next", "sparse")))


def test_a_backbone_loss_reading_another_reward_is_refused_with_the_fix():
    from torchrl.modules import QValueActor
    from torchrl.objectives import DQNLoss

    def loss():
        return DQNLoss(QValueActor(torch.nn.Linear(3, 2), in_keys=["observation"], action_space="one-hot"),
                       action_space="one-hot")

    ssrs = SSRS(3, 2, base_reward=0.0)
    assert ssrs.transforms(loss()) == [ssrs.relabel]  # the default: both read ("next", "reward")
    custom = loss()
    custom.set_keys(reward="other")
    with pytest.raises(ValueError, match=r"reads the reward at \('next', 'other'\).*loss.set_keys\(reward='reward'\)"):
        ssrs.transforms(custom)
    with pytest.raises(ValueError, match=r"set_keys\(reward='reward_shaped'\)"):
        SSRS(3, 2, base_reward=0.0, mode="buffer").check_loss(loss())
    with pytest.raises(TypeError, match="tensor_keys.reward"):
        ssrs.check_loss(torch.nn.Linear(1, 1))


def test_the_estimator_step_count_is_an_int_and_a_checkpoint_from_before_still_loads():
    from tensordict import TensorDict

    ssrs = SSRS(3, 2, base_reward=0.0, update_every=1, labelled_batch_size=4, seed=0)
    data = TensorDict({"observation": torch.randn(8, 3), "action": torch.randn(8, 2),
                       ("next", "observation"): torch.randn(8, 3),
                       ("next", "reward"): torch.tensor([[1.0]] + [[0.0]] * 7)}, [8])
    ssrs.observe(data)
    for _ in range(3):
        ssrs.step(ssrs.transforms()[0](data.clone()))
    assert ssrs.estimator_updates == 3 and type(ssrs.estimator_updates) is int
    old = ssrs.state_dict()
    old["estimator_updates"] = old.pop("_estimator_updates")  # the key a checkpoint of the tensor attribute holds
    fresh = SSRS(3, 2, base_reward=0.0, update_every=1, labelled_batch_size=4, seed=0)
    fresh.load_state_dict(old)
    assert fresh.estimator_updates == 3 and fresh.counters()["ssrs/estimator_updates"] == 3.0
