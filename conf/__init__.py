"""Hydra's configs. The wheel installs this directory as the package ``ssrs_torchrl.conf`` (Hydra's ``pkg://``
config source needs this file to find it); the checkout's ``train.py`` reads it in place."""
