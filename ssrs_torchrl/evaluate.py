"""``python -m ssrs_torchrl.evaluate``: score a saved run's policy.

The command's name; its code is :mod:`ssrs_torchrl.train.evaluate`."""
import sys

from ssrs_torchrl.train.evaluate import main

if __name__ == "__main__":
    sys.exit(main())
