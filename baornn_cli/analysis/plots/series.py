"""Time series and labels of the figure: decimation, step columns, run labels."""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise
from typing import TYPE_CHECKING, Any

import numpy as np

from baornn_cli.analysis.plots.style import (
    FigStyle,
    _ticks,
)
from baornn_cli.analysis.steps import RunLogLike, list_width
from baornn_cli.runlog.runparams import run_params

if TYPE_CHECKING:
    pass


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


def _time_axis(ax: Any, t: np.ndarray, st: FigStyle) -> None:
    if t.size and np.isfinite(t).any() and t[-1] > t[0]:
        ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("t [s]")
    _ticks(ax, st, "x")
    ax.grid(alpha=0.3)
