"""Paper-style figures (Fig. 4/5 of Khan et al. 2020) from run logs, with matplotlib (Agg).

One figure per call, six axes: (a) link-origin trajectories in 3-D with the reference
path and the obstacle, and their top view (x–y); (b) end-effector x, y, z against time
with the reference; (c) joint angles with their limits; (d) tracking error components
and norm; (e) minimum link–obstacle distance with ``d_min``. With several runs,
(d) and (e) overlay all of them (as the paper compares two Lambda values); the other
panels show the first run. matplotlib is imported inside the functions and only bare
``Figure`` objects (Agg canvas, no pyplot) are used: nothing opens a display.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from baornn_cli.report import RunLogLike, list_width
from baornn_cli.runparams import joint_limits, run_params

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from baornn_cli.runlog_frames import RunFrames

PANEL_TITLES = (
    "(a) link trajectories, 3-D",
    "(a) top view (x–y)",
    "(b) end-effector position",
    "(c) joint angles",
    "(d) tracking error",
    "(e) minimum link–obstacle distance",
)
"""Axes titles of the figure, in axes order (tests and users can find panels by them)."""

FIGSIZE_IN = (18.0, 10.0)
DPI = 100
_RUN_COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown")


_MAX_BINS = 2500  # time-series longer than 2 points per bin are min/max-decimated


def envelope(t: np.ndarray, y: np.ndarray, bins: int = _MAX_BINS) -> tuple[np.ndarray, np.ndarray]:
    """Return (t, y) reduced to each bin's minimum and maximum, in time order.

    Keeps every extreme (a one-step collision still shows) while drawing at most
    ``2 * bins`` points per curve; shorter series are returned as they are.

    Args:
        t: Times [s], shape (N,).
        y: Values, shape (N,).
        bins: Number of time bins.
    """
    n = t.size
    if n <= 2 * bins:
        return t, y
    edges = np.linspace(0, n, bins + 1).astype(int)
    bounds = list(pairwise(edges.tolist()))
    i_lo = np.array([a + int(np.argmin(y[a:b])) for a, b in bounds])
    i_hi = np.array([a + int(np.argmax(y[a:b])) for a, b in bounds])
    first = (i_lo <= i_hi)[:, None]
    idx = np.where(first, np.column_stack([i_lo, i_hi]), np.column_stack([i_hi, i_lo]))
    idx = idx.ravel()
    return t[idx], y[idx]


def _line(ax: Any, t: np.ndarray, y: np.ndarray, *args: Any, **kw: Any) -> None:
    """Plot one time series through :func:`envelope`."""
    te, ye = envelope(t, y)
    ax.plot(te, ye, *args, **kw)


def _arr(log: RunLogLike, col: str) -> np.ndarray:
    """Return a step column as a float array: (N,) scalars or (N, k) lists."""
    s = log.steps[col]
    if s.dtype.is_numeric():
        return s.to_numpy().astype(float)
    if len(s) == 0:
        return np.zeros((0, 3))
    width = list_width(s)
    return s.list.to_array(width).to_numpy().astype(float).reshape(len(s), width)


_LABEL_PARTS: tuple[tuple[str, str, float, str], ...] = (
    # (param, prefix, scale, suffix)
    ("trajectory", "", 1.0, ""),
    ("controller", "", 1.0, ""),
    ("Lambda", "Λ=", 1.0, ""),
    ("d_min", "d_min=", 1e3, " mm"),
    ("c1", "c1=", 1.0, ""),
    ("c2", "c2=", 1.0, ""),
    ("Ts", "Ts=", 1e3, " ms"),
    ("seed", "seed ", 1.0, ""),
)


def run_label(log: RunLogLike, keys: Sequence[str] | None = None) -> str:
    """Return a run's parameters as text, e.g. ``circle, baornn, Λ=0.005, d_min=20 mm, ...``.

    Args:
        log: The run.
        keys: Parameters to show (names of ``report.PARAM_COLUMNS``); None shows all.

    """
    p = run_params(log.meta)
    parts = []
    for key, prefix, scale, suffix in _LABEL_PARTS:
        v = p[key]
        if v is None or (keys is not None and key not in keys):
            continue
        parts.append(
            f"{prefix}{v * scale:g}{suffix}" if isinstance(v, float) else f"{prefix}{v}{suffix}"
        )
    if log.status != "complete":
        parts.append(f"[{log.status}]")
    return ", ".join(parts)


def overlay_labels(logs: Sequence[RunLogLike], names: Sequence[str]) -> tuple[list[str], str]:
    """Return (one legend label per run naming only what differs, the shared parameters)."""
    params = [run_params(g.meta) for g in logs]
    differ = [k for k, *_ in _LABEL_PARTS if len({repr(p[k]) for p in params}) > 1]
    same = [k for k, *_ in _LABEL_PARTS if k not in differ]
    labels = [
        f"{n}: {run_label(g, differ)}" if differ else n for n, g in zip(names, logs, strict=True)
    ]
    return labels, run_label(logs[0], same)


def _panel_a(ax3: Any, ax2: Any, log: RunLogLike, frames: RunFrames | None) -> None:
    """Draw the 3-D view and the top view of link paths, reference, EE path, obstacle."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    x_ref, x_ee = _arr(log, "x_ref"), _arr(log, "x_ee")
    stride = max(1, len(x_ee) // 5000)  # spatial paths: every stride-th point is plenty
    x_ref, x_ee = x_ref[::stride], x_ee[::stride]
    pts = [x_ref, x_ee]
    if frames is not None and frames.obstacle_triangles.size:
        tri = frames.obstacle_triangles
        ax3.add_collection3d(Poly3DCollection(tri, facecolor="0.45", edgecolor="none", alpha=0.6))
        from matplotlib.collections import PolyCollection

        ax2.add_collection(
            PolyCollection(list(tri[:, :, :2]), facecolor="0.6", edgecolor="none", alpha=0.15)
        )
        ax2.plot([], [], color="0.6", lw=6, alpha=0.5, label="obstacle")
        pts.append(tri.reshape(-1, 3))
    if frames is not None and frames.positions.shape[0]:
        P = frames.positions
        moving = [j for j in range(P.shape[1]) if np.nanmax(np.nanstd(P[:, j], axis=0)) > 1e-4]
        cmap = __import__("matplotlib").colormaps["viridis"]
        for n, j in enumerate(moving):
            c = cmap(n / max(1, len(moving) - 1))
            ax3.plot(*P[:, j].T, color=c, lw=0.8, alpha=0.8)
            ax2.plot(
                P[:, j, 0], P[:, j, 1], color=c, lw=0.8, alpha=0.8, label=frames.frame_names[j]
            )
        for k, style in ((0, ":"), (-1, "-")):
            ax3.plot(
                *P[k].T,
                style,
                color="k",
                lw=2,
                marker="o",
                ms=3,
                label="arm at start" if k == 0 else "arm at end",
            )
        pts.append(P.reshape(-1, 3))
    else:
        ax3.text2D(
            0.02,
            0.02,
            "no /tf in the log: end-effector path only",
            transform=ax3.transAxes,
            fontsize=8,
        )
    ax3.plot(*x_ee.T, color="tab:red", lw=1.2, label="end effector")
    ax3.plot(*x_ref.T, "--", color="k", lw=1.2, label="reference")
    ax2.plot(x_ee[:, 0], x_ee[:, 1], color="tab:red", lw=1.2, label="end effector")
    ax2.plot(x_ref[:, 0], x_ref[:, 1], "--", color="k", lw=1.2, label="reference")
    allp = np.concatenate([p for p in pts if p.size]).reshape(-1, 3)
    allp = allp[np.isfinite(allp).all(axis=1)]
    if allp.size:
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        mid, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 0.05) * 1.05
        ax3.set(
            xlim=(mid[0] - half, mid[0] + half),
            ylim=(mid[1] - half, mid[1] + half),
            zlim=(mid[2] - half, mid[2] + half),
        )
        ax3.set_box_aspect((1, 1, 1))
        ax2.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half))
    ax2.set_aspect("equal", adjustable="box")
    ax3.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title=PANEL_TITLES[0])
    ax2.set(xlabel="x [m]", ylabel="y [m]", title=PANEL_TITLES[1])
    ax3.legend(fontsize=7, loc="upper left")
    ax2.legend(fontsize=7, loc="best", ncol=2, title="link origins", title_fontsize=7)
    ax2.grid(alpha=0.3)


def _panel_b(ax: Any, log: RunLogLike) -> None:
    """Draw end-effector x, y, z and the reference against time."""
    t, x_ee, x_ref = _arr(log, "t"), _arr(log, "x_ee"), _arr(log, "x_ref")
    for i, (axis, c) in enumerate(zip("xyz", ("tab:blue", "tab:orange", "tab:green"), strict=True)):
        _line(ax, t, x_ee[:, i], color=c, lw=1.2, label=f"{axis}")
        _line(ax, t, x_ref[:, i], "--", color="k", lw=0.8, label="reference" if i == 2 else None)
    ax.set(xlabel="t [s]", ylabel="position [m]", title=PANEL_TITLES[2])
    ax.legend(fontsize=8, ncol=4, loc="best")
    ax.grid(alpha=0.3)


def _panel_c(ax: Any, log: RunLogLike) -> None:
    """Draw joint angles against time with dashed joint limits (if recorded)."""
    t, q = _arr(log, "t"), _arr(log, "q")
    names = list(log.meta.get("joint_names") or [f"q{j + 1}" for j in range(q.shape[1])])
    limits = joint_limits(log.meta)
    cmap = __import__("matplotlib").colormaps["tab10"]
    for j in range(q.shape[1]):
        _line(
            ax,
            t,
            q[:, j],
            color=cmap(j % 10),
            lw=1.0,
            label=names[j] if j < len(names) else f"q{j + 1}",
        )
        if limits is not None and j < limits[0].size:
            for lim in (limits[0][j], limits[1][j]):
                if np.isfinite(lim):
                    ax.axhline(lim, color=cmap(j % 10), ls="--", lw=0.7, alpha=0.7)
    title = PANEL_TITLES[3] + ("" if limits is not None else " (limits not in the log)")
    ax.set(xlabel="t [s]", ylabel="joint angle [rad]", title=title)
    if limits is not None:
        ax.plot([], [], "--", color="0.4", lw=0.7, label="limits")
    ax.legend(fontsize=7, ncol=2, loc="best")
    ax.grid(alpha=0.3)


def _panel_d(ax: Any, logs: Sequence[RunLogLike], labels: Sequence[str]) -> None:
    """Draw error components (single run) and the error norm of every run, in mm."""
    for k, (log, label) in enumerate(zip(logs, labels, strict=True)):
        t = _arr(log, "t")
        e = (_arr(log, "x_ref") - _arr(log, "x_ee")) * 1e3
        if len(logs) == 1:
            for i, (axis, c) in enumerate(
                zip("xyz", ("tab:blue", "tab:orange", "tab:green"), strict=True)
            ):
                _line(ax, t, e[:, i], color=c, lw=0.8, alpha=0.8, label=f"e_{axis}")
            _line(ax, t, _arr(log, "error") * 1e3, color="k", lw=1.2, label="‖e‖")
        else:
            _line(
                ax,
                t,
                _arr(log, "error") * 1e3,
                color=_RUN_COLORS[k % 6],
                lw=1.0,
                label=f"‖e‖ {label}",
            )
    ax.set_yscale("symlog", linthresh=1.0)
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set(xlabel="t [s]", ylabel="error [mm] (symlog, linear below 1 mm)", title=PANEL_TITLES[4])
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)


def _panel_e(ax: Any, logs: Sequence[RunLogLike], labels: Sequence[str]) -> None:
    """Draw the minimum link–obstacle distance of every run with its d_min and contact."""
    dmins: dict[float, int] = {}
    for k, (log, label) in enumerate(zip(logs, labels, strict=True)):
        t, d = _arr(log, "t"), _arr(log, "min_distance")
        c = _RUN_COLORS[k % 6]
        _line(
            ax,
            t,
            d,
            color=c if len(logs) > 1 else "tab:blue",
            lw=1.0,
            label=label if len(logs) > 1 else "min distance",
        )
        hit = d <= 0
        if hit.any():
            ax.fill_between(
                t, 0, 1, where=hit, transform=ax.get_xaxis_transform(), color=c, alpha=0.12, lw=0
            )
            ax.plot(
                t[hit],
                d[hit],
                "x",
                color="crimson",
                ms=4,
                label="collision (d ≤ 0)" if k == 0 else None,
            )
        dmin = run_params(log.meta)["d_min"]
        if dmin is not None:
            dmins.setdefault(dmin, k)
    for dmin, k in dmins.items():
        ax.axhline(
            dmin,
            color=_RUN_COLORS[k % 6] if len(dmins) > 1 else "tab:red",
            ls="--",
            lw=1.0,
            label=f"d_min = {dmin * 1e3:g} mm",
        )
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set(xlabel="t [s]", ylabel="min distance [m]", title=PANEL_TITLES[5])
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)


def figure_runs(
    logs: Sequence[RunLogLike], labels: Sequence[str], frames: RunFrames | None = None
) -> Figure:
    """Return the Fig. 4/5 figure for ``logs[0]``, overlaying every run in (d) and (e).

    Args:
        logs: Decoded run logs (at least one).
        labels: Legend label of each run.
        frames: Link frames and obstacle of ``logs[0]`` (None: panel (a) shows the
            end-effector path only).

    """
    # A bare Figure (no pyplot) renders with Agg and never touches the global backend.
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGSIZE_IN, dpi=DPI, layout="constrained")
    ax3 = fig.add_subplot(2, 3, 1, projection="3d")
    axes = [ax3] + [fig.add_subplot(2, 3, i) for i in range(2, 7)]
    _panel_a(ax3, axes[1], logs[0], frames)
    _panel_b(axes[2], logs[0])
    _panel_c(axes[3], logs[0])
    _panel_d(axes[4], logs, labels)
    _panel_e(axes[5], logs, labels)
    title = run_label(logs[0])
    if len(logs) > 1:
        shared = overlay_labels(logs, labels)[1]
        title = f"{shared} — (d), (e): {len(logs)} runs overlaid; (a)–(c): {labels[0]}"
    fig.suptitle(title, fontsize=12)
    return fig


def plot_runs(paths: Sequence[Path], out: Path | None = None) -> Path:
    """Read run logs and write their figure as PNG (the body of ``baornn plot``).

    Args:
        paths: One or more MCAP run logs; the first one fills panels (a)–(c).
        out: Output PNG; None writes ``<first run>.png`` next to the first log.

    Returns:
        The path written.

    Raises:
        RunLogError: A file is not an MCAP run log.

    """
    from baornn_cli.runlog import read_run
    from baornn_cli.runlog_frames import read_frames

    paths = [Path(p) for p in paths]
    logs = [read_run(p) for p in paths]
    t0 = logs[0].meta.get("t0_ns")
    frames = read_frames(paths[0], int(t0) if t0 is not None else None)
    labels, _ = overlay_labels(logs, [p.stem for p in paths])
    fig = figure_runs(logs, labels, frames)
    out = Path(out) if out is not None else paths[0].with_suffix(".png")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=DPI)
    return out
