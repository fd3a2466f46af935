"""Panels of runs of several robots or tasks: each task's error, and the arm–arm distance."""

from __future__ import annotations

from typing import Any

import numpy as np

from baornn_cli.analysis.plots.logaxis import ERROR_FLOOR_MM, _log_error_axis
from baornn_cli.analysis.plots.series import _arr, _line, _time_axis
from baornn_cli.analysis.plots.style import _MM, _XYZ_COLORS, LENGTH_UNIT, FigStyle
from baornn_cli.analysis.steps import RunLogLike

__all__ = ["arm_line", "panel_task"]

_ARM_COLOR = "tab:purple"


def panel_task(ax: Any, log: RunLogLike, j: int, st: FigStyle) -> None:
    """Task ``j``'s error against time: its components' magnitudes and its norm [mm].

    On panel (d)'s log axis with its floor, so settled errors a fraction of a mm apart read
    apart: the norm drawn at the floor below it, a component left out there.
    """
    n = _arr(log, "task_error").shape[1]
    e = np.abs(_arr(log, "task_x_ref") - _arr(log, "task_x_ee")).reshape(-1, n, 3)[:, j] * _MM
    norm = _arr(log, "task_error")[:, j] * _MM
    t = _arr(log, "t")
    if not st.compact:
        for i, (axis, c) in enumerate(zip("xyz", _XYZ_COLORS, strict=True)):
            # Below the floor a component is not drawn (gaps), not laid along it as a band.
            above = np.where(e[:, i] >= ERROR_FLOOR_MM, e[:, i], np.nan)
            _line(ax, t, above, color=c, lw=0.7 * st.lw, alpha=0.85, label=f"$|e_{axis}|$")
    _line(ax, t, np.maximum(norm, ERROR_FLOOR_MM), color="k", label=r"$\|e\|$")
    _log_error_axis(ax, np.concatenate([norm, e.ravel()] if not st.compact else [norm]), st)
    tasks = list(log.meta.get("tasks") or [])
    link = tasks[j]["ee_link"] if j < len(tasks) else f"task {j + 1}"
    ax.set(ylabel=f"error [{LENGTH_UNIT}]", title=f"task {j + 1} error: {link}")
    _time_axis(ax, t, st)


def arm_line(ax: Any, log: RunLogLike, st: FigStyle, color: str | None = None) -> None:
    """The arm–arm minimum distance of a run of several robots, dashed (nothing otherwise).

    ``color``: the run's colour when runs are overlaid (then unlabelled).
    """
    if "arm_distance" not in log.steps.columns:
        return
    d = _arr(log, "arm_distance")
    if not np.isfinite(d).any():
        return
    label = None if color is not None or st.compact else "arm–arm"
    _line(ax, _arr(log, "t"), d * _MM, color=color or _ARM_COLOR, ls="--", lw=st.lw, label=label)
