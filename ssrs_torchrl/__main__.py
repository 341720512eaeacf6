"""``python -m ssrs_torchrl``: the training command, as ``ssrs-train``."""
from ssrs_torchrl.train.cli import main

main()
