"""Run-log metrics as polars tables: one row per run (returned, never printed).

:func:`report_table` is the body of ``baornn report``'s numbers: every metric of
:mod:`baornn_cli.analysis.per_run` per run, with the columns of
:data:`~baornn_cli.analysis.report_keys.JSON_KEYS`; :func:`link_table` and
:func:`obstacle_table` are the per-link and per-obstacle minimum distances, and
:func:`group_runs` summarises runs over seeds. Rendering to text lives in
:mod:`baornn_cli.analysis.report`. The per-run metrics and step helpers are re-exported
here, so ``metrics`` is the one import for the report's numbers.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.arm_metrics import arm_metrics, task_count, task_metrics
from baornn_cli.analysis.motion import motion_metrics
from baornn_cli.analysis.orientation_metrics import DEFAULT_SETTLE_TOL_DEG
from baornn_cli.analysis.per_run import (
    DEFAULT_SETTLE_TOL,
    distance_metrics,
    joint_limit_metrics,
    objective_increases,
    objective_values,
    run_metrics,
    tracking_metrics,
)
from baornn_cli.analysis.report_keys import JSON_KEYS, task_columns
from baornn_cli.analysis.steps import (
    RunLogLike,
    episodes,
    list_array,
    list_width,
    obstacle_names,
    settle_index,
    step_period,
)
from baornn_cli.runlog.runparams import PARAM_COLUMNS, run_params

__all__ = [
    "DEFAULT_SETTLE_TOL",
    "GROUP_CONFIG",
    "PARAM_COLUMNS",
    "RunLogLike",
    "distance_metrics",
    "episodes",
    "group_runs",
    "joint_limit_metrics",
    "link_table",
    "list_width",
    "objective_increases",
    "objective_values",
    "obstacle_table",
    "report_table",
    "run_metrics",
    "run_row",
    "settle_index",
    "step_period",
    "tracking_metrics",
]


def run_row(
    log: RunLogLike,
    name: str,
    settle_tol: float = DEFAULT_SETTLE_TOL,
    settle_tol_deg: float = DEFAULT_SETTLE_TOL_DEG,
) -> dict[str, Any]:
    """Return every metric of one run as one flat dict (the JSON report's run object)."""
    row: dict[str, Any] = {"run": name}
    row.update(run_params(log.meta))
    row.update(run_metrics(log))
    row.update(tracking_metrics(log, settle_tol, settle_tol_deg))
    row.update(distance_metrics(log))
    row.update(motion_metrics(log))
    row.update(arm_metrics(log, row.get("d_min")))
    row.update(task_metrics(log, settle_tol))
    return row


def report_table(
    logs: Sequence[RunLogLike],
    names: Sequence[str],
    settle_tol: float = DEFAULT_SETTLE_TOL,
    settle_tol_deg: float = DEFAULT_SETTLE_TOL_DEG,
) -> pl.DataFrame:
    """Return one row per run with every metric.

    Columns: ``JSON_KEYS``, then the per-task ``TASK_KEYS`` of the most tasks a log has.
    """
    rows = [
        run_row(log, name, settle_tol, settle_tol_deg)
        for log, name in zip(logs, names, strict=True)
    ]
    schema = {k: spec[0] for k, spec in JSON_KEYS.items()}
    schema.update(task_columns(max((task_count(log) for log in logs), default=0)))
    return pl.DataFrame(rows, schema=schema, orient="row")


def link_table(logs: Sequence[RunLogLike], names: Sequence[str]) -> pl.DataFrame:
    """Return the per-link minimum distance, long format: run, link, min_distance_m, t_s."""
    rows: list[dict[str, Any]] = []
    for log, name in zip(logs, names, strict=True):
        ld = list_array(log.steps, "link_distances")
        if ld.shape[0] == 0:
            continue
        t = log.steps["t"].to_numpy()
        links = list(log.meta.get("link_names") or [])
        for j in range(ld.shape[1]):
            i = int(np.argmin(ld[:, j]))
            link = links[j] if j < len(links) else str(j)
            rows.append(
                {"run": name, "link": link, "min_distance_m": float(ld[i, j]), "t_s": float(t[i])}
            )
    schema = {"run": pl.String, "link": pl.String, "min_distance_m": pl.Float64, "t_s": pl.Float64}
    return pl.DataFrame(rows, schema=schema, orient="row")


def obstacle_table(logs: Sequence[RunLogLike], names: Sequence[str]) -> pl.DataFrame:
    """Return the per-obstacle minimum distance, long format (run, obstacle, ..., link).

    Columns run, obstacle, min_distance_m, t_s, link. Per obstacle (metadata
    ``obstacle_names`` order): the smallest logged ``obstacle_distances`` entry over the
    run, its sim time (the first step if tied) and the link closest to it then: the link
    whose logged distance equals it (its nearest obstacle is this one), None if every link
    is nearer to another obstacle at that step.
    """
    rows: list[dict[str, Any]] = []
    for log, name in zip(logs, names, strict=True):
        steps = log.steps
        if "obstacle_distances" not in steps.columns or steps.height == 0:
            continue
        od = list_array(steps, "obstacle_distances")
        ld = list_array(steps, "link_distances")
        t = steps["t"].to_numpy()
        obstacles = obstacle_names(log.meta) or []
        links = list(log.meta.get("link_names") or [])
        for o in range(od.shape[1]):
            i = int(np.argmin(od[:, o]))
            d = float(od[i, o])
            match = np.flatnonzero(ld[i] == d) if ld.shape[1] else np.zeros(0, int)
            j = int(match[0]) if match.size else -1
            rows.append({
                "run": name,
                "obstacle": obstacles[o] if o < len(obstacles) else str(o),
                "min_distance_m": d,
                "t_s": float(t[i]),
                "link": None if j < 0 else (links[j] if j < len(links) else str(j)),
            })  # fmt: skip
    schema = {"run": pl.String, "obstacle": pl.String, "min_distance_m": pl.Float64,
              "t_s": pl.Float64, "link": pl.String}  # fmt: skip
    return pl.DataFrame(rows, schema=schema, orient="row")


GROUP_CONFIG = "config"
"""``group_by`` value meaning: every parameter except the seed."""


def group_runs(table: pl.DataFrame, by: str | Sequence[str]) -> pl.DataFrame:
    """Summarise runs sharing ``by`` (e.g. the same config over seeds): mean and std.

    Args:
        table: The output of ``report_table``.
        by: Column name(s) to group on; ``"config"`` means every parameter but the seed.

    Returns:
        One row per group: the ``by`` columns, ``n_runs``, and ``<col>_mean`` /
        ``<col>_std`` (sample std, null for a single run) for every numeric column.

    Raises:
        KeyError: If a ``by`` column is not in the table.

    """
    keys = (
        [c for c in PARAM_COLUMNS if c != "seed"]
        if by == GROUP_CONFIG
        else ([by] if isinstance(by, str) else list(by))
    )
    missing = [k for k in keys if k not in table.columns]
    if missing:
        raise KeyError(", ".join(missing))
    numeric = [c for c, dt in table.schema.items() if dt.is_numeric() and c not in keys]
    aggs: list[pl.Expr] = [pl.len().alias("n_runs")]
    for c in numeric:
        aggs += [pl.col(c).mean().alias(f"{c}_mean"), pl.col(c).std().alias(f"{c}_std")]
    return table.group_by(keys, maintain_order=True).agg(aggs)
