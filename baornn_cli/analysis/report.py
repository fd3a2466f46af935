"""Render the run report (:mod:`baornn_cli.analysis.metrics` tables) as text.

``render_report`` is the body of ``baornn report``: it reads run logs and returns a string
(it prints nothing); ``render_tables`` turns already computed tables into one of
:data:`FORMATS`: a rich table or markdown (:mod:`baornn_cli.analysis.report_text`), CSV or
JSON. The JSON keys are documented in :mod:`baornn_cli.analysis.report_keys`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import polars as pl

from baornn_cli.analysis.report_keys import JSON_SCHEMA
from baornn_cli.analysis.report_text import render_text
from baornn_cli.runlog.runparams import param_of_key, run_config

__all__ = ["FORMATS", "render_report", "render_tables"]

FORMATS = ("table", "markdown", "csv", "json")
"""Allowed values of ``fmt``."""


def _clean(v: Any) -> Any:
    """Return v with non-finite floats as None (JSON has no NaN)."""
    return None if isinstance(v, float) and not math.isfinite(v) else v


def render_tables(
    table: pl.DataFrame,
    links: pl.DataFrame,
    fmt: str,
    settle_tol: float,
    group_keys: Sequence[str] = (),
    obstacles: pl.DataFrame | None = None,
    joints: pl.DataFrame | None = None,
) -> str:
    """Return already computed report tables as text in format ``fmt`` (see FORMATS).

    ``obstacles``: the per-obstacle table (``metrics.obstacle_table``); None: none shown.
    ``joints``: the per-joint motion table (``motion.joint_motion_table``); None: none shown.
    """
    if fmt not in FORMATS:
        raise ValueError(f"format: {fmt!r} (allowed: {', '.join(FORMATS)})")
    if fmt in ("table", "markdown"):
        return render_text(table, links, fmt, group_keys, obstacles, joints)
    if fmt == "csv":
        return table.write_csv()
    doc: dict[str, Any] = {"schema": JSON_SCHEMA, "settle_tol_m": settle_tol}
    rows = [{k: _clean(v) for k, v in r.items()} for r in table.iter_rows(named=True)]
    if group_keys:
        doc["group_by"] = list(group_keys)
        doc["groups"] = rows
    else:
        for r in rows:
            r["link_min_distance"] = [
                {k: _clean(v) for k, v in lr.items() if k != "run"}
                for lr in links.filter(pl.col("run") == r["run"]).iter_rows(named=True)
            ]
            mine = () if obstacles is None else obstacles.filter(pl.col("run") == r["run"])
            r["obstacle_min_distance"] = [
                {k: _clean(v) for k, v in orow.items() if k != "run"}
                for orow in (mine.iter_rows(named=True) if isinstance(mine, pl.DataFrame) else ())
            ]
            if joints is not None:
                r["joint_motion"] = [
                    {k: _clean(v) for k, v in j.items() if k != "run"}
                    for j in joints.filter(pl.col("run") == r["run"]).iter_rows(named=True)
                ]
        doc["runs"] = rows
    return json.dumps(doc, indent=2, allow_nan=False) + "\n"


def render_report(
    paths: Sequence[Path],
    fmt: str = "table",
    settle_tol: float = 0.003,
    group_by: str | None = None,
    settle_tol_deg: float = 1.0,
) -> str:
    """Read run logs and return their report as text (the body of ``baornn report``).

    Args:
        paths: MCAP run logs, one report column (or JSON run) each.
        fmt: One of FORMATS.
        settle_tol: Convergence band [m] for ``t_converge_s`` and the settled statistics.
        group_by: Summarise runs sharing this column (e.g. ``Lambda``; ``config`` = every
            parameter but the seed) as mean ± std; None reports each run.
        settle_tol_deg: Orientation band [degrees] that convergence also needs in a run
            with an orientation task.

    Raises:
        RunLogError: A file is not an MCAP run log (from ``runlog.read_run``).
        ConfigError: ``fmt`` or ``group_by`` is not allowed.

    """
    from baornn_cli.analysis import metrics as report
    from baornn_cli.analysis.motion import joint_motion_table
    from baornn_cli.errors import ConfigError
    from baornn_cli.runlog.reader import read_run

    if fmt not in FORMATS:
        raise ConfigError(f"--format: {fmt!r} is not a format (allowed: {', '.join(FORMATS)})")
    logs = [read_run(Path(p)) for p in paths]
    names = _unique_names([Path(p) for p in paths])
    table = report.report_table(logs, names, settle_tol, settle_tol_deg)
    links = report.link_table(logs, names)
    obstacles = report.obstacle_table(logs, names)
    keys: list[str] = []
    if group_by is not None:
        table = _group_column(table, logs, group_by)
        allowed = [report.GROUP_CONFIG, *[c for c in table.columns if c != "run"]]
        if group_by not in allowed:
            run_keys = sorted({k for log in logs for k in run_config(log.meta)})
            raise ConfigError(
                f"--group-by: {group_by!r} is not a column or run-file key of these logs "
                f"(allowed: {', '.join(allowed)}; or a run-file key: {', '.join(run_keys)})"
            )
        table = report.group_runs(table, group_by)
        keys = (
            [c for c in report.PARAM_COLUMNS if c != "seed"]
            if group_by == report.GROUP_CONFIG
            else [group_by]
        )
    joints = joint_motion_table(logs, names)
    return render_tables(table, links, fmt, settle_tol, keys, obstacles, joints)


def _group_column(table: pl.DataFrame, logs: Sequence[Any], key: str) -> pl.DataFrame:
    """Give ``table`` a column ``key`` when ``key`` is a run-file key (``--group-by lambda``).

    Sweeps name a grid parameter by its run-file key (``lambda``, not ``Lambda``), so
    ``--group-by`` takes those too: a report parameter is renamed (``Lambda`` -> ``lambda``),
    any other key (``beta``, ``engine``, ...) is read from each log's config. Columns of the
    report and unknown keys leave the table as it is.
    """
    from baornn_cli.analysis.metrics import GROUP_CONFIG

    if key == GROUP_CONFIG or key in table.columns:
        return table
    param = param_of_key(key)
    if param is not None and param in table.columns:
        return table.rename({param: key})
    configs = [run_config(log.meta) for log in logs]
    if not any(key in c for c in configs):
        return table
    values = [c.get(key) for c in configs]
    given = [v for v in values if v is not None]
    if given and all(isinstance(v, bool) for v in given):
        return table.with_columns(pl.Series(key, values, dtype=pl.Boolean))
    if given and all(isinstance(v, int | float) and not isinstance(v, bool) for v in given):
        return table.with_columns(pl.Series(key, values, dtype=pl.Float64))
    text = [v if v is None or isinstance(v, str) else json.dumps(v) for v in values]
    return table.with_columns(pl.Series(key, text, dtype=pl.String))


def _unique_names(paths: Sequence[Path]) -> list[str]:
    """Return file stems, disambiguated with the parent directory when they repeat."""
    stems = [p.stem for p in paths]
    return [f"{p.parent.name}/{p.stem}" if stems.count(p.stem) > 1 else p.stem for p in paths]
