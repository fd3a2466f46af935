"""Panel (f): each joint's speed as a fraction of its URDF velocity limit, limits dashed.

The speed is ``|q_k - q_{k-1}| / Ts`` from the logged ``q`` (the start pose before step 0),
the same 1-step difference the report's ``qdot_max_ratio`` uses
(:mod:`baornn_cli.analysis.motion`). BAORNN's step changes direction and size every
millisecond (and is 0 when rejected), so each joint is drawn as its peak over short bins
(:data:`BINS` over the run): the upper envelope, one readable line per joint, which keeps
every peak the report counts. The dashed line at 1 is every joint's limit; a
run with ``velocity_scale`` below 1 also shows that fraction (dotted). Joints the URDF
leaves unlimited are left out (the title names them); logs without the limits are drawn in
rad/s.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from baornn_cli.analysis.motion import velocity_limits
from baornn_cli.analysis.plots.series import _arr, _time_axis
from baornn_cli.analysis.plots.style import (
    _LIMIT_COLOR,
    PANEL_TITLES,
    SHORT_TITLES,
    FigStyle,
    _shades,
    _ticks,
)
from baornn_cli.analysis.steps import RunLogLike, step_period
from baornn_cli.runlog.runparams import run_config

__all__ = ["BINS", "TITLE", "TITLE_RAD_S", "joint_speeds", "panel_f", "peak_envelope"]

BINS = 500
"""Time bins of the peak envelope (each a maximum over ``N / BINS`` steps)."""
TITLE = PANEL_TITLES[6]
"""Title of panel (f) (full size); compact figures: ``SHORT_TITLES[6]``."""
TITLE_RAD_S = "(f) joint speed [rad/s] (limits not in the log)"
"""Title when the log records no velocity limits (logs of older versions)."""


def joint_speeds(log: RunLogLike) -> tuple[np.ndarray, np.ndarray]:
    """``(t, speed)``: each step's ``|q_k - q_{k-1}| / Ts``, shapes (N,) and (N, m)."""
    t, q = _arr(log, "t"), _arr(log, "q")
    if q.ndim != 2 or len(q) == 0:
        return t, np.zeros((len(t), 0))
    q0 = log.meta.get("q0")
    start = np.asarray(q0, dtype=float) if q0 is not None and len(q0) == q.shape[1] else q[0]
    speed = np.abs(np.diff(np.vstack([start, q]), axis=0)) / step_period(log)
    return t, speed


def peak_envelope(t: np.ndarray, y: np.ndarray, bins: int = BINS) -> tuple[np.ndarray, np.ndarray]:
    """Each bin's maximum of ``y`` (N, m) at the bin's first time: shapes (B,), (B, m)."""
    if len(t) <= bins:
        return t, y
    starts = np.linspace(0, len(t), bins, endpoint=False).astype(int)
    return t[starts], np.maximum.reduceat(y, starts, axis=0)


def panel_f(ax: Any, log: RunLogLike, st: FigStyle, names: list[str]) -> None:
    """Draw panel (f) for ``log`` on ``ax``; ``names``: the joints' labels in (c).

    The joints take (c)'s colours and legend; only the limit lines are labelled here.
    """
    t_all, speed_all = joint_speeds(log)
    t, speed = peak_envelope(t_all, speed_all)
    m = speed.shape[1]
    limit = velocity_limits(log.meta)
    known = limit is not None and len(limit) == m and bool(np.isfinite(limit).any())
    shades = _shades(m)
    free: list[str] = []  # joints without a limit: no ratio to draw
    for j in range(m):
        label = names[j] if j < len(names) else str(j)
        if known and not math.isfinite(float(limit[j])):  # type: ignore[index]
            free.append(label)
            continue
        y = speed[:, j] / float(limit[j]) if known else speed[:, j]  # type: ignore[index]
        ax.plot(t, y, color=shades[j], lw=0.8 * st.lw, label="_" + label)  # colours as (c)
    if known:
        ax.axhline(1.0, color=_LIMIT_COLOR, ls="--", lw=0.9 * st.lw, label="velocity limit")
        scale = run_config(log.meta).get("velocity_scale")
        on = run_config(log.meta).get("velocity_limits", False)
        if on and isinstance(scale, float) and scale < 1.0:
            ax.axhline(scale, color=_LIMIT_COLOR, ls=":", lw=0.9 * st.lw, label=f"{scale:g}× limit")
        ax.set_ylabel("speed [× limit]" if st.compact else "peak |q̇| [× limit]")
        ax.set_ylim(bottom=0.0)
        title = SHORT_TITLES[6] if st.compact else TITLE
        if free and not st.compact:
            title += f" (no limit: {', '.join(free)})"
    else:
        ax.set_ylabel("speed [rad/s]")
        title = SHORT_TITLES[6] if st.compact else TITLE_RAD_S
    ax.set_title(title)
    _ticks(ax, st, "y", n=2 if st.compact else None)
    _time_axis(ax, t_all, st)
