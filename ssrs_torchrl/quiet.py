"""Keep library notices off a user's terminal unless ``verbose=true``: the progress bar and our own
messages should be what a run prints. Call before torchrl or gymnasium_robotics is imported."""
from __future__ import annotations

import logging
import os

_quiet = False


def quiet_libraries() -> None:
    """torchrl's INFO lines ("Initialized LazyTensorStorage …"), gymnasium-robotics' Adroit notice, and
    (when an Atari env is built, see :func:`quiet_ale`) ALE's banner."""
    global _quiet
    _quiet = True
    os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")  # read by torchrl when it is first imported
    logging.getLogger("torchrl").setLevel(os.environ["RL_LOGGING_LEVEL"])  # in case it already was
    try:  # gymnasium_robotics prints every notice of farama_notifications for its version on import
        from farama_notifications import notifications

        notifications.pop("gymnasium_robotics", None)
    except ImportError:
        pass


def quiet_ale() -> None:
    """ALE's banner and ROM notices, if :func:`quiet_libraries` ran. Called by the Atari env builder, so
    that a run on another family does not import ale_py (half a second) at all."""
    if not _quiet:
        return
    try:
        import ale_py

        ale_py.ALEInterface.setLoggerMode(ale_py.LoggerMode.Error)
    except (ImportError, AttributeError):
        pass
