"""The two-arm claims of ``make beyond``: their measures from the logs and their verdicts.

5. Two iiwa 14s on bases 1.1 m apart, facing each other, each tracking a circle (the two
   overlap in a lens in the shared space; the hands meet once): with Lambda = 0 (constraint off) the
   arms collide; with BAORNN they keep ``>= d_min`` from each other and from the rock, and
   both paths are tracked where they do not conflict. The conflict windows are the steps at
   which the Lambda = 0 run's arms come within :func:`hold_off` of each other: the distance
   below which the penalty's pull ``beta Lambda / d^(beta+1)`` outweighs the tracking term's
   (at most 1 per metre), so BAORNN holds the arms at least that far apart, or ``d_min`` if
   larger; following both circles exactly there would bring them closer. A task given way
   in a window converges again after it, as it does from home: within
   :data:`~baornn_cli.analysis.paper.CONVERGE_WITHIN_S` of the window's end it is back in the
   3 mm band. Outside the windows and these recoveries, after the warm-up, each task's
   error is in the band at least :data:`TRACKED_FRACTION_MIN` of the time. What is given up
   is reported: the time in the windows, each task's largest error there and the longest
   recovery.
6. One dual-arm URDF (two iiwa arms on a torso with a shared waist): each hand tracks its
   own circle (each task converges within the warm-up and its late RMS error is the
   paper's ``<= 1 mm``), the waist joint one coordinate of both chains (it moves).

:func:`arm_rows` measures the runs (``two-iiwa``, ``two-iiwa-lambda0``, ``dual-arm``);
:func:`arm_claims` judges a table of those measures (tested on synthetic tables).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.arm_metrics import task_count
from baornn_cli.analysis.paper import CONVERGE_WITHIN_S, STEADY_RMS_MAX_M, Claim, verdict
from baornn_cli.analysis.steps import list_array

__all__ = ["ARM_COLUMNS", "ARM_RUNS", "TRACKED_FRACTION_MIN", "arm_claims", "arm_rows", "hold_off"]

TRACKED_FRACTION_MIN = 0.9
"""Share of the time outside the conflict windows (after the warm-up) that each task's error
must be in the 3 mm band for "tracked where they do not conflict"."""
BAND_M = 0.003
"""The report's convergence band [m]."""

ARM_RUNS: dict[str, str] = {
    "two-iiwa": "two iiwa 14s facing each other, circles overlapping in a lens, BAORNN",
    "two-iiwa-lambda0": "the two iiwas with Lambda = 0, constraint off",
    "dual-arm": "one dual-arm URDF (shared waist), each hand on its own circle",
}
ARM_COLUMNS: dict[str, Any] = {
    "arm_min_m": pl.Float64,
    "conflict_s": pl.Float64,
    "conflict_d_m": pl.Float64,
    "outside_tracked_fraction": pl.Float64,
    "inside_error_max_m": pl.Float64,
    "recovery_s": pl.Float64,
    "tasks": pl.Int64,
    "tasks_converge_s": pl.Float64,
    "tasks_late_rms_m": pl.Float64,
    "waist_range_rad": pl.Float64,
}
"""Columns :func:`arm_rows` adds to the beyond table (null where a run has no such thing)."""


def _arm(log: Any) -> np.ndarray:
    if "arm_distance" not in log.steps.columns:
        return np.zeros(0)
    return log.steps["arm_distance"].cast(float).fill_null(np.nan).to_numpy()


def hold_off(lam: float, beta: float, dmin: float) -> float:
    """Distance [m] within which BAORNN holds two arms apart: ``max(d_min, d*)``.

    ``d* = (beta Lambda)^(1/(beta+1))``: there the penalty's slope ``beta Lambda / d^(beta+1)``
    is 1, the largest slope of a tracking term ``||x_ref - f(q)||`` per metre a link moves.
    """
    return max(dmin, (beta * lam) ** (1.0 / (beta + 1.0)) if lam > 0 else 0.0)


def arm_rows(logs: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The two-arm measures of each run by name (see module doc): one row per log."""
    conflict, reach = None, None
    free, kept = logs.get("two-iiwa-lambda0"), logs.get("two-iiwa")
    if free is not None and free.steps.height and kept is not None:
        c = kept.meta.get("config", {})
        reach = hold_off(float(c.get("lambda", 0.0)), float(c.get("beta", 1.0)),
                         float(c.get("dmin", 0.02)))  # fmt: skip
        conflict = _arm(free) < reach
    rows = []
    for name, log in logs.items():
        row: dict[str, Any] = {"run": name, **dict.fromkeys(ARM_COLUMNS)}
        d = _arm(log)
        if d.size and np.isfinite(d).any():
            row["arm_min_m"] = float(np.nanmin(d))
        n = task_count(log)
        if n:
            e = list_array(log.steps, "task_error", n)
            t = log.steps["t"].to_numpy().astype(float)
            row["tasks"] = n
            late = t >= t[-1] / 2
            row["tasks_late_rms_m"] = float(np.sqrt((e[late] ** 2).mean(axis=0)).max())
            above = [np.flatnonzero(e[:, j] > BAND_M) for j in range(n)]
            if all(not a.size or a[-1] < len(t) - 1 for a in above):  # every task settles
                row["tasks_converge_s"] = max(float(t[a[-1] + 1]) if a.size else 0.0 for a in above)
            if name == "two-iiwa" and conflict is not None and len(conflict) == len(t):
                warm = t > CONVERGE_WITHIN_S
                inside = warm & conflict
                ts = float(t[1] - t[0]) if len(t) > 1 else 0.0
                row["conflict_s"] = float(inside.sum() * ts)
                row["conflict_d_m"] = reach
                recovering, row["recovery_s"] = _recoveries(t, conflict, e > BAND_M)
                fractions = [
                    (e[o, j] <= BAND_M).mean()
                    for j in range(n)
                    if (o := warm & ~conflict & ~recovering[:, j]).any()
                ]
                if fractions:
                    row["outside_tracked_fraction"] = float(min(fractions))
                if inside.any():
                    row["inside_error_max_m"] = float(e[inside].max())
        names = list(log.meta.get("joint_names") or [])
        if "waist" in names and log.steps.height:
            q = list_array(log.steps, "q")[:, names.index("waist")]
            row["waist_range_rad"] = float(q.max() - q.min())
        rows.append(row)
    return rows


def _recoveries(
    t: np.ndarray, conflict: np.ndarray, out: np.ndarray
) -> tuple[np.ndarray, float | None]:
    """Each task's steps converging again after a conflict window, and the longest such [s].

    Args:
        t: Step times [s], shape (N,).
        conflict: The conflict windows' steps, shape (N,).
        out: Whether each task is out of the band at each step, shape (N, T).

    Returns:
        ``(recovering, longest)``: the steps from each window's end until the task is first
        in the band again, shape (N, T); and the longest of those recoveries [s] (0 without
        any; None if a task is still out of the band at the end of the run).
    """
    recovering = np.zeros(out.shape, dtype=bool)
    longest: float | None = 0.0
    ends = np.flatnonzero(conflict[:-1] & ~conflict[1:]) + 1  # first step after each window
    for j in range(out.shape[1]):
        back = np.flatnonzero(~out[:, j])  # the steps in the band
        for end in ends.tolist():
            later = back[back >= end]
            if not later.size:
                recovering[end:, j] = True
                longest = None
                continue
            recovering[end : later[0], j] = True
            if longest is not None:
                longest = max(longest, float(t[later[0]] - t[end]))
    return recovering, longest


def _mm(v: float | None) -> str:
    return "—" if v is None else f"{v * 1e3:.2f} mm"


def _row(table: pl.DataFrame, run: str) -> dict[str, Any] | None:
    rows = table.filter(pl.col("run") == run)
    return rows.row(0, named=True) if rows.height else None


def _two_iiwa(table: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    free, kept = _row(table, "two-iiwa-lambda0"), _row(table, "two-iiwa")
    if free is not None and kept is not None:
        hit = free["arm_min_m"] is not None and free["arm_min_m"] < 0.0
        ok.append(hit)
        ev.append(f"two-iiwa-lambda0: arm–arm minimum {_mm(free['arm_min_m'])}"
                  f" ({'the arms collide' if hit else 'the arms never touch'})")  # fmt: skip
        dmin = kept["d_min"]
        apart = kept["arm_min_m"] is not None and kept["arm_min_m"] >= dmin
        rock = kept["min_distance_m"] is not None and kept["min_distance_m"] >= dmin
        frac, back = kept["outside_tracked_fraction"], kept.get("recovery_s")
        recovered = back is not None and back <= CONVERGE_WITHIN_S
        tracked = recovered and frac is not None and frac >= TRACKED_FRACTION_MIN
        ok.append(apart and rock and tracked and kept["status"] == "complete")
        ev.append(
            f"two-iiwa: arm–arm minimum {_mm(kept['arm_min_m'])}, "
            f"rock {_mm(kept['min_distance_m'])}"
            f" ({'both ≥' if apart and rock else 'not both ≥'} d_min = {_mm(dmin)})"
        )
        share = "—" if frac is None else f"{100 * frac:.1f} %"
        again = "never" if back is None else f"within {back:.2f} s"
        ev.append(
            f"two-iiwa: outside the conflict windows (after {CONVERGE_WITHIN_S:g} s) each task is "
            f"in the 3 mm band {share} of the time (needed ≥ {100 * TRACKED_FRACTION_MIN:g} %), "
            f"back in it after each window {again} (needed ≤ {CONVERGE_WITHIN_S:g} s, as from "
            f"home); given up inside them ({kept['conflict_s'] or 0:.1f} s, where the Lambda = 0 "
            f"arms come within {_mm(kept.get('conflict_d_m'))}, the distance BAORNN holds them "
            f"apart at): largest task error {_mm(kept['inside_error_max_m'])}"
        )
    return Claim(
        "Two iiwas facing each other on overlapping circles: Lambda = 0 collides, BAORNN keeps "
        "≥ d_min from each other and the rock and tracks both where they do not conflict",
        verdict(ok),
        tuple(ev),
    )


def _dual(table: pl.DataFrame) -> Claim:
    r = _row(table, "dual-arm")
    if r is None:
        return Claim("One dual-arm URDF: each hand on its own path, the waist shared",
                     verdict([]), ())  # fmt: skip
    conv, rms, waist = r["tasks_converge_s"], r["tasks_late_rms_m"], r["waist_range_rad"]
    ok = (
        r["status"] == "complete"
        and (r["tasks"] or 0) >= 2
        and conv is not None
        and conv <= CONVERGE_WITHIN_S
        and rms is not None
        and rms <= STEADY_RMS_MAX_M
        and waist is not None
        and waist > 1e-3
    )
    ev = (
        f"dual-arm: {r['tasks']} tasks, every hand in the 3 mm band from t = "
        f"{'—' if conv is None else f'{conv:.2f} s'} on (needed ≤ {CONVERGE_WITHIN_S:g} s), "
        f"late RMS error ≤ {_mm(rms)} (needed ≤ {_mm(STEADY_RMS_MAX_M)}); the waist, one joint of "
        f"both chains, moved over {'—' if waist is None else f'{waist:.3f} rad'}",
    )
    return Claim(
        "One dual-arm URDF: each hand tracks its own path, the waist joint shared",
        verdict([ok]),
        ev,
    )


def arm_claims(table: pl.DataFrame) -> list[Claim]:
    """The verdicts of claims 5 and 6 from the beyond table (with :data:`ARM_COLUMNS`)."""
    return [_two_iiwa(table), _dual(table)]
