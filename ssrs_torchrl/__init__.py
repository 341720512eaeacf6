"""Semi-Supervised Reward Shaping (SSRS) for sparse-reward RL, as a TorchRL pipeline."""
__version__ = "0.1.0"
