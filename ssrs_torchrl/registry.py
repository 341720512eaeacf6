"""The names every config choice may take, importable without torch so bad input is refused fast.

The builders' own registries (``algos.ALGOS``, ``augment.AUGMENTATIONS``, …) are checked against these
in ``tests/test_config.py``.
"""

#: algo name -> the action type it needs (``any``: both)
ALGO_ACTIONS = {
    "ddpg": "continuous",
    "sac": "continuous",
    "c51": "discrete",
    "dqn": "discrete",
    "discrete_sac": "discrete",
    "rcp": "any",
}
AUGMENTATION_NAMES = ("cutout", "entropy", "gaussian", "smooth", "translate")
FAMILIES = ("fetch", "atari")
SHAPINGS = ("none", "ssrs", "sors", "her")
