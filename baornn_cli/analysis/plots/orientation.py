"""Panel (g): the orientation error against time, for runs with an orientation task.

Drawn only when a run logged ``orientation_error`` (a position-only figure keeps its six
panels); the figure then gains a third row, this panel across its width.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from baornn_cli.analysis.orientation_metrics import orientation_errors
from baornn_cli.analysis.plots.series import _arr, _line, _time_axis
from baornn_cli.analysis.plots.style import _RUN_COLORS, FigStyle, _ticks
from baornn_cli.analysis.steps import RunLogLike

__all__ = ["ORIENTATION_TITLE", "SHORT_ORIENTATION_TITLE", "has_orientation", "panel_g"]

ORIENTATION_TITLE = "(g) orientation error"
"""Axes title of the panel (compact figures: :data:`SHORT_ORIENTATION_TITLE`)."""
SHORT_ORIENTATION_TITLE = "(g) orientation"
FLOOR_DEG = 0.01
"""The log axis' floor [°]: smaller errors are drawn on it."""


def has_orientation(logs: Sequence[RunLogLike]) -> bool:
    """Whether any of the runs tracked an orientation (logged ``orientation_error``)."""
    return any(orientation_errors(log) is not None for log in logs)


def panel_g(ax: Any, logs: Sequence[RunLogLike], st: FigStyle) -> None:
    """Draw each run's orientation error [degrees] on a log axis with a floor at 0.01°.

    As panel (d): a settled error of tenths of a degree stays readable beside the 180° of a
    start, and smaller errors are drawn on the floor (its tick reads "≤0.01").
    """
    for k, log in enumerate(logs):
        o = orientation_errors(log)
        if o is None:
            continue
        color = "k" if len(logs) == 1 else _RUN_COLORS[k % len(_RUN_COLORS)]
        _line(ax, _arr(log, "t"), np.maximum(np.degrees(o), FLOOR_DEG), color=color)
    ax.set_yscale("log")
    ax.set_ylim(FLOOR_DEG, 180.0 * 1.5)
    ticks = [FLOOR_DEG, 1.0, 100.0] if st.compact else [FLOOR_DEG, 0.1, 1.0, 10.0, 100.0]
    ax.set_yticks(ticks)
    ax.set_yticklabels(["≤0.01", *(f"{v:g}" for v in ticks[1:])])
    ax.minorticks_off()
    ax.axhline(1.0, color="0.5", lw=0.5 * st.lw, ls=":")
    title = SHORT_ORIENTATION_TITLE if st.compact else ORIENTATION_TITLE
    ax.set(ylabel="angle [°]" if st.compact else "angle [°], log", title=title)
    _ticks(ax, st, "x")
    _time_axis(ax, _arr(logs[0], "t"), st)
