"""Paper-style figures (Fig. 4/5 of Khan et al. 2020) from run logs, with matplotlib.

One figure per call, six panels labelled as in the paper: (a) link-origin trajectories in
3-D with the reference path and the obstacle and (a′) their top view (x–y); (b)
end-effector x, y, z against time; (c) joint positions with their limits; (d) tracking
error; (e) minimum link–obstacle distance with ``d_min``. With several runs, (d) and (e)
overlay all of them (as the paper compares two Lambda values); the other panels show the
first run.

Conventions, the same in every figure: every length is in millimetres (positions, errors,
distances, prismatic joints); revolute joints are in radians (prismatic joints get a
second y axis in mm); data are solid lines (one colour per run in an overlay), limits are
grey or black dashed lines (joint limits, ``d_min``), the reference is a black dashed
line. Fonts are sized for the figure's physical size (at least 7 pt, readable when
printed at that size, e.g. ``--size 3.5,2.6`` for one column of a two-column paper,
``--size 7.16,4`` for the full width); legends are placed where they cover no data.
matplotlib is imported inside the functions and only bare ``Figure`` objects (no pyplot)
are used: nothing opens a display.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import pairwise, takewhile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from baornn_cli.analysis.metrics import RunLogLike, list_width
from baornn_cli.errors import ConfigError, OutputExistsError
from baornn_cli.runlog.runparams import joint_limits, run_params

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from baornn_cli.runlog.frames import RunFrames

PANEL_TITLES = (
    "(a) link trajectories, 3-D",
    "(a′) top view (x–y)",
    "(b) end-effector position",
    "(c) joint angles",
    "(d) tracking error",
    "(e) min. link–obstacle distance",
)
"""Axes titles of the figure, in axes order (tests and users can find panels by them).
Panel (c) reads "(c) joint positions" when the robot has prismatic joints; figures
narrower than :data:`COMPACT_WIDTH_IN` use :data:`SHORT_TITLES`."""
SHORT_TITLES = (
    "(a) 3-D",
    "(a′) top view",
    "(b) position",
    "(c) joints",
    "(d) error",
    "(e) distance",
)
"""Panel titles of compact figures (same letters as :data:`PANEL_TITLES`)."""

FIGSIZE_IN = (18.0, 10.0)
"""Default figure size [in] (1800×1000 px at the default dpi: a screen figure)."""
DPI = 100.0
"""Default resolution at the default size [dots per inch]."""
DPI_WITH_SIZE = 300.0
"""Default resolution when a size is given (print)."""
SIZE_RANGE_IN = ((3.0, 40.0), (2.0, 30.0))
"""Allowed (min, max) figure width and height [in]."""
DPI_RANGE = (50.0, 1200.0)
"""Allowed resolution [dpi]."""
MAX_MEGAPIXELS = 200.0
"""Largest raster allowed (width × height × dpi²) [million pixels]."""
FORMATS = (".png", ".pdf", ".svg")
"""Output formats (by file suffix; matplotlib writes each natively)."""
MIN_FONT_PT = 7.0
"""Smallest font in any figure [pt] (readable in print at the figure's size)."""
COMPACT_WIDTH_IN = 5.0
"""Figures narrower than this [in] are compact: short titles, fewer ticks, one legend
below the panels (and the runs' above), no title (the run parameters go in the caption)."""
COMPACT_HEIGHT_IN = 3.0
"""Figures lower than this [in] are compact too."""
LENGTH_UNIT = "mm"
"""The one length unit of every axis."""
_MM = 1e3  # metres -> LENGTH_UNIT

_RUN_COLORS = ("tab:purple", "tab:olive", "tab:brown", "tab:cyan", "tab:pink", "navy")
"""One colour per run in an overlay: none of the fixed colours (x, y, z blue, orange, green;
the end effector red; the reference, error norm and limits black or grey)."""
_XYZ_COLORS = ("tab:blue", "tab:orange", "tab:green")
_EE_COLOR = "tab:red"
_LIMIT_COLOR = "0.4"  # joint limits: grey dashed
_DMIN_COLOR = "k"  # d_min: black, one dash pattern per distinct value
_DMIN_DASHES: tuple[Any, ...] = ("--", ":", "-.", (0, (6, 2, 1, 2, 1, 2)))
_COLLISION_COLOR = "crimson"


@dataclass(frozen=True, slots=True)
class FigStyle:
    """Sizes of one figure, derived from its physical size.

    Attributes:
        size: Figure width and height [in].
        dpi: Resolution [dots per inch].
        font: Titles and axis labels [pt].
        small: Tick labels, legends [pt] (never below :data:`MIN_FONT_PT`).
        lw: Data line width [pt].
        compact: Short titles and fewer ticks (narrow figures).
    """

    size: tuple[float, float]
    dpi: float
    font: float
    small: float
    lw: float
    compact: bool


def figure_style(size: tuple[float, float] = FIGSIZE_IN, dpi: float = DPI) -> FigStyle:
    """Return the font and line sizes for a figure of ``size`` inches.

    Fonts grow with the size from 7 pt (one paper column, 3.5 in wide) through 8 pt (full
    width, 7.16 in) to 14 pt (the 18×10 in screen default), limited by the height too.
    """
    w, h = float(size[0]), float(size[1])
    font = float(np.clip(min(0.55 * w + 4.0, 1.6 * h + 2.0), MIN_FONT_PT, 14.0))
    small = max(MIN_FONT_PT, font - 1.0)
    return FigStyle(
        size=(w, h),
        dpi=float(dpi),
        font=font,
        small=small,
        lw=float(np.clip(font / 8.0, 0.8, 1.5)),
        compact=w < COMPACT_WIDTH_IN or h < COMPACT_HEIGHT_IN,
    )


@contextmanager
def _rc(st: FigStyle) -> Iterator[None]:
    """Apply the matplotlib settings of style ``st``: fonts, ticks, legends, vector text."""
    import matplotlib

    tick = 2.0 if st.compact else 3.0
    with matplotlib.rc_context(
        {
            "font.size": st.small,
            "axes.titlesize": st.font,
            "axes.labelsize": st.font if not st.compact else st.small,
            "xtick.labelsize": st.small,
            "ytick.labelsize": st.small,
            "legend.fontsize": st.small,
            "legend.title_fontsize": st.small,
            "figure.titlesize": st.font,
            "axes.titlepad": 0.5 * st.font,
            "axes.labelpad": 0.3 * st.font,
            "axes.linewidth": 0.6 * st.lw,
            "grid.linewidth": 0.5 * st.lw,
            "lines.linewidth": st.lw,
            "xtick.major.size": tick,
            "ytick.major.size": tick,
            "xtick.major.pad": 0.3 * st.font,
            "ytick.major.pad": 0.3 * st.font,
            "xtick.major.width": 0.6 * st.lw,
            "ytick.major.width": 0.6 * st.lw,
            "legend.borderpad": 0.3,
            "legend.labelspacing": 0.25,
            "legend.handlelength": 1.2 if st.compact else 1.6,
            "legend.handletextpad": 0.4,
            "legend.columnspacing": 1.0,
            "legend.borderaxespad": 0.3,
            "legend.framealpha": 0.9,
            "pdf.fonttype": 42,  # TrueType in PDFs (journals reject Type 3)
            "svg.fonttype": "none",  # SVG text stays text
        }
    ):
        yield


def parse_size(text: str) -> tuple[float, float]:
    """Parse ``--size W,H`` [in] and check it against :data:`SIZE_RANGE_IN`.

    Raises:
        ConfigError: Not two numbers, or out of range (one line naming ``--size``).
    """
    (wlo, whi), (hlo, hhi) = SIZE_RANGE_IN
    allowed = f"allowed: W,H in inches, {wlo:g} ≤ W ≤ {whi:g}, {hlo:g} ≤ H ≤ {hhi:g}"
    try:
        w, h = (float(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(f"--size: {text!r} is not W,H ({allowed}, e.g. 7.16,4)") from None
    if not (wlo <= w <= whi and hlo <= h <= hhi):  # also rejects nan
        raise ConfigError(f"--size: {text} is out of range ({allowed})")
    return w, h


def check_dpi(dpi: float, size: tuple[float, float]) -> float:
    """Check ``--dpi`` against :data:`DPI_RANGE` and the raster it makes of ``size``.

    The raster may have at most :data:`MAX_MEGAPIXELS` million pixels.

    Raises:
        ConfigError: Out of range (one line naming ``--dpi``).
    """
    lo, hi = DPI_RANGE
    if not lo <= dpi <= hi:
        raise ConfigError(f"--dpi: {dpi:g} is out of range (allowed: {lo:g} to {hi:g})")
    mp = size[0] * size[1] * dpi**2 / 1e6
    if mp > MAX_MEGAPIXELS:
        raise ConfigError(
            f"--dpi: {dpi:g} at {size[0]:g}×{size[1]:g} in is {mp:.0f} megapixels"
            f" (allowed: at most {MAX_MEGAPIXELS:g}; lower --dpi or --size)"
        )
    return float(dpi)


def check_output(out: Path, force: bool) -> Path:
    """Check that ``out`` has a known figure suffix and may be written.

    Raises:
        ConfigError: Unknown suffix (one line naming ``--out`` and :data:`FORMATS`).
        OutputExistsError: ``out`` exists and not ``force``.
    """
    if out.suffix.lower() not in FORMATS:
        shown = repr(out.suffix) if out.suffix else "no suffix"
        allowed = ", ".join(FORMATS)
        raise ConfigError(f"--out: {out}: unknown figure format {shown} (allowed: {allowed})")
    if out.exists() and not force:
        raise OutputExistsError(f"{out}: file exists (allowed: a new path, or use --force)")
    return out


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


def _title(st: FigStyle, k: int, full: str | None = None) -> str:
    return SHORT_TITLES[k] if st.compact else (full or PANEL_TITLES[k])


def _shades(n: int) -> list[Any]:
    """``n`` colours from base to tip (viridis without its light yellow end)."""
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(0.85 * k / max(1, n - 1)) for k in range(n)]


def _ticks(ax: Any, st: FigStyle, *axes: str, n: int | None = None) -> None:
    from matplotlib.ticker import MaxNLocator

    n = n or (3 if st.compact else 5)
    for name in axes:
        getattr(ax, f"{name}axis").set_major_locator(MaxNLocator(n, steps=[1, 2, 2.5, 5, 10]))


Legend = tuple[list[Any], list[str]]
"""Legend handles and labels."""


def _panel_a(ax3: Any, ax2: Any, log: RunLogLike, frames: RunFrames | None, st: FigStyle) -> Legend:
    """Draw the 3-D view and the top view of link paths, reference, EE path, obstacle.

    Returns the entries of the figure legend (the two views share it).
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
    if frames is not None and frames.obstacle_triangles.size:
        tri = frames.obstacle_triangles * _MM
        ax3.add_collection3d(Poly3DCollection(tri, facecolor="0.45", edgecolor="none", alpha=0.6))
        ax2.add_collection(
            PolyCollection(list(tri[:, :, :2]), facecolor="0.6", edgecolor="none", alpha=0.15)
        )
        handles.append(Patch(facecolor="0.6", edgecolor="none", alpha=0.6))
        names.append("obstacle")
        pts.append(tri.reshape(-1, 3))
    if frames is not None and frames.positions.shape[0]:
        P = frames.positions * _MM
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


def _time_axis(ax: Any, t: np.ndarray, st: FigStyle) -> None:
    if t.size and np.isfinite(t).any() and t[-1] > t[0]:
        ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("t [s]")
    _ticks(ax, st, "x")
    ax.grid(alpha=0.3)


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
    """Return (legend names, legend title): ``joint_1..7`` -> (``1..7``, ``joint``)."""
    names = list(meta.get("joint_names") or [])
    names = [str(n) for n in names[:m]] + [f"q{j + 1}" for j in range(len(names), m)]
    same = takewhile(lambda chars: len(set(chars)) == 1, zip(*names, strict=False))
    prefix = "".join(chars[0] for chars in same)
    if (
        m > 1
        and len(prefix) > 1
        and not prefix[-1].isalnum()
        and all(len(n) > len(prefix) for n in names)
    ):
        return [n[len(prefix) :] for n in names], prefix[:-1]
    return names, None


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
        for v in sorted(values):
            target.axhline(v, color=_LIMIT_COLOR, ls=ls if both else "--", lw=0.8 * st.lw)
        if values:
            unit = f" [{LENGTH_UNIT}]" if is_prism else " [rad]"
            text = "limits" + unit if both else "joint limits"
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
            [f"joints {names[0]}→{names[-1]}" if m > 1 else names[0]],
        )
    return list(dict.fromkeys(axes)), legend_title, group, labels


def _panel_d(ax: Any, logs: Sequence[RunLogLike], st: FigStyle) -> None:
    """Draw error components (single run) or the error norm of every run, in mm."""
    for k, log in enumerate(logs):
        t = _arr(log, "t")
        if len(logs) == 1 and st.compact:
            _line(ax, t, _arr(log, "error") * _MM, color="k")  # the norm only: no legend
        elif len(logs) == 1:
            e = (_arr(log, "x_ref") - _arr(log, "x_ee")) * _MM
            for i, (axis, c) in enumerate(zip("xyz", _XYZ_COLORS, strict=True)):
                _line(ax, t, e[:, i], color=c, lw=0.7 * st.lw, alpha=0.85, label=f"$e_{axis}$")
            _line(ax, t, _arr(log, "error") * _MM, color="k", label=r"$\|e\|$")
        else:
            _line(ax, t, _arr(log, "error") * _MM, color=_RUN_COLORS[k % len(_RUN_COLORS)])
    ax.set_yscale("symlog", linthresh=1.0)
    _decade_ticks(ax, 2 if st.compact else 4)
    ax.axhline(0.0, color="0.5", lw=0.5 * st.lw)
    ylabel = f"error [{LENGTH_UNIT}]"
    ax.set(ylabel=ylabel if st.compact else ylabel + ", symlog", title=_title(st, 4))
    _time_axis(ax, _arr(logs[0], "t"), st)


def _decade_ticks(ax: Any, per_side: int) -> None:
    """Label 0 and at most ``per_side`` decades on each side of a symlog y axis (≥ 1)."""
    from matplotlib.ticker import Locator, NullLocator

    class Decades(Locator):
        def __call__(self) -> Sequence[float]:
            if self.axis is None:
                return []
            return self.tick_values(*self.axis.get_view_interval())

        def tick_values(self, vmin: float, vmax: float) -> Sequence[float]:
            ticks = [0.0] if vmin <= 0 <= vmax else []
            for sign, v in ((1.0, vmax), (-1.0, -vmin)):
                if v >= 1:
                    exps = list(range(math.floor(math.log10(v)), -1, -1))
                    ticks += [sign * 10.0**e for e in exps[:: -(-len(exps) // per_side)]]
            return sorted(ticks)

    ax.yaxis.set_major_locator(Decades())
    ax.yaxis.set_minor_locator(NullLocator())


def _panel_e(ax: Any, logs: Sequence[RunLogLike], st: FigStyle) -> None:
    """Draw the minimum link–obstacle distance of every run with its d_min and contact."""
    dmins: list[float] = []
    finite = collided = False
    for k, log in enumerate(logs):
        t, d = _arr(log, "t"), _arr(log, "min_distance") * _MM
        c = _RUN_COLORS[k % len(_RUN_COLORS)]
        finite = finite or bool(np.isfinite(d).any())
        shown = len(logs) == 1 and not st.compact and bool(np.isfinite(d).any())
        _line(ax, t, d, color=c, label="min distance" if shown else None)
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


def _fits(make: Any, n: int, width: float, renderer: Any) -> Iterator[tuple[int, Any]]:
    """Yield (ncols, ``make(ncols)``) for the column counts whose legend fits ``width``.

    Tries n columns down to 1 (always yielded); ``width`` in pixels.
    """
    for ncols in range(max(n, 1), 0, -1):
        leg = make(ncols)
        if ncols == 1 or leg.get_window_extent(renderer).width <= width:
            yield ncols, leg
        else:
            leg.remove()


def _strip(fig: Any, entries: Legend, loc: str, renderer: Any) -> None:
    """Add a frameless figure legend of ``entries`` outside the panels at ``loc``.

    Uses the fewest rows that fit the figure's width (entries sorted by width if that
    saves rows).
    """
    import matplotlib as mpl
    from matplotlib.legend_handler import HandlerTuple

    handles, labels = entries
    if not handles:
        return
    width = 0.98 * fig.get_figwidth() * fig.dpi
    hmap = {tuple: HandlerTuple(ndivide=None, pad=0)}

    def best(order: Sequence[int]) -> tuple[int, int]:
        def make(ncols: int) -> Any:
            return fig.legend([handles[i] for i in order], [labels[i] for i in order],
                              loc=loc, ncols=ncols, frameon=False, handler_map=hmap)  # fmt: skip

        ncols, leg = next(_fits(make, len(handles), width, renderer))
        leg.remove()
        return -(-len(handles) // ncols), ncols

    plain = list(range(len(handles)))
    widths = []
    for label in labels:
        text = fig.text(0, 0, label, fontsize=mpl.rcParams["legend.fontsize"])
        widths.append(text.get_window_extent(renderer).width)
        text.remove()
    by_width = sorted(plain, key=lambda i: -widths[i])
    (rows, ncols), order = best(plain), plain
    sorted_rows, sorted_ncols = best(by_width)
    if sorted_rows < rows:
        ncols, order = sorted_ncols, by_width
    fig.legend([handles[i] for i in order], [labels[i] for i in order],
               loc=loc, ncols=ncols, frameon=False, handler_map=hmap)  # fmt: skip


def _data_top(axes: Sequence[Any], x0: float, x1: float) -> float:
    """Highest point of the lines of ``axes`` over x in [x0, x1], in axes fraction."""
    top = -math.inf
    for a in axes:
        to_axes = a.transAxes.inverted()
        for line in a.get_lines():
            xy = np.asarray(line.get_xydata(), dtype=float)
            if not line.get_visible() or xy.size == 0:
                continue
            f = to_axes.transform(line.get_transform().transform(xy))
            f = f[np.isfinite(f).all(axis=1)]
            if f.size == 0:
                continue
            ys = list(f[(f[:, 0] >= x0) & (f[:, 0] <= x1), 1])
            if line.get_linestyle() not in ("None", "", " ") and len(f) > 1:
                o = np.argsort(f[:, 0], kind="stable")
                fx, fy = f[o, 0], f[o, 1]
                ys += [float(np.interp(x, fx, fy)) for x in (x0, x1) if fx[0] <= x <= fx[-1]]
            if ys:
                top = max(top, min(max(ys), 1.0))
    return top


_LEGEND_LOCS = ("upper right", "upper left", "upper center")


def _place_legend(
    ax: Any,
    axes: Sequence[Any],
    renderer: Any,
    title: str | None = None,
    order: Callable[[str], int] | None = None,
) -> None:
    """Give ``ax`` a legend of the labelled lines of ``axes`` that covers no data.

    Uses as many columns as fit the axes width, tries the upper corners and the top centre
    and raises the top of the y range of every axes in ``axes`` just enough for the data
    to stay below the legend (choosing the location that needs the least). ``order``
    sorts the entries by label.
    """
    from matplotlib.legend_handler import HandlerTuple

    handles: list[Any] = []
    labels: list[str] = []
    for a in axes:
        h, lab = a.get_legend_handles_labels()
        handles += h
        labels += lab
    if order is not None:
        pairs = sorted(zip(handles, labels, strict=True), key=lambda hl: order(hl[1]))
        handles, labels = [h for h, _ in pairs], [lab for _, lab in pairs]
    if not handles:
        return
    box = ax.get_window_extent(renderer)

    def make(ncols: int) -> Any:
        return ax.legend(handles, labels, ncols=ncols, loc=_LEGEND_LOCS[0], title=title,
                         handler_map={tuple: HandlerTuple(ndivide=None, pad=0)})  # fmt: skip

    pad = 0.02
    best: tuple[float, int, str] | None = None
    for n, leg in _fits(make, len(handles), 0.97 * box.width, renderer):
        for loc in _LEGEND_LOCS:
            leg.set_loc(loc)
            bb = leg.get_window_extent(renderer).transformed(ax.transAxes.inverted())
            top = _data_top(axes, bb.x0, bb.x1)
            need = max(1.0, top / max(bb.y0 - pad, 0.05))
            if best is None or need < best[0] - 1e-9:
                best = (need, n, loc)
    assert best is not None
    need, ncols, loc = best
    make(ncols).set_loc(loc)
    if need > 1.0:
        for a in axes:
            tr = a.yaxis.get_transform()
            lo, hi = tr.transform(np.array(a.get_ylim(), dtype=float))
            a.set_ylim(*tr.inverted().transform(np.array([lo, lo + (hi - lo) * need])))


def _suptitle(text: str, st: FigStyle) -> str:
    per_line = max(20, int(st.size[0] * 72 / (0.52 * st.font)))
    return "\n".join(textwrap.wrap(text, per_line, break_long_words=False, break_on_hyphens=False))


def figure_runs(
    logs: Sequence[RunLogLike],
    labels: Sequence[str],
    frames: RunFrames | None = None,
    size: tuple[float, float] = FIGSIZE_IN,
    dpi: float = DPI,
) -> Figure:
    """Return the Fig. 4/5 figure for ``logs[0]``, overlaying every run in (d) and (e).

    Args:
        logs: Decoded run logs (at least one).
        labels: Legend label of each run.
        frames: Link frames and obstacle of ``logs[0]`` (None: panel (a) shows the
            end-effector path only).
        size: Figure width and height [in]; fonts and lines are sized for it.
        dpi: Resolution [dots per inch].

    """
    st = figure_style(size, dpi)
    with _rc(st):
        return _figure(logs, labels, frames, st)


def _figure(
    logs: Sequence[RunLogLike], labels: Sequence[str], frames: RunFrames | None, st: FigStyle
) -> Figure:
    # A bare Figure (no pyplot) renders with Agg and never touches the global backend.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine
    from matplotlib.lines import Line2D

    pad = 1.0 / 72 * (2 if st.compact else 3)
    layout = ConstrainedLayoutEngine(w_pad=pad, h_pad=pad, wspace=0.03, hspace=0.02)
    fig = Figure(figsize=st.size, dpi=st.dpi, layout=layout)
    canvas = FigureCanvasAgg(fig)
    ax3 = fig.add_subplot(2, 3, 1, projection="3d")
    axes = [ax3] + [fig.add_subplot(2, 3, i) for i in range(2, 7)]
    handles, names = _panel_a(ax3, axes[1], logs[0], frames, st)
    xyz = _panel_b(axes[2], logs[0], st)
    c_axes, joint_title, joints, joint_order = _panel_c(axes[3], logs[0], st)
    _panel_d(axes[4], logs, st)
    _panel_e(axes[5], logs, st)
    if st.compact:  # no room in the panels: one legend for the figure
        for entries in (
            xyz,
            joints,
            *(a.get_legend_handles_labels() for a in c_axes),
            axes[5].get_legend_handles_labels(),
        ):
            handles += entries[0]
            names += entries[1]
    for a in fig.axes:  # ticks are made at draw time, maybe outside these settings
        a.tick_params(labelsize=st.small)
    runs: Legend = ([], [])
    if len(logs) > 1:
        for k, label in enumerate(labels):
            runs[0].append(Line2D([], [], color=_RUN_COLORS[k % len(_RUN_COLORS)], lw=1.5 * st.lw))
            runs[1].append(label)
    if not st.compact:  # narrow figures leave the parameters to the caption
        title = run_label(logs[0])
        if len(logs) > 1:
            shared = overlay_labels(logs, labels)[1]
            title = f"{shared} — (d), (e): {len(logs)} runs overlaid; (a)–(c): {labels[0]}"
        fig.suptitle(_suptitle(title, st))
    renderer = canvas.get_renderer()
    if st.compact:  # which colour is which run: on top, where a title would be
        _strip(fig, runs, "outside upper center", renderer)
        _strip(fig, (handles, names), "outside lower center", renderer)
    else:
        _strip(fig, (handles + runs[0], names + runs[1]), "outside lower center", renderer)
    if not st.compact:
        fig.draw_without_rendering()  # lay out, then place the panel legends
        _place_legend(axes[2], [axes[2]], renderer)
        rank = {text: k for k, text in enumerate(joint_order)}
        _place_legend(axes[3], c_axes, renderer, joint_title, lambda x: rank.get(x, len(rank)))
        _place_legend(axes[4], [axes[4]], renderer)
        _place_legend(axes[5], [axes[5]], renderer)
    return fig


def plot_runs(
    paths: Sequence[Path],
    out: Path | None = None,
    size: tuple[float, float] | None = None,
    dpi: float | None = None,
    force: bool = False,
) -> Path:
    """Read run logs and write their figure (the body of ``baornn plot``).

    Args:
        paths: One or more MCAP run logs; the first one fills panels (a)–(c).
        out: Output file, ``.png``, ``.pdf`` or ``.svg`` (:data:`FORMATS`; the suffix
            picks the format); None writes ``<first run>.png`` next to the first log.
        size: Figure width and height [in]; None: :data:`FIGSIZE_IN`.
        dpi: Resolution; None: :data:`DPI` at the default size, :data:`DPI_WITH_SIZE`
            with a ``size``.
        force: Overwrite an existing ``out``.

    Returns:
        The path written.

    Raises:
        ConfigError: Bad size, dpi or suffix (checked before anything is read).
        OutputExistsError: ``out`` exists and not ``force``.
        RunLogError: A file is not an MCAP run log.

    """
    from baornn_cli.runlog.frames import read_frames
    from baornn_cli.runlog.reader import read_run

    paths = [Path(p) for p in paths]
    out = Path(out) if out is not None else paths[0].with_suffix(".png")
    if size is None:
        size, default_dpi = FIGSIZE_IN, DPI
    else:
        size, default_dpi = parse_size(f"{size[0]},{size[1]}"), DPI_WITH_SIZE
    dpi = check_dpi(default_dpi if dpi is None else float(dpi), size)
    check_output(out, force)
    logs = [read_run(p) for p in paths]
    t0 = logs[0].meta.get("t0_ns")
    frames = read_frames(paths[0], int(t0) if t0 is not None else None)
    labels, _ = overlay_labels(logs, [p.stem for p in paths])
    st = figure_style(size, dpi)
    with _rc(st):
        fig = _figure(logs, labels, frames, st)
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=dpi)
    return out
