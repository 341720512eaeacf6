"""``python tests/_killer.py <phase> <train.py args>``: train.py, SIGKILLed at one phase of a save (the torture
test's aimed kills). Phases: ``stage`` (components written, not published), ``publish`` (published, no integrity
record), ``integrity`` (its record half written), ``config`` (``config.yaml`` half written at the session's start)."""
import os
import runpy
import signal
import sys
from pathlib import Path


def _die():
    os.kill(os.getpid(), signal.SIGKILL)


def arm(phase: str) -> None:
    from torchrl.checkpoint import Checkpoint

    from ssrs_torchrl.train import checkpointing

    if phase == "stage":
        Checkpoint._publish_path = staticmethod(lambda source, destination: _die())
    elif phase == "publish":
        checkpointing.write_integrity = lambda path: _die()
    elif phase == "integrity":
        def half(path):
            (Path(path) / ".integrity.json.tmp").write_text('{"manifest.json": "')
            _die()
        checkpointing.write_integrity = half
    elif phase == "config":
        from ssrs_torchrl.train import rundir

        real = rundir._write_all

        def half(fd, data):  # the bytes of config.yaml (its draft, however it is written) cut short, then the kill
            if Path(os.readlink(f"/proc/self/fd/{fd}")).name not in ("config.yaml", ".config.yaml.tmp"):
                return real(fd, data)
            real(fd, data[:200])
            _die()
        rundir._write_all = half
    else:
        raise SystemExit(f"unknown phase {phase}")


if __name__ == "__main__":
    arm(sys.argv[1])
    train = str(Path(__file__).resolve().parents[1] / "train.py")
    sys.argv = [train, *sys.argv[2:]]
    runpy.run_path(train, run_name="__main__")
