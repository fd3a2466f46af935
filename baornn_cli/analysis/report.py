"""Render the run report (``report.py`` tables) as text: rich table, markdown, CSV, JSON.

``render_report`` is the body of ``baornn report``; it returns a string and
prints nothing. ``JSON_KEYS`` documents every key of the JSON report (and every
column of the CSV), and is the stable contract scripts rely on.
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import polars as pl

from baornn_cli.runlog.runparams import param_of_key, run_config

FORMATS = ("table", "markdown", "csv", "json")
"""Allowed values of ``fmt``."""

JSON_SCHEMA = "baornn.report/1"
"""Value of the JSON report's ``schema`` key; bumped on any incompatible change."""

# key: (polars dtype, unit, section, description). Order = CSV column order.
JSON_KEYS: dict[str, tuple[Any, str, str, str]] = {
    "run": (pl.String, "", "run", "run name: the MCAP file name without extension"),
    "trajectory": (pl.String, "", "run", "trajectory of the run (config `traj`)"),
    "controller": (pl.String, "", "run", "controller name (config `controller`)"),
    "Lambda": (pl.Float64, "", "run", "obstacle-penalty weight Lambda (config `lambda`)"),
    "d_min": (pl.Float64, "m", "run", "distance constraint d_min (config `dmin`)"),
    "c1": (pl.Float64, "", "run", "antenna gain c1"),
    "c2": (pl.Float64, "", "run", "step-size ratio c2"),
    "Ts": (pl.Float64, "s", "run", "control period"),
    "seed": (pl.Int64, "", "run", "random seed"),
    "status": (
        pl.String,
        "",
        "run",
        "file status: complete, interrupted, failed or truncated (torn file or no result record)",
    ),
    "steps": (pl.Int64, "", "run", "number of /baornn/step messages read"),
    "duration_s": (pl.Float64, "s", "run", "sim time of the last step"),
    "accepted_fraction": (pl.Float64, "", "run", "fraction of steps whose candidate was accepted"),
    "objective_increases": (
        pl.Int64,
        "",
        "run",
        "steps whose objective exceeds the previous step's (0 for a "
        "fixed reference: Theorem 1; a moving reference raises g)",
    ),
    "compute_us_median": (pl.Float64, "µs", "run", "median wall time of a control step"),
    "compute_us_p99": (pl.Float64, "µs", "run", "99th percentile of the control-step wall time"),
    "error_rms_m": (pl.Float64, "m", "tracking", "RMS of error = ‖x_ref − x_ee‖ over all steps"),
    "error_mean_m": (pl.Float64, "m", "tracking", "mean error over all steps"),
    "error_median_m": (pl.Float64, "m", "tracking", "median error over all steps"),
    "error_max_m": (pl.Float64, "m", "tracking", "maximum error over all steps"),
    "error_rms_x_m": (pl.Float64, "m", "tracking", "RMS of the x component of x_ref - x_ee"),
    "error_rms_y_m": (pl.Float64, "m", "tracking", "RMS of the y component of x_ref - x_ee"),
    "error_rms_z_m": (pl.Float64, "m", "tracking", "RMS of the z component of x_ref - x_ee"),
    "error_final_m": (pl.Float64, "m", "tracking", "error at the last step"),
    "settle_tol_m": (pl.Float64, "m", "tracking", "convergence band used (--settle-tol)"),
    "t_converge_s": (
        pl.Float64,
        "s",
        "tracking",
        "sim time from which error <= settle_tol at every later step; "
        "null if the last step is outside the band",
    ),
    "settled_steps": (pl.Int64, "", "tracking", "number of steps from t_converge_s on"),
    "settled_error_rms_m": (pl.Float64, "m", "tracking", "RMS error over the settled steps"),
    "settled_error_mean_m": (pl.Float64, "m", "tracking", "mean error over the settled steps"),
    "settled_error_median_m": (pl.Float64, "m", "tracking", "median error, settled steps"),
    "settled_error_max_m": (pl.Float64, "m", "tracking", "max error over the settled steps"),
    "settled_error_rms_x_m": (pl.Float64, "m", "tracking", "per-axis RMS (x), settled steps"),
    "settled_error_rms_y_m": (pl.Float64, "m", "tracking", "per-axis RMS (y), settled steps"),
    "settled_error_rms_z_m": (pl.Float64, "m", "tracking", "per-axis RMS (z), settled steps"),
    "late_error_rms_m": (
        pl.Float64,
        "m",
        "tracking",
        "RMS error over the second half of the run (t >= t_end / 2)",
    ),
    "late_error_max_m": (pl.Float64, "m", "tracking", "max error over the second half of the run"),
    "min_distance_m": (
        pl.Float64,
        "m",
        "distance",
        "smallest min_distance over the run (<= 0: penetration)",
    ),
    "t_min_distance_s": (pl.Float64, "s", "distance", "sim time of that minimum"),
    "min_distance_link": (pl.String, "", "distance", "collision link closest at that time"),
    "steps_below_dmin": (pl.Int64, "", "distance", "steps with min_distance < d_min"),
    "time_below_dmin_s": (pl.Float64, "s", "distance", "steps_below_dmin × Ts"),
    "fraction_below_dmin": (pl.Float64, "", "distance", "steps_below_dmin / steps"),
    "collision_steps": (pl.Int64, "", "distance", "steps with min_distance <= 0"),
    "time_in_collision_s": (pl.Float64, "s", "distance", "collision_steps × Ts"),
    "fraction_in_collision": (pl.Float64, "", "distance", "collision_steps / steps"),
    "collision_episodes": (
        pl.Int64,
        "",
        "distance",
        "maximal runs of consecutive steps with min_distance <= 0",
    ),
    "self_min_distance_m": (
        pl.Float64,
        "m",
        "distance",
        "smallest self_distance over the run (minimum over the self-collision link pairs); "
        "null with self-collision off",
    ),
    "joint_limit_margin": (
        pl.Float64,
        "rad or m",
        "distance",
        "min over steps and joints of min(q - lower, upper - q); "
        "< 0: limit exceeded; null if the log has no joint limits",
    ),
    "joint_limit_joint": (pl.String, "", "distance", "joint of that closest approach"),
    "t_joint_limit_s": (pl.Float64, "s", "distance", "sim time of that closest approach"),
}
"""Every key of a JSON report run object: (dtype, unit, section, description).

The JSON report is ``{"schema": JSON_SCHEMA, "settle_tol_m": float,
"runs": [run, ...]}`` where each ``run`` has exactly the keys above plus
``"link_min_distance"``: a list of ``{"link": str, "min_distance_m": float,
"t_s": float}`` (per collision link, in ``link_distances`` order: the
link's smallest distance over the run and when) and ``"obstacle_min_distance"``: a list
of ``{"obstacle": str, "min_distance_m": float, "t_s": float, "link": str | null}`` (per
obstacle, in metadata ``obstacle_names`` order: its smallest distance to any link over
the run, when, and the link closest to it then; null if that is not in the log). With
``group_by`` it is
``{"schema", "settle_tol_m", "group_by": [keys], "groups": [group, ...]}`` where
each group has the ``group_by`` keys, ``n_runs`` and ``<key>_mean`` /
``<key>_std`` for every numeric key above. Missing values are ``null``; floats
are never NaN or infinite in JSON (they become ``null``).
"""

_SECTIONS = (
    ("tracking", "Tracking error"),
    ("distance", "Clearance and joint limits"),
    ("run", "Run"),
)


def _label(key: str) -> str:
    """Return a display label with the display unit (lengths are shown in mm)."""
    unit = JSON_KEYS[key][1] if key in JSON_KEYS else ""
    base = key.removesuffix("_m").removesuffix("_s").replace("_", " ")
    shown = {"m": "mm", "rad or m": "rad or m"}.get(unit, unit)
    return f"{base} [{shown}]" if shown else base


def _fmt(key: str, v: Any) -> str:
    """Return one cell: lengths in mm, floats to 4 significant digits."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, float):
        if JSON_KEYS.get(key, ("", ""))[1] == "m":
            v *= 1e3
        return f"{v:.0f}" if abs(v) >= 1e4 else f"{v:.4g}"
    return str(v)


def _clean(v: Any) -> Any:
    """Return v with non-finite floats as None (JSON has no NaN)."""
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _rows_for(table: pl.DataFrame, section: str | None) -> list[tuple[str, list[str]]]:
    """Return (label, cells per run) for the keys of ``section`` (None: all columns)."""
    keys = [
        k for k in table.columns if section is None or JSON_KEYS.get(k, ("",) * 3)[2] == section
    ]
    out: list[tuple[str, list[str]]] = []
    for k in keys:
        if k == "run":
            continue
        cells = []
        for r in table.iter_rows(named=True):
            mean_std = k.endswith("_mean") and k.removesuffix("_mean") + "_std" in table.columns
            if mean_std:
                base = k.removesuffix("_mean")
                m, s = _fmt(base, r[k]), _fmt(base, r[base + "_std"])
                cells.append(f"{m} ± {s}")
            elif not k.endswith("_std") or k.removesuffix("_std") + "_mean" not in table.columns:
                cells.append(_fmt(k, r[k]))
        if cells:
            label = _label(k.removesuffix("_mean")) + (
                " (mean ± std)" if cells and "±" in cells[0] else ""
            )
            out.append((label, cells))
    return out


def _headers(table: pl.DataFrame, group_keys: Sequence[str]) -> list[str]:
    """Return one column header per run (or per group)."""
    if group_keys:
        return [
            ", ".join(f"{k}={_fmt('', r[k])}" for k in group_keys) + f" (n={r['n_runs']})"
            for r in table.iter_rows(named=True)
        ]
    return [str(r) for r in table["run"]]


def render_text(
    table: pl.DataFrame,
    links: pl.DataFrame,
    fmt: str,
    group_keys: Sequence[str] = (),
    obstacles: pl.DataFrame | None = None,
) -> str:
    """Return the report as a transposed rich table (``fmt="table"``) or markdown.

    Metrics are rows, runs (or groups) are columns, one block per section.
    """
    heads = _headers(table, group_keys)
    sections: list[tuple[str, list[tuple[str, list[str]]]]] = []
    if group_keys:
        skip = [c for c in table.columns if c in group_keys or c.startswith(("seed_", "settle_"))]
        sections.append(("Summary over runs", _rows_for(table.drop(skip), None)))
    else:
        sections += [(title, _rows_for(table, s)) for s, title in _SECTIONS]
        if links.height:
            runs = list(table["run"])
            by_link: dict[str, list[str]] = {}
            for r in links.iter_rows(named=True):
                cells = by_link.setdefault(f"min distance {r['link']} [mm]", ["—"] * len(runs))
                cells[runs.index(r["run"])] = _fmt("min_distance_m", r["min_distance_m"])
            sections.append(("Per-link minimum distance", list(by_link.items())))
        if obstacles is not None and obstacles.height:
            sections.append(("Per-obstacle minimum distance", _obstacle_rows(table, obstacles)))
    if fmt == "markdown":
        lines: list[str] = []
        for title, rows in sections:
            lines += [
                f"### {title}",
                "",
                "| metric | " + " | ".join(heads) + " |",
                "|---|" + "---:|" * len(heads),
            ]
            lines += ["| " + " | ".join([label, *cells]) + " |" for label, cells in rows]
            lines.append("")
        return "\n".join(lines)
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    buf = io.StringIO()
    console = Console(file=buf, width=max(100, 36 + 22 * len(heads)), color_system=None)
    for title, rows in sections:
        t = Table(title=title, title_justify="left")
        t.add_column("metric")
        for h in heads:
            t.add_column(escape(h), justify="right")
        for label, cells in rows:
            t.add_row(escape(label), *map(escape, cells))
        console.print(t)
    return buf.getvalue()


def _obstacle_rows(table: pl.DataFrame, obstacles: pl.DataFrame) -> list[tuple[str, list[str]]]:
    """Rows "min distance <obstacle> [mm]" and "... at [s] (link)" with one cell per run."""
    runs = list(table["run"])
    out: dict[str, list[str]] = {}
    for r in obstacles.iter_rows(named=True):
        if r["run"] not in runs:
            continue
        k = runs.index(r["run"])
        d = out.setdefault(f"min distance {r['obstacle']} [mm]", ["—"] * len(runs))
        d[k] = _fmt("min_distance_m", r["min_distance_m"])
        at = out.setdefault(f"  at [s] (closest link) {r['obstacle']}", ["—"] * len(runs))
        at[k] = f"{_fmt('t_s', r['t_s'])} ({r['link'] or '—'})"
    return list(out.items())


def render_tables(
    table: pl.DataFrame,
    links: pl.DataFrame,
    fmt: str,
    settle_tol: float,
    group_keys: Sequence[str] = (),
    obstacles: pl.DataFrame | None = None,
) -> str:
    """Return already computed report tables as text in format ``fmt`` (see FORMATS).

    ``obstacles``: the per-obstacle table (``metrics.obstacle_table``); None: none shown.
    """
    if fmt not in FORMATS:
        raise ValueError(f"format: {fmt!r} (allowed: {', '.join(FORMATS)})")
    if fmt in ("table", "markdown"):
        return render_text(table, links, fmt, group_keys, obstacles)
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
        doc["runs"] = rows
    return json.dumps(doc, indent=2, allow_nan=False) + "\n"


def render_report(
    paths: Sequence[Path],
    fmt: str = "table",
    settle_tol: float = 0.003,
    group_by: str | None = None,
) -> str:
    """Read run logs and return their report as text (the body of ``baornn report``).

    Args:
        paths: MCAP run logs, one report column (or JSON run) each.
        fmt: One of FORMATS.
        settle_tol: Convergence band [m] for ``t_converge_s`` and the settled statistics.
        group_by: Summarise runs sharing this column (e.g. ``Lambda``; ``config`` = every
            parameter but the seed) as mean ± std; None reports each run.

    Raises:
        RunLogError: A file is not an MCAP run log (from ``runlog.read_run``).
        ConfigError: ``fmt`` or ``group_by`` is not allowed.

    """
    from baornn_cli.analysis import metrics as report
    from baornn_cli.errors import ConfigError
    from baornn_cli.runlog.reader import read_run

    if fmt not in FORMATS:
        raise ConfigError(f"--format: {fmt!r} is not a format (allowed: {', '.join(FORMATS)})")
    logs = [read_run(Path(p)) for p in paths]
    names = _unique_names([Path(p) for p in paths])
    table = report.report_table(logs, names, settle_tol)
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
    return render_tables(table, links, fmt, settle_tol, keys, obstacles)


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


def json_keys_markdown() -> str:
    """Return the JSON report keys as a markdown table (key, type, unit, meaning) for docs."""
    lines = ["| key | type | unit | meaning |", "|---|---|---|---|"]
    for key, (dtype, unit, _section, text) in JSON_KEYS.items():
        kind = {pl.String: "string", pl.Int64: "integer", pl.Float64: "number"}.get(dtype, "?")
        lines.append(f"| `{key}` | {kind} | {unit} | {text} |")
    return "\n".join(lines) + "\n"
