"""How the analysis tables and figures look: markdown tables, number formatting, a headless pyplot. Every
report module (``results``, ``paired``, ``oracle``, ``confirm``) renders through here, so none imports another
for its formatting."""
from __future__ import annotations

import numpy as np


def table(header: list[str], rows: list[list[str]]) -> str:
    """A markdown table.

    Examples:
        >>> print(table(["a", "b"], [["1", "2"]]))
        | a | b |
        |---|---|
        | 1 | 2 |
    """
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def fmt(x: float) -> str:
    """Three significant digits below 10, one decimal below 1000, none above; ``–`` for a missing value.

    Examples:
        >>> fmt(0.12345), fmt(123.45), fmt(12345.6), fmt(float("nan"))
        ('0.123', '123.5', '12346', '–')
    """
    if x is None or not np.isfinite(x):
        return "–"
    return f"{x:.3g}" if abs(x) < 10 else f"{x:.1f}" if abs(x) < 1000 else f"{x:.0f}"


def mean_std(values) -> str:
    """``mean ± std`` over seeds (sample std, ddof = 1; ``–`` with one seed)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return "–"
    std = v.std(ddof=1) if v.size > 1 else None
    if std is not None and std <= 1e-9 * max(1.0, abs(v.mean())):  # equal scores: no rounding residue
        std = 0.0
    return f"{fmt(v.mean())} ± {fmt(std) if std is not None else '–'}"


def pyplot():
    """matplotlib's pyplot on the headless Agg backend (imported on first use: the tables need no matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
