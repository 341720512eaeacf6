"""``python -m ssrs_torchrl.status``: what a sweep's runs are doing.

The command's name; its code is :mod:`ssrs_torchrl.train.status`."""
import sys

from ssrs_torchrl.train.status import main

if __name__ == "__main__":
    sys.exit(main())
