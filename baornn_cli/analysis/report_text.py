"""Render report tables as human-readable text: a transposed rich table or markdown.

Metrics are rows and runs (or groups) columns, one block per section of
:data:`~baornn_cli.analysis.report_keys.JSON_KEYS`; lengths are shown in mm.
:func:`baornn_cli.analysis.report.render_tables` calls this for ``table`` and ``markdown``.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from typing import Any

import polars as pl

from baornn_cli.analysis.report_keys import key_spec

__all__ = ["markdown_table", "render_text"]

_SECTIONS = (
    ("tracking", "Tracking error"),
    ("orientation", "Orientation error"),  # shown only for runs with an orientation task
    ("tasks", "Tracking error per task"),
    ("distance", "Clearance and joint limits"),
    ("motion", "Joint motion (against the URDF's velocity limits)"),
    ("run", "Run"),
)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Return a plain markdown table (left-aligned columns, no trailing newline)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _label(key: str) -> str:
    """Return a display label with the display unit (lengths are shown in mm)."""
    unit = (key_spec(key) or ("", ""))[1]
    for unit_suffix in ("_rad_s3", "_rad_s2", "_rad_s"):  # joint rates: the unit is shown
        key = key.removesuffix(unit_suffix)
    base = key.removesuffix("_m").removesuffix("_s").removesuffix("_deg").replace("_", " ")
    shown = {"m": "mm", "rad or m": "rad or m"}.get(unit, unit)
    return f"{base} [{shown}]" if shown else base


def _fmt(key: str, v: Any) -> str:
    """Return one cell: lengths in mm, floats to 4 significant digits."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, float):
        if (key_spec(key) or ("", ""))[1] == "m":
            v *= 1e3
        return f"{v:.0f}" if abs(v) >= 1e4 else f"{v:.4g}"
    return str(v)


def _rows_for(table: pl.DataFrame, section: str | None) -> list[tuple[str, list[str]]]:
    """Return (label, cells per run) for the keys of ``section`` (None: all columns)."""
    keys = [k for k in table.columns if section is None or (key_spec(k) or ("",) * 3)[2] == section]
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
    joints: pl.DataFrame | None = None,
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
        sections += [
            (title, _rows_for(table, s))
            for s, title in _SECTIONS
            if s != "orientation" or table["settle_tol_deg"].is_not_null().any()
        ]
        sections = [(title, rows) for title, rows in sections if rows]  # no tasks: no block
        if links.height:
            runs = list(table["run"])
            by_link: dict[str, list[str]] = {}
            for r in links.iter_rows(named=True):
                cells = by_link.setdefault(f"min distance {r['link']} [mm]", ["—"] * len(runs))
                cells[runs.index(r["run"])] = _fmt("min_distance_m", r["min_distance_m"])
            sections.append(("Per-link minimum distance", list(by_link.items())))
        if obstacles is not None and obstacles.height:
            sections.append(("Per-obstacle minimum distance", _obstacle_rows(table, obstacles)))
        if joints is not None and joints.height:
            sections.append(("Per-joint motion", _joint_rows(table, joints)))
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
        t.add_column("metric", overflow="fold")
        for h in heads:
            t.add_column(escape(h), justify="right", overflow="fold")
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


def _joint_rows(table: pl.DataFrame, joints: pl.DataFrame) -> list[tuple[str, list[str]]]:
    """Per joint: peak speed (× its limit) and peak acceleration (1-step / 10-ms differences)."""
    runs = list(table["run"])
    out: dict[str, list[str]] = {}
    for r in joints.iter_rows(named=True):
        if r["run"] not in runs:
            continue
        k, j = runs.index(r["run"]), r["joint"]
        speed = out.setdefault(f"{j} peak speed [rad/s] (× limit)", ["—"] * len(runs))
        ratio = r["qdot_max_ratio"]
        times = "no limit" if ratio is None else f"{ratio:.2f}×"
        speed[k] = f"{_fmt('', r['qdot_max_rad_s'])} ({times})"
        acc = out.setdefault(f"{j} peak accel. 1 step / 10 ms [rad/s²]", ["—"] * len(runs))
        acc[k] = f"{_fmt('', r['qddot_max_rad_s2'])} / {_fmt('', r['qddot_10ms_max_rad_s2'])}"
    return list(out.items())
