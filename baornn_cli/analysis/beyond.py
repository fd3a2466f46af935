"""The report of the worlds beyond the paper (``results/beyond/REPORT.md``).

:func:`beyond_report` reads the run logs of ``make beyond`` (configs in
``experiments/beyond/``; measured by :mod:`~baornn_cli.analysis.beyond_data`) and writes
markdown: one verdict per claim (:mod:`~baornn_cli.analysis.beyond_claims`) with the numbers
behind it, the cost of a control step in each world against the default scene, the
per-obstacle and self-distance tables, then the ``baornn report`` tables; and one figure per
claim next to it.

``make beyond`` runs it as ``baornn write-report beyond REPORT.md RUN.mcap [RUN.mcap ...]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.beyond_claims import (
    BALL,
    BLOCKED_ERROR_MIN_M,
    DEFAULT_RUN,
    RUNS,
    TRACKED_RMS_MAX_M,
    check_claims,
    mm,
    row_of,
)
from baornn_cli.analysis.beyond_data import (
    PREEMPTED_FACTOR,
    SELF_STRIDE,
    BeyondData,
    beyond_table,
    check_cost,
)
from baornn_cli.analysis.beyond_limits import (
    ACCEL_RUN,
    accel_limit_of,
    limits_claim,
    limits_figure,
)
from baornn_cli.analysis.beyond_limits import FIGURE as LIMITS_FIGURE
from baornn_cli.analysis.beyond_orientation import oriented_claim
from baornn_cli.analysis.paper import CONVERGE_WITHIN_S, Claim, render_claims, run_statuses
from baornn_cli.analysis.report_text import markdown_table
from baornn_cli.analysis.steps import obstacle_names

__all__ = ["FIGURES", "beyond_report", "write_figures"]

FIGURES = {
    "ball": "beyond-ball.png",
    "arch": "beyond-arch.png",
    "two": "beyond-two.png",
    "fold": "beyond-fold.png",
    "limits": LIMITS_FIGURE,
}
"""The claim figures written next to REPORT.md."""


def _obstacle_series(log: Any, obstacle: str) -> np.ndarray | None:
    names = obstacle_names(log.meta) or []
    if obstacle not in names or "obstacle_distances" not in log.steps.columns:
        return None
    od = np.asarray(log.steps["obstacle_distances"].to_list(), dtype=float)
    return od[:, names.index(obstacle)] if od.ndim == 2 and od.shape[0] else None


def _figure(n: int) -> tuple[Any, list[Any]]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 2.6 * n), dpi=110, layout="constrained")
    axes = [fig.add_subplot(n, 1, i + 1) for i in range(n)]
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    return fig, axes


def _distance_axis(ax: Any, d_min: float | None, label: str) -> None:
    if d_min is not None:
        ax.axhline(d_min * 1e3, color="tab:red", ls="--", lw=1, label=f"d_min {d_min * 1e3:g} mm")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_ylabel(label)
    ax.legend(loc="best", fontsize=8)


def _error_axis(ax: Any, runs: Sequence[tuple[str, Any]]) -> None:
    for name, log in runs:
        e = np.maximum(log.steps["error"].to_numpy(), 1e-7)
        ax.semilogy(log.steps["t"].to_numpy(), e * 1e3, lw=1, label=name)
    ax.set_ylabel("tracking error [mm]")
    ax.legend(loc="best", fontsize=8)


def write_figures(data: BeyondData, out_dir: Path) -> dict[str, Path]:
    """Draw one figure per claim whose runs are present; return them by claim key."""
    logs, out = data.logs, {}
    d_min = {r["run"]: r["d_min"] for r in data.table.iter_rows(named=True)}

    def save(key: str, fig: Any, title: str) -> None:
        fig.suptitle(title, fontsize=10)
        path = Path(out_dir) / FIGURES[key]
        fig.savefig(path)
        out[key] = path

    ball = [(n, logs[n]) for n in ("ball-baornn", "ball-lambda0") if n in logs]
    if ball:
        fig, (a, b) = _figure(2)
        for name, log in ball:
            d = _obstacle_series(log, BALL)
            if d is not None:
                a.plot(log.steps["t"].to_numpy(), d * 1e3, lw=1, label=name)
        _distance_axis(a, d_min[ball[0][0]], "distance to the ball [mm]")
        _error_axis(b, ball)
        save("ball", fig, "Claim 1: a ball crossing the circle's plane")
    arch = [(n, logs[n]) for n in ("arch-hull", "arch-decomposed") if n in logs]
    if arch:
        fig, (a, b) = _figure(2)
        _error_axis(a, arch)
        a.axhline(BLOCKED_ERROR_MIN_M * 1e3, color="tab:gray", ls=":", lw=1)
        for name, log in arch:
            a2 = log.steps["min_distance"].to_numpy()
            b.plot(log.steps["t"].to_numpy(), a2 * 1e3, lw=1, label=name)
        _distance_axis(b, d_min[arch[0][0]], "min distance to the arch [mm]")
        save("arch", fig, "Claim 2: a path through an arch (one hull vs convex parts)")
    two = [(n, logs[n]) for n in ("two-obstacles", "two-obstacles-lambda0") if n in logs]
    if two:
        fig, (a, b) = _figure(2)
        for (name, log), ls in zip(two, ("-", ":"), strict=False):
            for o in obstacle_names(log.meta) or []:
                d = _obstacle_series(log, o)
                if d is not None:
                    a.plot(log.steps["t"].to_numpy(), d * 1e3, ls=ls, lw=1, label=f"{name}: {o}")
        _distance_axis(a, d_min[two[0][0]], "distance per obstacle [mm]")
        _error_axis(b, two)
        save("two", fig, "Claim 3: two obstacles at once")
    fold = [(n, logs[n]) for n in ("fold-free", "fold-self-collision") if n in logs]
    if fold:
        fig, (a, b) = _figure(2)
        dself = {r["run"]: r["dself_min"] for r in data.table.iter_rows(named=True)}
        for name, _log in fold:
            s = data.self_series[name]
            a.plot(s.t, s.d * 1e3, lw=1, label=f"{name} (min over the self pairs)")
        a.axhline(dself[fold[-1][0]] * 1e3, color="tab:red", ls="--", lw=1, label="dself_min")
        a.axhline(0.0, color="k", lw=0.8)
        a.set_ylabel("self distance [mm]")
        a.legend(loc="best", fontsize=8)
        _error_axis(b, fold)
        save("fold", fig, "Claim 4: a path that folds the arm onto itself")
    limits = limits_figure(logs, out_dir)
    if limits is not None:
        out["limits"] = limits
    return out


# ------------------------------------------------------------------ the report
def _cost_rows(ref: dict[str, Any] | None, cost: pl.DataFrame) -> list[list[str]]:
    """Rows of the cost table: the reference run, then every other run against it."""
    rows = []
    if ref is not None and cost.height:
        rows.append([ref["run"], f"{ref['compute_us_mean']:.1f}",
                     f"{ref['compute_us_mean_unpreempted']:.1f}",
                     f"{ref['compute_us_median']:.1f}", "1", "1", "—", "reference"])  # fmt: skip
    for c in cost.iter_rows(named=True):
        rows.append([c["run"], f"{c['compute_us_mean']:.1f}",
                     f"{c['compute_us_mean_unpreempted']:.1f}", f"{c['compute_us_median']:.1f}",
                     f"{c['ratio']:.2f}", f"{c['ratio_median']:.2f}", f"{c['limit']:g}",
                     "yes" if c["ok"] else "**no**"])  # fmt: skip
    return rows


def beyond_report(mcaps: Sequence[Path], out_md: Path) -> list[Claim]:
    """Write the report of ``mcaps`` to ``out_md`` (figures next to it); return the claims.

    Raises:
        RunLogError: A file is not a baornn run log.
    """
    from baornn_cli.analysis.report import render_tables

    out_md = Path(out_md)
    out_md.parent.mkdir(parents=True, exist_ok=True)
    data = beyond_table(mcaps)
    accel = accel_limit_of(data.logs.get(ACCEL_RUN))
    claims = [
        *check_claims(data.table, data.obstacles),
        limits_claim(data.table, accel),
        oriented_claim(data.table),
    ]
    cost, cost_table = check_cost(data.table)
    figures = write_figures(data, out_md.parent)
    t = data.table
    statuses = run_statuses(t)
    runs = markdown_table(
        ["run", "world"],
        [[f"`{r}`", RUNS.get(r, "—")] for r in t["run"].to_list()],
    )
    obstacle_rows = [
        [o["run"], o["obstacle"], mm(o["min_distance_m"]), f"{o['t_s']:.2f}", o["link"] or "—"]
        for o in data.obstacles.iter_rows(named=True)
    ]
    self_rows = [
        [
            r["run"],
            "on" if r["self_collision"] else "off",
            mm(r["self_min_distance_m"]),
            (r["self_pair"] or "—").replace("|", "\\|"),  # a table cell
            "—" if r["t_self_min_s"] is None else f"{r['t_self_min_s']:.2f}",
            mm(r["self_min_logged_m"]),
        ]
        for r in t.iter_rows(named=True)
    ]
    cost_rows = _cost_rows(row_of(t, DEFAULT_RUN), cost_table)
    fig_lines = [f"![claim {k}]({p.name})" for k, p in figures.items()]
    text = "\n".join(
        [
            "# Worlds beyond the paper",
            "",
            f"Runs ({len(mcaps)}): {statuses}. Configs: `experiments/beyond/<run>.yaml`; "
            "figures: `<run>.png` (`baornn plot`) and one per claim below.",
            "",
            runs,
            "",
            "## Claims",
            "",
            render_claims(claims),
            "",
            f"Criteria: *tracked* = settles in the 3 mm band within {CONVERGE_WITHIN_S:g} s, "
            f"RMS after that ≤ {TRACKED_RMS_MAX_M * 1e3:g} mm; *blocked* = error above "
            f"{BLOCKED_ERROR_MIN_M * 1e3:g} mm after t = {CONVERGE_WITHIN_S:g} s. Self "
            f"distances: the minimum over the `--self-collision` pairs, recomputed from the "
            f"logged q on every {SELF_STRIDE}th step (both fold runs alike).",
            "",
            *fig_lines,
            "",
            "## Cost of a control step",
            "",
            render_claims([cost]),
            "",
            "`compute_us` per step (step 0 excluded) as `make beyond` ran them (two at a time "
            "with `-j2`, sharing the machine; `make bench` measures side by side). *mean w/o "
            f"preempted*: without the steps above {PREEMPTED_FACTOR:g}× the run's median "
            "(the process descheduled); the ratios are to the first row.",
            "",
            markdown_table(
                [
                    "run",
                    "mean [µs]",
                    "mean w/o preempted [µs]",
                    "median [µs]",
                    "ratio",
                    "ratio of medians",
                    "limit",
                    "within",
                ],
                cost_rows,
            ),
            "",
            "## Distance to each obstacle",
            "",
            markdown_table(["run", "obstacle", "min distance", "t [s]", "link"], obstacle_rows),
            "",
            "## Self distance",
            "",
            markdown_table(
                ["run", "self_collision", "min (recomputed)", "pair", "t [s]", "min (logged)"],
                self_rows,
            ),
            "",
            "## Report tables (`baornn report --format markdown`)",
            "",
            render_tables(data.report, data.links, "markdown", 0.003),
        ]
    )
    out_md.write_text(text + "\n", encoding="utf-8")
    return [*claims, cost]
