"""Panels (b)–(e) against time: end effector, joints, error, distances."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import takewhile
from typing import Any

import numpy as np

from baornn_cli.analysis.arm_metrics import task_count
from baornn_cli.analysis.plots.logaxis import ERROR_FLOOR_MM, _log_error_axis
from baornn_cli.analysis.plots.obstacles import obstacle_names
from baornn_cli.analysis.plots.series import (
    _arr,
    _line,
    _time_axis,
)
from baornn_cli.analysis.plots.style import (
    _COLLISION_COLOR,
    _DMIN_COLOR,
    _DMIN_DASHES,
    _LIMIT_COLOR,
    _MM,
    _RUN_COLORS,
    _XYZ_COLORS,
    LENGTH_UNIT,
    PANEL_TITLES,
    FigStyle,
    Legend,
    _shades,
    _ticks,
    _title,
)
from baornn_cli.analysis.plots.tasks import arm_line
from baornn_cli.analysis.steps import RunLogLike, list_width
from baornn_cli.runlog.runparams import joint_limits, run_params


def _panel_b(ax: Any, log: RunLogLike, st: FigStyle) -> Legend:
    """Draw end-effector x, y, z and the reference against time.

    Returns one legend entry for the three components (compact figures).
    """
    from matplotlib.lines import Line2D

    t, x_ee, x_ref = _arr(log, "t"), _arr(log, "x_ee") * _MM, _arr(log, "x_ref") * _MM
    for i, (axis, c) in enumerate(zip("xyz", _XYZ_COLORS, strict=True)):
        _line(ax, t, x_ref[:, i], "--", color="k", lw=0.8 * st.lw, zorder=3)
        _line(ax, t, x_ee[:, i], color=c, label=axis)
    ax.set(ylabel=f"position [{LENGTH_UNIT}]", title=_title(st, 2))
    _ticks(ax, st, "y")
    _time_axis(ax, t, st)
    return [tuple(Line2D([], [], color=c, lw=1.5 * st.lw) for c in _XYZ_COLORS)], ["x, y, z"]


def joint_types(meta: Mapping[str, Any], m: int) -> list[str] | None:
    """Return the ``m`` joint types recorded in run metadata, or None.

    Types are ``revolute``, ``continuous`` or ``prismatic`` (metadata ``joint_types``);
    None if the log does not record them (logs of older versions).
    """
    types = meta.get("joint_types")
    if isinstance(types, list) and len(types) == m and all(isinstance(x, str) for x in types):
        return [str(x) for x in types]
    return None


def _joint_names(meta: Mapping[str, Any], m: int) -> tuple[list[str], str | None]:
    """Return (legend names, legend title): ``joint_1..7`` -> (``1..7``, ``joint``).

    A common prefix or suffix that ends (starts) at a separator is moved to the title:
    ``shoulder_pan_joint, ..., wrist_3_joint`` -> (``shoulder_pan, ..., wrist_3``, ``joint``).
    """
    names = list(meta.get("joint_names") or [])
    names = [str(n) for n in names[:m]] + [f"q{j + 1}" for j in range(len(names), m)]

    def common(words: list[str]) -> str:
        same = takewhile(lambda chars: len(set(chars)) == 1, zip(*words, strict=False))
        part = "".join(chars[0] for chars in same)
        ok = m > 1 and len(part) > 1 and not part[-1].isalnum()
        return part if ok and all(len(n) > len(part) for n in words) else ""

    if prefix := common(names):
        return [n[len(prefix) :] for n in names], prefix[:-1]
    if suffix := common([n[::-1] for n in names])[::-1]:
        return [n[: -len(suffix)] for n in names], suffix[1:]
    return names, None


NEAR_LIMIT = 0.5
"""Panel (c) shows a joint limit when it lies within this fraction of the joints' range of
the data (at least 1 rad or 100 mm): far limits would squash the traces (a UR5's ±2π)."""


def joint_ylim(values: np.ndarray, limits: Sequence[float], unit: float) -> tuple[float, float]:
    """Return panel (c)'s y range: the data's range and the limits near it, 5 % margins.

    Args:
        values: The joint positions drawn on the axis (any shape).
        limits: The finite joint limits of the joints on the axis.
        unit: The least "near" distance (1 rad, or 100 mm for prismatic joints).
    """
    v = values[np.isfinite(values)]
    if v.size == 0:
        return -1.0, 1.0
    lo, hi = float(v.min()), float(v.max())
    near = max(NEAR_LIMIT * (hi - lo), unit)
    shown = [lim for lim in limits if lo - near <= lim <= hi + near]
    lo, hi = min([lo, *shown]), max([hi, *shown])
    pad = 0.05 * max(hi - lo, 1e-3 * unit)
    return lo - pad, hi + pad


def _panel_c(
    ax: Any, log: RunLogLike, st: FigStyle
) -> tuple[list[Any], str | None, Legend, list[str]]:
    """Draw joint positions against time with their limits (if recorded).

    Revolute and continuous joints are in rad; prismatic joints in mm, on a second y axis
    (on the only one if every joint is prismatic). Returns (the axes drawn in, the joint
    legend's title, one legend entry for all joints: compact figures label them by their
    shades, base to tip, instead of one entry each; the joints' labels in joint order).
    """
    from matplotlib.lines import Line2D

    t, q = _arr(log, "t"), _arr(log, "q")
    m = q.shape[1] if q.ndim == 2 else 0
    names, legend_title = _joint_names(log.meta, m)
    types = joint_types(log.meta, m)
    prism = [tp == "prismatic" for tp in types] if types is not None else [False] * m
    limits = joint_limits(log.meta)
    shades = _shades(m)
    rot_ax = ax if not all(prism) or m == 0 else None
    lin_ax = (ax.twinx() if rot_ax is not None else ax) if any(prism) else None
    both = rot_ax is not None and lin_ax is not None
    labels: list[str] = []
    for j in range(m):
        target, scale = (lin_ax, _MM) if prism[j] else (rot_ax, 1.0)
        label = names[j] + (f" [{LENGTH_UNIT}]" if both and prism[j] else "")
        labels.append(label)
        label = "_" + label if st.compact else label
        _line(target, t, q[:, j] * scale, color=shades[j], ls="-." if both and prism[j] else "-",
              label=label)  # fmt: skip
    extra: list[tuple[Any, str]] = []
    for target, scale, ls, is_prism in ((rot_ax, 1.0, "--", False), (lin_ax, _MM, ":", True)):
        if target is None or limits is None:
            continue
        values = {
            round(float(lim) * scale, 9)
            for j in range(min(m, limits[0].size))
            if prism[j] == is_prism
            for lim in (limits[0][j], limits[1][j])
            if np.isfinite(lim)
        }
        drawn = q[:, [j for j in range(m) if prism[j] == is_prism]] * scale
        lo, hi = joint_ylim(drawn, sorted(values), 100.0 if is_prism else 1.0)
        target.set_ylim(lo, hi)
        inside = [v for v in sorted(values) if lo <= v <= hi]
        for v in inside:
            target.axhline(v, color=_LIMIT_COLOR, ls=ls if both else "--", lw=0.8 * st.lw)
        if values:
            unit = f" [{LENGTH_UNIT}]" if is_prism else " [rad]"
            text = "limits" + unit if both else "joint limits"
            if len(inside) < len(values):
                text += " (far ones off the axis)" if inside else " (off the axis)"
            extra.append((Line2D([], [], color=_LIMIT_COLOR, ls=ls if both else "--"), text))
    for h, text in extra:
        ax.plot([], [], color=h.get_color(), ls=h.get_linestyle(), lw=0.8 * st.lw, label=text)
    if types is None:
        ax.set_ylabel("joint position [rad or m]")  # older logs: types unknown
    elif rot_ax is not None:
        rot_ax.set_ylabel("revolute [rad]" if both else "joint angle [rad]")
    if lin_ax is not None:
        text = ("prismatic" if both else "joint position") + f" [{LENGTH_UNIT}]"
        lin_ax.set_ylabel(text, rotation=270 if both else 90, va="bottom" if both else "center")
    full = PANEL_TITLES[3] if not any(prism) else "(c) joint positions"
    note = "" if limits is not None else " (limits not in the log)"
    ax.set_title(_title(st, 3, full) + note)
    axes = [a for a in (ax, lin_ax) if a is not None]
    for a in axes:
        _ticks(a, st, "y")
    _time_axis(ax, t, st)
    if lin_ax is not None and lin_ax is not ax:
        lin_ax.grid(False)
    group: Legend = ([], [])
    if m:
        ends = sorted({0, m // 2, m - 1})
        group = (
            [tuple(Line2D([], [], color=shades[j], lw=1.5 * st.lw) for j in ends)],
            ["joints, base→tip" if m > 1 else names[0]],
        )
    return list(dict.fromkeys(axes)), legend_title, group, labels


def _panel_d(ax: Any, logs: Sequence[RunLogLike], st: FigStyle) -> None:
    """Draw error components (single run) or the error norm of every run, in mm.

    A log axis down to the settled errors (at least :data:`ERROR_FLOOR_MM`), so that the
    approach (hundreds of mm) and settled errors a few tenths of a millimetre apart are both
    readable; a single run's components are drawn as magnitudes.
    """
    drawn: list[np.ndarray] = []

    def draw(t: np.ndarray, e: np.ndarray, **kw: Any) -> None:
        drawn.append(e)
        _line(ax, t, np.maximum(e, ERROR_FLOOR_MM), **kw)

    for k, log in enumerate(logs):
        t = _arr(log, "t")
        if len(logs) == 1 and task_count(log) > 1:  # several tasks: their sum (per task: below)
            draw(t, _arr(log, "error") * _MM, color="k", label=r"$\sum_j \|e_j\|$")
        elif len(logs) == 1 and st.compact:
            draw(t, _arr(log, "error") * _MM, color="k")  # the norm only: no legend
        elif len(logs) == 1:
            e = np.abs(_arr(log, "x_ref") - _arr(log, "x_ee")) * _MM
            for i, (axis, c) in enumerate(zip("xyz", _XYZ_COLORS, strict=True)):
                draw(t, e[:, i], color=c, lw=0.7 * st.lw, alpha=0.85, label=f"$|e_{axis}|$")
            draw(t, _arr(log, "error") * _MM, color="k", label=r"$\|e\|$")
        else:
            draw(t, _arr(log, "error") * _MM, color=_RUN_COLORS[k % len(_RUN_COLORS)])
    _log_error_axis(ax, np.concatenate([e.ravel() for e in drawn]), st)
    ylabel = f"error [{LENGTH_UNIT}]"
    ax.set(ylabel=ylabel if st.compact else ylabel + ", log", title=_title(st, 4))
    _time_axis(ax, _arr(logs[0], "t"), st)


_OBSTACLE_COLORS = ("tab:cyan", "tab:olive", "tab:brown", "tab:pink", "navy", "tab:gray")


def _obstacle_lines(ax: Any, log: RunLogLike, t: np.ndarray, st: FigStyle) -> None:
    """Draw each obstacle's distance (``obstacle_distances``) when there are several."""
    if "obstacle_distances" not in log.steps.columns:
        return
    if list_width(log.steps["obstacle_distances"]) < 2:  # one obstacle: it is the min distance
        return
    od = _arr(log, "obstacle_distances") * _MM
    names = obstacle_names(log.meta) or []
    for o in range(od.shape[1]):
        name = names[o] if o < len(names) else str(o)
        color = _OBSTACLE_COLORS[o % len(_OBSTACLE_COLORS)]
        label = None if st.compact else f"to {name}"
        _line(ax, t, od[:, o], ls=":", color=color, lw=0.8 * st.lw, label=label)


def _panel_e(ax: Any, logs: Sequence[RunLogLike], st: FigStyle) -> None:
    """Draw the minimum link–obstacle distance of every run with its d_min and contact.

    A single run with several obstacles also shows each obstacle's distance (dotted); a run
    of several robots its arm–arm minimum (dashed).
    """
    dmins: list[float] = []
    finite = collided = False
    for k, log in enumerate(logs):
        t, d = _arr(log, "t"), _arr(log, "min_distance") * _MM
        c = _RUN_COLORS[k % len(_RUN_COLORS)]
        finite = finite or bool(np.isfinite(d).any())
        shown = len(logs) == 1 and not st.compact and bool(np.isfinite(d).any())
        _line(ax, t, d, color=c, label="min distance" if shown else None)
        if len(logs) == 1:
            _obstacle_lines(ax, log, t, st)
        arm_line(ax, log, st, None if len(logs) == 1 else c)
        hit = d <= 0
        if hit.any():
            ax.fill_between(
                t, 0, 1, where=hit, transform=ax.get_xaxis_transform(), color=c, alpha=0.12, lw=0
            )
            ax.plot(
                t[hit],
                d[hit],
                "x",
                color=_COLLISION_COLOR,
                ms=2.5 * st.lw,
                mew=0.8 * st.lw,
                label=None if collided else "collision (d ≤ 0)",
            )
            collided = True
        dmin = run_params(log.meta)["d_min"]
        if dmin is not None and dmin not in dmins:
            dmins.append(dmin)
    for n, dmin in enumerate(dmins):
        ax.axhline(
            dmin * _MM,
            color=_DMIN_COLOR,
            ls=_DMIN_DASHES[n % len(_DMIN_DASHES)],
            lw=0.9 * st.lw,
            label=rf"$d_\mathrm{{min}}$ = {dmin * _MM:g} {LENGTH_UNIT}",
        )
    ax.axhline(0.0, color="0.3", lw=0.5 * st.lw)
    if not finite:
        text = "no obstacle\nin the scene" if st.compact else "no obstacle in the scene"
        ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center")
    ax.set(ylabel=f"distance [{LENGTH_UNIT}]", title=_title(st, 5))
    _ticks(ax, st, "y")
    _time_axis(ax, _arr(logs[0], "t"), st)
