"""Legends that cover no data, and the figure's legend strips."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from baornn_cli.analysis.plots.style import (
    FigStyle,
    Legend,
)

if TYPE_CHECKING:
    pass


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
OUTSIDE_WIDTH = 0.6
"""A legend goes beside its panel only if at most this fraction of the panel's width."""


def _place_legend(
    ax: Any,
    axes: Sequence[Any],
    renderer: Any,
    title: str | None = None,
    order: Callable[[str], int] | None = None,
    most: float | None = None,
    fallback: Legend | None = None,
    entries: Legend | None = None,
) -> None:
    """Give ``ax`` a legend of the labelled lines of ``axes`` that covers no data.

    Uses as many columns as fit the axes width, tries the upper corners and the top centre
    and raises the top of the y range of every axes in ``axes`` just enough for the data
    to stay below the legend (choosing the location that needs the least). ``order``
    sorts the entries by label. If that would stretch the y range more than ``most`` times,
    the legend goes outside, right of the axes, in one column (the layout makes room), if
    it is at most :data:`OUTSIDE_WIDTH` of the panel's width; else the legend shows
    ``fallback`` (fewer entries) instead, if given. ``entries``: the legend's handles and
    labels (default: the labelled lines of ``axes``).
    """
    from matplotlib.legend_handler import HandlerTuple

    handles: list[Any] = [] if entries is None else list(entries[0])
    labels: list[str] = [] if entries is None else list(entries[1])
    for a in axes if entries is None else ():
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
    if most is not None and need > most:
        leg = ax.legend(handles, labels, ncols=1, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                        title=title, borderaxespad=0.0,
                        handler_map={tuple: HandlerTuple(ndivide=None, pad=0)})  # fmt: skip
        if leg.get_window_extent(renderer).width <= OUTSIDE_WIDTH * box.width:
            return
        leg.remove()  # too wide to sit beside the panel: inside, above the data
        if fallback is not None:
            _place_legend(ax, axes, renderer, entries=fallback)
            return
    make(ncols).set_loc(loc)
    if need > 1.0:
        for a in axes:
            tr = a.yaxis.get_transform()
            lo, hi = tr.transform(np.array(a.get_ylim(), dtype=float))
            a.set_ylim(*tr.inverted().transform(np.array([lo, lo + (hi - lo) * need])))


def _suptitle(text: str, st: FigStyle) -> str:
    per_line = max(20, int(st.size[0] * 72 / (0.52 * st.font)))
    return "\n".join(textwrap.wrap(text, per_line, break_long_words=False, break_on_hyphens=False))
