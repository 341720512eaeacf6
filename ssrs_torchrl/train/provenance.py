"""What made a run's numbers: the code version that ran each session and the evaluation protocol.

A ``summary.json`` names both, so a table can refuse to pool runs of different code or protocols without saying
so (``analysis/results.py``). The code version is the git commit of the checkout the package was imported from,
with a dirty flag for uncommitted changes to tracked files, or the installed package's version where the package
is not in a git checkout (a wheel install).
"""
from __future__ import annotations

import subprocess
from functools import lru_cache
from pathlib import Path

import ssrs_torchrl

#: how evaluation episodes are drawn (``trainer.evaluate``): recorded in every summary. Runs without the field
#: predate it: they played either one env's consecutive episodes or the same start states at every evaluation.
EVAL_PROTOCOL = {
    "id": "fresh-paired-v2",
    "rule": "episode i of evaluation k is seeded from (seed, 'eval/k/i'): fresh start states at every evaluation, "
            "the same ones for every run at that seed and k",
}
UNRECORDED = "unrecorded"


def _git(root: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=20, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


@lru_cache(maxsize=1)
def code_version() -> dict:
    """``{"commit", "dirty", "version", "source"}`` of the code this process imported.

    ``commit`` is ``None`` (and ``source`` ``"package"``) where the package does not sit in a git checkout whose
    top level holds it; ``dirty`` counts tracked files only (run outputs under the checkout are untracked).

    Examples:
        >>> v = code_version()
        >>> sorted(v)
        ['commit', 'dirty', 'source', 'version']
        >>> v["version"] == ssrs_torchrl.__version__
        True
    """
    package = Path(ssrs_torchrl.__file__).resolve().parent
    top = _git(package, "rev-parse", "--show-toplevel")
    if top and (Path(top) / "ssrs_torchrl").resolve() == package:
        commit = _git(package, "rev-parse", "HEAD")
        status = _git(package, "status", "--porcelain", "--untracked-files=no")
        if commit:
            return {"commit": commit, "dirty": bool(status), "version": ssrs_torchrl.__version__, "source": "git"}
    return {"commit": None, "dirty": False, "version": ssrs_torchrl.__version__, "source": "package"}


def code_label(code: dict | None) -> str:
    """A short name of a code version: ``abc1234``, ``abc1234+dirty``, ``0.1.0`` or ``unrecorded``.

    Examples:
        >>> code_label({"commit": "0123456789abcdef", "dirty": True, "version": "0.1.0"})
        '0123456+dirty'
        >>> code_label(None)
        'unrecorded'
    """
    if not code:
        return UNRECORDED
    if code.get("commit"):
        return code["commit"][:7] + ("+dirty" if code.get("dirty") else "")
    return str(code.get("version", UNRECORDED))


def run_code_label(sessions: list[dict] | None) -> str:
    """The code of a whole run, from its sessions (one entry per start or resume): one label, or every distinct
    label joined by ``→`` where a resume ran other code (such a run mixes versions).

    Examples:
        >>> run_code_label([{"commit": "a" * 40, "dirty": False}, {"commit": "a" * 40, "dirty": False}])
        'aaaaaaa'
        >>> run_code_label([{"commit": "a" * 40}, {"commit": "b" * 40}])
        'aaaaaaa→bbbbbbb'
    """
    labels = list(dict.fromkeys(code_label(s) for s in sessions or [None]))
    return "→".join(labels)
