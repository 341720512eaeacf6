"""Semi-Supervised Reward Shaping (SSRS) for sparse-reward RL, as a TorchRL pipeline."""
import sys

__version__ = "0.1.0"

# The modules that are commands (``python -m <module>``). tests/test_packaging.py checks this against the
# modules that have a ``__main__`` block.
COMMANDS = (
    "ssrs_torchrl",  # training: the same as ssrs-train
    "ssrs_torchrl.evaluate",
    "ssrs_torchrl.status",
    "ssrs_torchrl.analysis.aggregate",
    "ssrs_torchrl.analysis.consensus",
    "ssrs_torchrl.analysis.inference",
    "ssrs_torchrl.analysis.pilot",
    "ssrs_torchrl.analysis.results",
    "ssrs_torchrl.analysis.stats",
)


def _refuse_a_module_that_is_not_a_command() -> None:
    """``python -m ssrs_torchrl.trainer total_frames=500`` would import the module and exit 0, having trained
    nothing: refuse it (exit 2) and name the command. While ``-m`` imports the package, ``sys.argv[0]`` is
    ``"-m"`` and ``sys.orig_argv`` holds the module's name."""
    if sys.argv[:1] != ["-m"]:
        return
    argv = getattr(sys, "orig_argv", [])
    flag = next((i for i, a in enumerate(argv[1:], 1) if a.startswith("-m")), None)
    if flag is None:
        return
    module = argv[flag][2:] or (argv[flag + 1] if flag + 1 < len(argv) else "")
    if module.startswith(f"{__name__}.") and module not in COMMANDS and module != f"{__name__}.__main__":
        print(f"error: {module} is not a command. Train with `ssrs-train ...` (or `python -m ssrs_torchrl ...`, "
              f"`python train.py ...` in a checkout); the other commands are: {', '.join(COMMANDS[1:])}.",
              file=sys.stderr)
        sys.exit(2)


_refuse_a_module_that_is_not_a_command()
