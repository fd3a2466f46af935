"""Sweep results: one row per run, and a summary over seeds with 95 % intervals.

A results row is the run's name and parameters, then every metric of ``baornn report``
(``analysis.report_keys.JSON_KEYS``, computed from the run's MCAP), then ``wall_s``, ``error``
and ``mcap``. Parameters come from the run config (so a failed run, with no MCAP,
still has them): the report's ``trajectory`` (file stem or built-in name),
``controller``, ``Lambda``, ``d_min``, ``c1``, ``c2``, ``Ts``, ``seed``, plus one column
per other grid key (named by its run-file key, e.g. ``beta``). A parameter the grid
varies keeps the name the sweep file gives it: grid ``lambda`` is the column ``lambda``
(not ``Lambda``), grid ``traj`` the column ``traj`` (see :func:`column_names`; ``baornn
report --group-by lambda`` takes the same name).

The summary groups the complete runs of each grid cell (every parameter but the
seed): ``n_runs``, ``n_complete``, ``n_failed``, and for every numeric metric ``<m>_mean``,
``<m>_std`` (sample std) and the 95 % interval of the mean, ``<m>_ci95_low`` /
``<m>_ci95_high`` = mean ∓ t(0.975, n−1) · std / √n (Student t over the n complete seeds
where the metric is defined; null for n < 2).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import polars as pl

from baornn_cli.analysis.report_keys import JSON_KEYS
from baornn_cli.runlog.runparams import PARAM_COLUMNS, RUN_KEY_OF_PARAM, run_params
from baornn_cli.sweep.spec import SweepPoint, SweepSpec, name_part

TIMING_COLUMNS = ("wall_s", "compute_us_median", "compute_us_p99")
"""Columns that measure wall time: the only ones that differ between reruns of a sweep."""

_TAIL = {"wall_s": pl.Float64, "error": pl.String, "mcap": pl.String}


def column_names(spec: SweepSpec) -> dict[str, str]:
    """Return report parameter -> its column in the sweep's tables.

    The grid key if the grid varies the parameter (``Lambda`` -> ``lambda``), else the
    report's name.
    """
    return {col: key if key in spec.grid else col for col, key in RUN_KEY_OF_PARAM.items()}


def param_column(table: pl.DataFrame, param: str) -> str:
    """Return the column of report parameter ``param`` (e.g. ``Lambda``) in a sweep table."""
    key = RUN_KEY_OF_PARAM[param]
    return key if param not in table.columns and key in table.columns else param


def extra_keys(spec: SweepSpec) -> list[str]:
    """Grid keys that are not report parameters (each gets its own results column)."""
    return [k for k in spec.grid if k not in RUN_KEY_OF_PARAM.values()]


def _extra_dtype(values: Sequence[Any]) -> Any:
    if all(isinstance(v, bool) for v in values):
        return pl.Boolean
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return pl.Int64
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return pl.Float64
    return pl.String


def results_schema(spec: SweepSpec) -> dict[str, Any]:
    """Column name -> polars dtype of the sweep's results table, in column order.

    Parameters by their report names, as rows carry them; :func:`results_table` renames
    the grid's (:func:`column_names`).
    """
    schema: dict[str, Any] = {k: JSON_KEYS[k][0] for k in ("run", *PARAM_COLUMNS)}
    for key in extra_keys(spec):
        schema[key] = _extra_dtype(spec.grid[key])
    schema.update({k: spec_[0] for k, spec_ in JSON_KEYS.items() if k not in schema})
    schema.update(_TAIL)
    return schema


def _cast(value: Any, dtype: Any) -> Any:
    """Return ``value`` as a python value of ``dtype``, or None if it is not one."""
    if value is None:
        return None
    try:
        if dtype == pl.Float64:
            return None if isinstance(value, bool) else float(value)
        if dtype == pl.Int64:
            return None if isinstance(value, bool) else int(value)
        if dtype == pl.Boolean:
            return value if isinstance(value, bool) else None
    except (TypeError, ValueError):
        return None
    return value if isinstance(value, str) else name_part(value)


def param_row(point: SweepPoint, spec_extra: Sequence[str]) -> dict[str, Any]:
    """Return the run name and parameter columns of one point (from its config)."""
    if point.config is not None:
        params = run_params({"config": point.config.to_dict()})
    else:  # an invalid grid cell: take what the file says, where it has the right type
        defaults = run_params({"config": {"controller": "baornn", "seed": 0}})
        params = {**defaults}
        for col, key in RUN_KEY_OF_PARAM.items():
            if key in point.values:
                params[col] = _cast(point.values[key], JSON_KEYS[col][0])
    traj = params.get("trajectory")
    if traj is None and "traj" in point.values:
        traj = str(point.values["traj"])
    if traj is not None:
        params["trajectory"] = name_part(traj)
    row: dict[str, Any] = {"run": point.name, **params}
    for key in spec_extra:
        row[key] = point.values.get(key)
    return row


def metric_row(report_row: Mapping[str, Any], wall_s: float | None) -> dict[str, Any]:
    """Return the metric columns of a run from its ``report.run_row`` (parameters dropped)."""
    row = {k: v for k, v in report_row.items() if k != "run" and k not in PARAM_COLUMNS}
    row["wall_s"] = wall_s
    return row


def results_table(rows: Sequence[Mapping[str, Any]], spec: SweepSpec) -> pl.DataFrame:
    """Return the results table of the rows (one per run, any order), sorted by run index.

    Args:
        rows: Each has the ``results_schema`` columns it knows, plus ``index``.
        spec: The sweep (for the extra grid columns and their dtypes).
    """
    schema = results_schema(spec)
    ordered = sorted(rows, key=lambda r: int(r["index"]))
    data = [{k: _cast(r.get(k), dt) for k, dt in schema.items()} for r in ordered]
    renamed = {k: v for k, v in column_names(spec).items() if k != v}
    return pl.DataFrame(data, schema=schema, orient="row").rename(renamed)


def group_columns(results: pl.DataFrame) -> list[str]:
    """Columns that identify a grid cell: the parameters and extra grid keys, not the seed."""
    metric_start = results.columns.index("status")
    return [c for c in results.columns[:metric_start] if c not in ("run", "seed")]


def metric_columns(results: pl.DataFrame) -> list[str]:
    """Numeric metric columns (everything numeric after the parameters)."""
    start = results.columns.index("status")
    return [
        c for c in results.columns[start:] if results.schema[c].is_numeric() and c != "settle_tol_m"
    ]


def t_quantile(p: float, dof: int) -> float:
    """Quantile ``p`` of Student's t distribution with ``dof`` degrees of freedom."""
    from scipy.stats import t

    return float(t.ppf(p, dof))


def summarize(results: pl.DataFrame) -> pl.DataFrame:
    """Return the summary over seeds of a results table (see the module docstring)."""
    keys = group_columns(results)
    metrics = metric_columns(results)
    ok = pl.col("status") == "complete"
    aggs: list[pl.Expr] = [
        pl.len().alias("n_runs"),
        ok.sum().cast(pl.Int64).alias("n_complete"),
        (pl.col("status") == "failed").sum().cast(pl.Int64).alias("n_failed"),
    ]
    for m in metrics:
        x = pl.col(m).cast(pl.Float64).filter(ok)
        aggs += [x.mean().alias(f"{m}_mean"), x.std().alias(f"{m}_std"), x.count().alias(f"_{m}_n")]
    grouped = results.group_by(keys, maintain_order=True).agg(aggs)
    out = grouped.select([*keys, "n_runs", "n_complete", "n_failed"])
    cols: list[pl.Series] = []
    for m in metrics:
        mean, std, n = grouped[f"{m}_mean"], grouped[f"{m}_std"], grouped[f"_{m}_n"]
        lo: list[float | None] = []
        hi: list[float | None] = []
        for mu, s, k in zip(mean.to_list(), std.to_list(), n.to_list(), strict=True):
            if k is None or k < 2 or mu is None or s is None:
                lo.append(None)
                hi.append(None)
                continue
            half = t_quantile(0.975, k - 1) * s / math.sqrt(k)
            lo.append(mu - half)
            hi.append(mu + half)
        cols += [
            mean,
            std,
            pl.Series(f"{m}_ci95_low", lo, dtype=pl.Float64),
            pl.Series(f"{m}_ci95_high", hi, dtype=pl.Float64),
        ]
    return out.with_columns(cols)


def write_tables(results: pl.DataFrame, summary: pl.DataFrame, out: Path) -> dict[str, Path]:
    """Write ``results`` and ``summary`` as parquet and CSV into ``out``; return the paths."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "results_parquet": out / "results.parquet",
        "results_csv": out / "results.csv",
        "summary_parquet": out / "summary.parquet",
        "summary_csv": out / "summary.csv",
    }
    for key, frame in (("results", results), ("summary", summary)):
        frame.write_parquet(paths[f"{key}_parquet"])
        frame.write_csv(paths[f"{key}_csv"])
    return paths
