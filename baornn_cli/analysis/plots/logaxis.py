"""Panel (d)'s log error axis with a floor, shared by the per-task error panels.

Errors run from hundreds of mm (the approach) to tenths of a mm (settled): a log axis keeps
both readable, and a floor keeps the settled band from sinking into decades of noise.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from baornn_cli.analysis.plots.style import FigStyle

__all__ = ["ERROR_FLOOR_MM", "_log_error_axis", "error_ylim"]

ERROR_FLOOR_MM = 0.01
"""Lowest error shown in panel (d) [mm]: smaller errors are drawn on the floor, labelled "≤"."""


def error_ylim(values: np.ndarray) -> tuple[float, float]:
    """Return panel (d)'s y range [mm]: whole decades around ``values``, floor included.

    The bottom is the decade below the smallest error, but not below :data:`ERROR_FLOOR_MM`;
    the top 1.5 times the largest (at least a decade above the bottom).
    """
    v = values[np.isfinite(values)]
    pos = v[v > 0]
    if pos.size == 0:
        return ERROR_FLOOR_MM, 1.0
    lo = max(ERROR_FLOOR_MM, 10.0 ** math.floor(math.log10(float(pos.min()))))
    return lo, max(1.5 * float(pos.max()), 10 * lo)


def _log_error_axis(ax: Any, values: np.ndarray, st: FigStyle) -> None:
    """Log y axis over :func:`error_ylim` with decade ticks; "≤" on the floor if clipped."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    lo, hi = error_ylim(values)
    ax.set_yscale("log")
    ax.set_ylim(lo, hi)
    clipped = bool((values[np.isfinite(values)] < lo).any())
    decades = math.ceil(math.log10(hi / lo))
    step = max(1, -(-decades // (3 if st.compact else 6)))
    ax.yaxis.set_major_locator(LogLocator(base=10.0**step))
    ax.yaxis.set_minor_locator(LogLocator(subs=(1.0,)) if step > 1 else LogLocator(subs="auto"))
    ax.yaxis.set_minor_formatter(NullFormatter())

    def label(v: float, _pos: Any) -> str:
        text = f"{v:g}" if 1e-3 <= v < 1e4 else f"$10^{{{round(math.log10(v))}}}$"
        return ("≤" + text) if clipped and math.isclose(v, lo) else text

    ax.yaxis.set_major_formatter(FuncFormatter(label))
