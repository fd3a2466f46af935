"""The reproduction report of the paper's Section IV (``results/paper/REPORT.md``).

:func:`paper_report` reads the run logs of ``make paper`` and writes markdown: one
verdict per claim of the paper, with the numbers behind it, then the ``baornn report``
tables. :func:`check_claims` is the pure verdict logic over a report table. The
thresholds are the acceptance criteria of ``baornn run``: converged within
:data:`CONVERGE_WITHIN_S` from home, RMS error after convergence at most
:data:`STEADY_RMS_MAX_M`, with the report's 3 mm convergence band.

``make paper`` runs it as ``baornn write-report paper REPORT.md RUN.mcap [RUN.mcap ...]``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import polars as pl

CONVERGE_WITHIN_S = 10.0
"""A run "converges from home" if its error settles within this sim time [s]."""
STEADY_RMS_MAX_M = 0.001
"""... and "stays small" if its RMS error after convergence is at most this [m]."""

FIXED_REFERENCE = "point"
"""Trajectory name of the fixed-reference run that tests Theorem 1."""

REPRODUCED, NOT_REPRODUCED, NOT_TESTED = "reproduced", "NOT reproduced", "not tested"


@dataclass(frozen=True, slots=True)
class Claim:
    """One claim of the paper and whether these runs reproduce it.

    Attributes:
        claim: The paper's statement.
        verdict: :data:`REPRODUCED`, :data:`NOT_REPRODUCED` or :data:`NOT_TESTED`.
        evidence: The numbers, one item per run or comparison.
    """

    claim: str
    verdict: str
    evidence: tuple[str, ...]


def _mm(v: Any) -> str:
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v * 1e3:.2f} mm"


def verdict(checks: Sequence[bool]) -> str:
    """The verdict of a claim from its checks (none: not tested)."""
    if not checks:
        return NOT_TESTED
    return REPRODUCED if all(checks) else NOT_REPRODUCED


def _lambda0_collides(t: pl.DataFrame) -> Claim:
    runs = t.filter(pl.col("Lambda") == 0.0)
    ev, ok = [], []
    for r in runs.iter_rows(named=True):
        hit = (r["collision_steps"] or 0) > 0
        ok.append(hit)
        ev.append(
            f"{r['run']} ({r['trajectory']}): {'collides' if hit else 'no collision'}, "
            f"{r['collision_steps']} steps in {r['collision_episodes']} episode(s), "
            f"min distance {_mm(r['min_distance_m'])}"
        )
    paths = sorted(set(runs["trajectory"].to_list()))
    if runs.height and len(paths) < 2:
        ev.append(f"only {', '.join(paths)} was run with Lambda = 0 (the paper: both paths)")
    return Claim(
        "Lambda = 0 (avoidance off) collides on both paths (Fig. 3)", verdict(ok), tuple(ev)
    )


def _larger_lambda_clearance(t: pl.DataFrame) -> Claim:
    runs = t.filter((pl.col("Lambda") > 0) & pl.col("dmin_constraint"))
    ev, ok = [], []
    for traj in sorted(set(runs["trajectory"].to_list())):
        g = (
            runs.filter(pl.col("trajectory") == traj)
            .group_by("Lambda")
            .agg(
                pl.col("min_distance_m").mean(),
                pl.col("run").str.join(", "),
                pl.col("d_min").first(),
            )
            .sort("Lambda")
        )
        rows = list(g.iter_rows(named=True))
        for lo, hi in itertools.pairwise(rows):
            up = hi["min_distance_m"] > lo["min_distance_m"]
            ok.append(up)
            ev.append(
                f"{traj}: Lambda {hi['Lambda']:g} ({hi['run']}, d_min {_mm(hi['d_min'])}) "
                f"→ min distance {_mm(hi['min_distance_m'])} "
                f"{'>' if up else '≤'} {_mm(lo['min_distance_m'])} at Lambda "
                f"{lo['Lambda']:g} ({lo['run']}, d_min {_mm(lo['d_min'])})"
            )
    return Claim(
        "Larger Lambda gives a larger minimum distance (Fig. 4a vs 4f, 5a vs 5f)",
        verdict(ok),
        tuple(ev),
    )


def _converges(t: pl.DataFrame) -> Claim:
    runs = t.filter(pl.col("dmin_constraint") & (pl.col("trajectory") != FIXED_REFERENCE))
    ev, ok = [], []
    for r in runs.iter_rows(named=True):
        tc, rms = r["t_converge_s"], r["settled_error_rms_m"]
        good = (
            tc is not None
            and tc <= CONVERGE_WITHIN_S
            and rms is not None
            and rms <= STEADY_RMS_MAX_M
        )
        ok.append(good)
        if tc is None:
            ev.append(f"{r['run']}: does not converge (the last step is outside the 3 mm band)")
        else:
            ev.append(
                f"{r['run']}: converges (3 mm band) at t = {tc:.2f} s; after that RMS "
                f"{_mm(rms)}, p99 {_mm(r['settled_error_p99_m'])}"
            )
    return Claim(
        f"The error converges from home and stays small (here: within {CONVERGE_WITHIN_S:g} s, "
        f"RMS after convergence ≤ {STEADY_RMS_MAX_M * 1e3:g} mm)",
        verdict(ok),
        tuple(ev),
    )


def _constraints(t: pl.DataFrame) -> Claim:
    ev, ok = [], []
    for r in t.iter_rows(named=True):
        margin = r["joint_limit_margin"]
        limits_ok = margin is None or margin >= 0
        parts = [
            f"joint-limit margin {margin:.4f} rad ({r['joint_limit_joint']})"
            if margin is not None
            else "no joint limits recorded"
        ]
        good = limits_ok
        if r["dmin_constraint"]:
            below = r["steps_below_dmin"] or 0
            good = good and below == 0
            parts.append(
                f"{below} steps below d_min = {_mm(r['d_min'])} "
                f"(min distance {_mm(r['min_distance_m'])})"
            )
        else:
            parts.append("d_min constraint off")
        ok.append(good)
        ev.append(f"{r['run']}: " + ", ".join(parts))
    return Claim("Joint limits, and d_min when active, are never violated", verdict(ok), tuple(ev))


def _monotone(t: pl.DataFrame) -> Claim:
    runs = t.filter(pl.col("trajectory") == FIXED_REFERENCE)
    ev, ok = [], []
    for r in runs.iter_rows(named=True):
        ev.append(
            f"{r['run']}: objective increased in {r['objective_increases']} of {r['steps']} "
            f"steps (final error {_mm(r['error_final_m'])})"
        )
        ok.append(r["objective_increases"] == 0)
    return Claim(
        f"g is monotone for a fixed reference (Theorem 1; the `{FIXED_REFERENCE}` run)",
        verdict(ok),
        tuple(ev),
    )


def check_claims(table: pl.DataFrame) -> list[Claim]:
    """Return the verdict on each claim of the paper from a report table.

    Args:
        table: ``report.report_table`` rows plus a boolean ``dmin_constraint`` column;
            needs ``run``, ``trajectory``, ``Lambda``, ``d_min``, ``collision_steps``,
            ``collision_episodes``, ``min_distance_m``, ``t_converge_s``,
            ``settled_error_rms_m``, ``settled_error_p99_m``, ``steps_below_dmin``,
            ``joint_limit_margin``, ``joint_limit_joint``.
    """
    return [
        _lambda0_collides(table),
        _larger_lambda_clearance(table),
        _converges(table),
        _constraints(table),
        _monotone(table),
    ]


def render_claims(claims: Sequence[Claim]) -> str:
    """Return the claims as a markdown list."""
    lines = []
    for c in claims:
        lines.append(f"- **{c.claim}**: {c.verdict}.")
        lines += [f"  - {e}" for e in c.evidence]
    return "\n".join(lines)


def run_statuses(table: pl.DataFrame) -> str:
    """Return ``run (status)`` for each row of a report table, comma-separated."""
    return ", ".join(f"{r} ({s})" for r, s in zip(table["run"], table["status"], strict=True))


def paper_table(mcaps: Sequence[Path]) -> tuple[pl.DataFrame, pl.DataFrame]:
    """Read run logs; return their report table (plus ``dmin_constraint``) and link table."""
    from baornn_cli.analysis import metrics as report
    from baornn_cli.runlog.reader import read_run
    from baornn_cli.runlog.runparams import run_config

    logs = [read_run(Path(p)) for p in mcaps]
    names = [Path(p).stem for p in mcaps]
    table = report.report_table(logs, names)
    flags = [bool(run_config(g.meta).get("dmin_constraint", True)) for g in logs]
    table = table.with_columns(pl.Series("dmin_constraint", flags, dtype=pl.Boolean))
    return table, report.link_table(logs, names)


def paper_report(mcaps: Sequence[Path], out_md: Path) -> list[Claim]:
    """Write the reproduction report of ``mcaps`` to ``out_md`` and return the claims.

    Raises:
        RunLogError: A file is not a baornn run log.
    """
    from baornn_cli.analysis.report import render_tables

    table, links = paper_table(mcaps)
    claims = check_claims(table)
    statuses = run_statuses(table)
    text = "\n".join(
        [
            "# Reproduction of Khan, Li, Luo (2020), Section IV",
            "",
            f"Runs ({len(mcaps)}): {statuses}. Configs: `experiments/paper/<run>.yaml`; "
            "figures: `<run>.png`, `fig4-overlay.png`, `fig5-overlay.png`.",
            "",
            "## Claims of the paper",
            "",
            render_claims(claims),
            "",
            "## Report tables (`baornn report --format markdown`)",
            "",
            render_tables(table.drop("dmin_constraint"), links, "markdown", 0.003),
        ]
    )
    out_md = Path(out_md)
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text(text, encoding="utf-8")
    return claims
