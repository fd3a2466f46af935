"""Panels (a) and (a′): link-origin paths in 3-D and from above, with the obstacles."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from baornn_cli.analysis.plots.obstacles import ObstacleShape
from baornn_cli.analysis.plots.series import _arr
from baornn_cli.analysis.plots.style import (
    _EE_COLOR,
    _MM,
    LENGTH_UNIT,
    FigStyle,
    Legend,
    _shades,
    _ticks,
    _title,
)
from baornn_cli.analysis.steps import RunLogLike

if TYPE_CHECKING:
    from baornn_cli.runlog.frames import RunFrames


_OBSTACLE_FACE = "0.45"
_OBSTACLE_START_ALPHA, _OBSTACLE_END_ALPHA = 0.2, 0.6


def _panel_a(
    ax3: Any,
    ax2: Any,
    log: RunLogLike,
    frames: RunFrames | None,
    st: FigStyle,
    obstacles: Sequence[ObstacleShape] | None = None,
) -> Legend:
    """Draw the 3-D view and the top view of link paths, reference, EE path, obstacles.

    ``obstacles`` (from the log's metadata, :mod:`.obstacles`): a moving obstacle is drawn
    faint at its start, solid at its end, with its origin's path; None falls back to the
    obstacle triangles of ``frames`` (logs that name no obstacles). Returns the entries of
    the figure legend (the two views share it).
    """
    from matplotlib.collections import PolyCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    lw = st.lw
    handles: list[Any] = []
    names: list[str] = []
    x_ref, x_ee = _arr(log, "x_ref") * _MM, _arr(log, "x_ee") * _MM
    stride = max(1, len(x_ee) // 5000)  # spatial paths: every stride-th point is plenty
    x_ref, x_ee = x_ref[::stride], x_ee[::stride]
    pts = [x_ref, x_ee]
    for ax, xy in ((ax3, slice(None)), (ax2, slice(0, 2))):
        ax.plot(*x_ref[:, xy].T, "--", color="k", lw=lw, zorder=4)
        ax.plot(*x_ee[:, xy].T, color=_EE_COLOR, lw=lw, zorder=3)
    handles += [Line2D([], [], ls="--", color="k", lw=lw), Line2D([], [], color=_EE_COLOR, lw=lw)]
    names += ["reference", "end effector"]
    if obstacles is None and frames is not None and frames.obstacle_triangles.size:
        obstacles = [ObstacleShape("obstacle", frames.obstacle_triangles, None, np.zeros((0, 3)))]

    def surface(tri: np.ndarray, alpha: float) -> None:
        ax3.add_collection3d(
            Poly3DCollection(tri, facecolor=_OBSTACLE_FACE, edgecolor="none", alpha=alpha)
        )
        ax2.add_collection(
            PolyCollection(list(tri[:, :, :2]), facecolor="0.6", edgecolor="none", alpha=alpha / 4)
        )
        pts.append(tri.reshape(-1, 3))

    kinds = set()
    for o in obstacles or ():
        if not o.start.size:
            continue
        if o.end is None:
            surface(o.start * _MM, _OBSTACLE_END_ALPHA)
            kinds.add("obstacle")
            continue
        surface(o.start * _MM, _OBSTACLE_START_ALPHA)
        surface(o.end * _MM, _OBSTACLE_END_ALPHA)
        path = o.path * _MM
        ax3.plot(*path.T, ":", color="0.3", lw=0.8 * lw)
        ax2.plot(path[:, 0], path[:, 1], ":", color="0.3", lw=0.8 * lw)
        kinds.add("moving")
    if "obstacle" in kinds:
        handles.append(Patch(facecolor="0.6", edgecolor="none", alpha=_OBSTACLE_END_ALPHA))
        names.append("obstacle")
    if "moving" in kinds:
        handles += [
            Patch(facecolor="0.6", edgecolor="none", alpha=_OBSTACLE_START_ALPHA),
            Patch(facecolor="0.6", edgecolor="none", alpha=_OBSTACLE_END_ALPHA),
            Line2D([], [], ls=":", color="0.3", lw=0.8 * lw),
        ]
        names += ["moving obstacle at start", "… at end", "… its path"]
    if frames is not None and frames.positions.shape[0]:
        arm = [j for j, n in enumerate(frames.frame_names) if not n.startswith("obstacle/")]
        P = frames.positions[:, arm] * _MM
        moving = [j for j in range(P.shape[1]) if np.nanmax(np.nanstd(P[:, j], axis=0)) > 0.1]
        shades = _shades(len(moving))
        for j, c in zip(moving, shades, strict=True):
            ax3.plot(*P[:, j].T, color=c, lw=0.7 * lw, alpha=0.9)
            ax2.plot(P[:, j, 0], P[:, j, 1], color=c, lw=0.7 * lw, alpha=0.9)
        if shades:
            ends = (shades[0], shades[len(shades) // 2], shades[-1])
            handles.append(tuple(Line2D([], [], color=c, lw=1.5 * lw) for c in ends))
            names.append("link origins, base→tip")
        for k, style in ((0, ":"), (-1, "-")):
            for ax, xy in ((ax3, slice(None)), (ax2, slice(0, 2))):
                ax.plot(*P[k][:, xy].T, style, color="k", lw=1.3 * lw, marker="o", ms=2 * lw)
            handles.append(Line2D([], [], ls=style, color="k", lw=1.3 * lw, marker="o", ms=2 * lw))
            names.append("arm at start" if k == 0 else "arm at end")
        pts.append(P.reshape(-1, 3))
    else:
        ax3.text2D(
            0.02,
            0.02,
            "no /tf in the log: end-effector path only",
            transform=ax3.transAxes,
            fontsize=st.small,
        )
    allp = np.concatenate([p for p in pts if p.size]).reshape(-1, 3)
    allp = allp[np.isfinite(allp).all(axis=1)]
    if allp.size:
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        mid, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 50.0) * 1.05
        ax3.set(
            xlim=(mid[0] - half, mid[0] + half),
            ylim=(mid[1] - half, mid[1] + half),
            zlim=(mid[2] - half, mid[2] + half),
        )
        lo2, hi2 = allp[:, :2].min(axis=0), allp[:, :2].max(axis=0)
        mid2, half2 = (lo2 + hi2) / 2, max(float((hi2 - lo2).max()) / 2, 50.0) * 1.05
        ax2.set(xlim=(mid2[0] - half2, mid2[0] + half2), ylim=(mid2[1] - half2, mid2[1] + half2))
    # constrained layout does not see where mplot3d puts its labels: keep them close at
    # print sizes (small fonts), give them room on screen
    tight = st.font < 10
    ax3.set_box_aspect((1, 1, 1), zoom=1.2 if st.compact else 1.0 if tight else 1.1)
    ax2.set_aspect("equal", adjustable="box")
    unit = f" [{LENGTH_UNIT}]"
    ax3.set_title(_title(st, 0))
    for name in "xyz" if not st.compact else "":  # compact: the top view carries the scale
        getattr(ax3, f"set_{name}label")(name + unit, labelpad=(-0.3 if tight else 0.1) * st.font)
    ax3.tick_params(pad=-0.1 * st.font if tight else 0.0)
    from matplotlib.ticker import MaxNLocator, NullFormatter

    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(3))
        if st.compact:  # no room for 3-D tick labels: the top view carries the scale
            axis.set_major_formatter(NullFormatter())
    ax2.set(xlabel="x" + unit, ylabel="y" + unit, title=_title(st, 1))
    _ticks(ax2, st, "x", "y", n=2 if st.compact else 4)
    ax2.grid(alpha=0.3)
    return handles, names
