"""The model group: one config says how every network of a run is built."""
import pytest
import torch
from test_config import make_cfg
from torch import nn

from ssrs_torchrl.algos import make_backbone, make_network_factory
from ssrs_torchrl.envs import describe_env, make_env
from ssrs_torchrl.models import ACTIVATIONS, DEFAULT_NETWORK, MLPFactory
from ssrs_torchrl.schema import MLP as MLP_SCHEMA
from ssrs_torchrl.train.config import ConfigError, validate_config
from ssrs_torchrl.train.shaping import make_shaping


def activations(*modules: nn.Module) -> set[type]:
    return {type(m) for module in modules for m in module.modules() if type(m) in ACTIVATIONS.values()}


def loss_networks(loss) -> list[nn.Module]:
    """A torchrl loss keeps its networks functional: the modules sit unregistered in its ``__dict__``."""
    return [v for v in vars(loss).values() if isinstance(v, nn.Module)] + [loss]


def test_the_schema_lists_every_activation_the_factory_builds():
    (rule,) = [r for r in MLP_SCHEMA.rules if r.key == "activation"]  # the schema is torch-free: kept equal by hand
    assert set(rule.choices) == set(ACTIVATIONS)


def test_layer_norm_follows_each_hidden_layer_and_dropout_precedes_it():
    net = MLPFactory(activation="elu", layer_norm=True)(in_features=3, out_features=2, num_cells=[8, 4], dropout=0.5)
    kinds = [type(m).__name__ for m in net]
    assert kinds == ["Linear", "Dropout", "LayerNorm", "ELU", "Linear", "Dropout", "LayerNorm", "ELU", "Linear"]
    assert [m.normalized_shape for m in net if isinstance(m, nn.LayerNorm)] == [(8,), (4,)]
    assert net(torch.zeros(5, 3)).shape == (5, 2)


def test_the_default_factory_builds_what_the_builders_built_before():
    # a ReLU MLP, layer for layer, with the same initial weights under the same seed as torchrl's MLP
    from torchrl.modules import MLP

    torch.manual_seed(0)
    ours = DEFAULT_NETWORK(in_features=6, out_features=3, num_cells=[16, 16])
    torch.manual_seed(0)
    theirs = MLP(in_features=6, out_features=3, num_cells=[16, 16], activation_class=nn.ReLU)
    assert [type(m) for m in ours] == [type(m) for m in theirs]
    assert all(torch.equal(a, b) for a, b in zip(ours.state_dict().values(), theirs.state_dict().values()))


@pytest.mark.parametrize("env, algo, shaping", [("fetch_reach", "ddpg", "ssrs"), ("fetch_reach", "sac", "sors"),
                                                ("venture", "c51", "ssrs"), ("venture", "discrete_sac", "ssrs"),
                                                ("venture", "dqn", "none"), ("fetch_reach", "rcp", "none")])
def test_model_activation_reaches_every_network_of_the_run(env, algo, shaping):
    fast = ["env.norm_init_steps=50"] if env.startswith("fetch") else []
    cfg = make_cfg(f"env={env}", f"algo={algo}", f"shaping={shaping}", "model.activation=tanh", *fast)
    validate_config(cfg)
    network = make_network_factory(cfg.model)
    e = make_env(cfg.env, seed=0)
    backbone = make_backbone(e, cfg.algo, network)
    plugin = make_shaping(cfg.shaping, cfg.augment, describe_env(e), float(cfg.env.base_reward), network=network)
    assert activations(*loss_networks(backbone.loss), backbone.explore_policy) == {nn.Tanh}
    if shaping != "none":
        assert activations(plugin) == {nn.Tanh}  # the SSRS estimator's heads, SORS's ensemble


@pytest.mark.parametrize("override, message", [
    ("model.activation=swish", "model.activation='swish'"),
    ("model.layer_norm=1", "model.layer_norm=1"),
    ("+model.depth=3", "unknown config key model.depth"),
    ("+algo.gama=0.9", "unknown config key algo.gama"),  # a typo in an algo section (or its yaml)
    ("algo.hidden_sizes=[]", "algo.hidden_sizes"),
    ("algo.tau=0", "algo.tau=0"),
    ("shaping.hidden=[64,0]", "shaping.hidden"),
])
def test_bad_model_and_algo_keys_are_refused_with_the_key(override, message):
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("(", r"\(")):
        validate_config(make_cfg(override))


def test_c51_support_must_be_ordered():
    with pytest.raises(ConfigError, match="algo.v_min=20"):
        validate_config(make_cfg("env=venture", "algo=c51", "algo.v_min=20"))
