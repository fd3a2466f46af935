"""The clearance-versus-tracking-error trade-off over Lambda, from a sweep's results table.

One panel per trajectory. Each complete run is a small dot at (tracking error, minimum
link–obstacle distance), coloured by Lambda; each Lambda's mean over its runs is a large
marker with 95 % intervals (Student t over the runs, as in the summary) in both axes,
and the means are joined in Lambda order, so the curve shows what a larger Lambda buys
in clearance and costs in tracking. matplotlib with a bare Agg ``Figure`` (no pyplot).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.sweep.table import param_column, t_quantile

DEFAULT_ERROR = "settled_error_rms_m"
"""Default x metric: RMS tracking error after convergence [m]."""
FALLBACK_ERROR = "error_median_m"
"""x metric used when some complete run never settles: median error over the whole run [m]
(robust to the convergence transient from home, defined for every run)."""
DEFAULT_CLEARANCE = "min_distance_m"
"""Default y metric: the run's smallest link–obstacle distance [m]."""

_LABELS = {
    "settled_error_rms_m": "RMS tracking error after convergence [mm]",
    "error_rms_m": "RMS tracking error, whole run [mm]",
    "error_median_m": "median tracking error, whole run [mm]",
    "error_max_m": "max tracking error [mm]",
    "min_distance_m": "minimum link–obstacle distance [mm]",
}


def tradeoff_warnings(results: pl.DataFrame) -> list[str]:
    """Return what the trade-off figure of ``results`` cannot show well, one line each.

    - Most complete runs never converged: the x axis falls back to the whole-run median
      error (:data:`FALLBACK_ERROR`), mostly the approach from the start pose.
    - The minimum distance of most runs is at t = 0 (``t_min_distance_s``): the start pose's
      clearance, the same for every Lambda (the figure draws those runs hollow).
    """
    ok = results.filter(pl.col("status") == "complete")
    n = ok.height
    out = []
    if n and DEFAULT_ERROR in ok.columns:
        never = ok[DEFAULT_ERROR].null_count()
        if 2 * never > n:
            out.append(
                f"{never} of {n} complete runs never converged: the trade-off's x axis is the "
                "median error over the whole run, mostly the approach from the start pose "
                "(run longer, or widen --settle-tol)"
            )
    at_start = _at_start(ok)
    if n and 2 * int(at_start.sum()) > n:
        out.append(
            f"the minimum distance of {int(at_start.sum())} of {n} complete runs is at t = 0, "
            "the start pose's clearance (the same for every Lambda; drawn hollow): it says "
            "nothing about Lambda"
        )
    return out


def _at_start(runs: pl.DataFrame) -> np.ndarray:
    """Whether each run's minimum distance is at its first step (t = 0)."""
    if "t_min_distance_s" not in runs.columns:
        return np.zeros(runs.height, dtype=bool)
    t = runs["t_min_distance_s"].cast(pl.Float64).to_numpy()
    return np.asarray(np.nan_to_num(t, nan=1.0) <= 0.0)


def _interval(x: np.ndarray) -> tuple[float, float]:
    """Mean and 95 % half-width (t-based; 0 for a single value)."""
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan, math.nan
    if x.size == 1:
        return float(x[0]), 0.0
    half = t_quantile(0.975, x.size - 1) * float(np.std(x, ddof=1)) / math.sqrt(x.size)
    return float(np.mean(x)), half


def plot_tradeoff(
    results: pl.DataFrame,
    out_png: Path,
    error: str = DEFAULT_ERROR,
    clearance: str = DEFAULT_CLEARANCE,
) -> Path:
    """Draw the trade-off figure of a sweep's results table as PNG.

    Args:
        results: The sweep's results table (``results.parquet``); needs ``trajectory``
            and ``Lambda`` (or, varied by the grid, ``traj`` and ``lambda``), ``status``
            and the two metric columns.
        out_png: Output file.
        error: x metric (a length column [m], plotted in mm). The default falls back to
            ``error_median_m`` if some complete run never settles (so no run is dropped).
        clearance: y metric (a length column [m], plotted in mm).

    Returns:
        The path written.

    Raises:
        ValueError: No complete run with both metrics.

    Runs whose minimum distance is at t = 0 are drawn hollow (:func:`tradeoff_warnings`).
    """
    from matplotlib.figure import Figure

    ok = results.filter(pl.col("status") == "complete")
    never = ok[DEFAULT_ERROR].null_count() if DEFAULT_ERROR in ok.columns else 0
    if error == DEFAULT_ERROR and never > 0:
        error = FALLBACK_ERROR  # some run has no settled part: plot every run on one metric
    ok = ok.filter(pl.col(error).is_not_null() & pl.col(clearance).is_not_null())
    if ok.height == 0:
        raise ValueError(f"no complete run with {error} and {clearance} to plot")
    traj_col, lam_col = param_column(ok, "trajectory"), param_column(ok, "Lambda")
    trajs = sorted(set(ok[traj_col].cast(pl.String).fill_null("?").to_list()))
    lambdas = sorted(set(ok[lam_col].drop_nulls().to_list()))
    colors = _colors(len(lambdas))
    fig = Figure(figsize=(6.5 * len(trajs), 5.2), dpi=110, layout="constrained")
    axes = fig.subplots(1, len(trajs), squeeze=False)[0]
    for ax, traj in zip(axes, trajs, strict=True):
        sub = ok.filter(pl.col(traj_col).cast(pl.String).fill_null("?") == traj)
        means: list[tuple[float, float]] = []
        for lam, color in zip(lambdas, colors, strict=True):
            g = sub.filter(pl.col(lam_col) == lam)
            if g.height == 0:
                continue
            x = g[error].to_numpy().astype(float) * 1e3
            y = g[clearance].to_numpy().astype(float) * 1e3
            start = _at_start(g)
            ax.scatter(x[~start], y[~start], s=14, color=color, alpha=0.45, linewidths=0)
            ax.scatter(x[start], y[start], s=18, facecolors="none", edgecolors=[color], lw=0.8)
            (mx, hx), (my, hy) = _interval(x), _interval(y)
            ax.errorbar(
                mx,
                my,
                xerr=hx,
                yerr=hy,
                fmt="o",
                ms=8,
                color=color,
                capsize=3,
                mec="k",
                mew=0.6,
                label=f"Λ = {lam:g} (n = {g.height})",
            )
            means.append((mx, my))
        if len(means) > 1:
            ax.plot(*zip(*means, strict=True), color="0.5", lw=0.8, ls="--", zorder=0)
        _decorate(ax, sub, error, clearance, traj)
        if error == FALLBACK_ERROR and never:
            ax.set_xlabel(f"{ax.get_xlabel()}\n({never} of {ok.height} runs never converged)")
        if _at_start(sub).any():
            ax.scatter([], [], s=18, facecolors="none", edgecolors="0.3", lw=0.8,
                       label="hollow: minimum at t = 0 (start pose)")  # fmt: skip
            ax.legend(fontsize=8, loc="best")
    fig.suptitle(
        "Clearance vs tracking error over Λ\ndots: runs (seeds); large markers: mean ± 95 % CI (t)",
        fontsize=11,
    )
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png)
    return out_png


def _colors(n: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(v) for v in np.linspace(0.0, 0.9, max(n, 1))][:n]


def _decorate(ax: Any, sub: pl.DataFrame, error: str, clearance: str, traj: str) -> None:
    dmins = sorted(set(sub["d_min"].drop_nulls().to_list())) if "d_min" in sub.columns else []
    for d in dmins:
        ax.axhline(d * 1e3, color="tab:red", lw=0.8, ls=":")
    if dmins:
        ax.plot(
            [],
            [],
            color="tab:red",
            lw=0.8,
            ls=":",
            label="d_min = " + ", ".join(f"{d * 1e3:g}" for d in dmins) + " mm",
        )
    ax.axhline(0.0, color="k", lw=0.6)
    x = sub[error].drop_nulls().to_numpy().astype(float)
    if x.size and x.min() > 0 and x.max() / x.min() > 20:  # errors spanning decades
        from matplotlib.ticker import ScalarFormatter

        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.set(
        xlabel=_LABELS.get(error, f"{error} [mm]"),
        ylabel=_LABELS.get(clearance, f"{clearance} [mm]"),
        title=f"trajectory: {traj}",
    )
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="best")
