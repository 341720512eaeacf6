"""``python -m ssrs_torchrl``: the training command, as ``ssrs-train``."""
from ssrs_torchrl.cli import main

main()
