"""Keep library notices off a user's terminal unless ``verbose=true``: the progress bar and our own
messages should be what a run prints. Call before torchrl or gymnasium_robotics is imported."""
from __future__ import annotations

import logging
import os


def quiet_libraries() -> None:
    """torchrl's INFO lines ("Initialized LazyTensorStorage …"), gymnasium-robotics' Adroit notice, ALE's banner."""
    os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")  # read by torchrl when it is first imported
    logging.getLogger("torchrl").setLevel(os.environ["RL_LOGGING_LEVEL"])  # in case it already was
    try:  # gymnasium_robotics prints every notice of farama_notifications for its version on import
        from farama_notifications import notifications

        notifications.pop("gymnasium_robotics", None)
    except ImportError:
        pass
    try:  # ALE's banner and ROM notices
        import ale_py

        ale_py.ALEInterface.setLoggerMode(ale_py.LoggerMode.Error)
    except (ImportError, AttributeError):
        pass
