"""Verdicts of the worlds beyond the paper over a run table: pure logic.

:func:`check_claims` judges the runs of ``make beyond`` (recognised by name, the config
file's stem, :data:`RUNS`) from a run table (:func:`~baornn_cli.analysis.beyond_data.beyond_table`)
and the per-obstacle table (``metrics.obstacle_table``); it is tested on synthetic tables.
The claims:

1. A ball that crosses the circle's plane while the arm tracks the circle: BAORNN keeps
   ``d_min`` from it; Lambda = 0 (constraint off) comes within ``d_min`` of it or hits it.
2. An arch whose opening the path goes through: with one convex hull the path is blocked
   (how: the run is refused at its start check, or the arm is held out of the hull, by the
   ``d_min`` constraint or already by the obstacle penalty, so the tracking error stays
   large), with ``decompose: true`` it is tracked.
3. Two obstacles at once: both kept at ``>= d_min`` and the path tracked; with Lambda = 0
   each of them is hit (or comes within ``d_min``), so both are in the way.
4. A path that folds the arm onto itself: without ``--self-collision`` links intersect,
   with it they stay ``>= dself_min`` apart (self distances measured alike for both runs,
   :func:`~baornn_cli.analysis.beyond_data.self_distance_series`).
5. Motion a real arm can execute: :mod:`~baornn_cli.analysis.beyond_limits`.
5. and 6. Two arms: two iiwas facing each other on overlapping circles, and one dual-arm
   URDF with a shared waist (:mod:`baornn_cli.analysis.beyond_arms`).

"Tracked" is the paper pack's criterion (:mod:`baornn_cli.analysis.paper`): the error settles
in the report's 3 mm band within :data:`~baornn_cli.analysis.paper.CONVERGE_WITHIN_S` and its
RMS after that is at most :data:`TRACKED_RMS_MAX_M`. "Blocked": after that warm-up the error
exceeds :data:`BLOCKED_ERROR_MIN_M`.
"""

from __future__ import annotations

import math
from typing import Any

import polars as pl

from baornn_cli.analysis.beyond_arms import ARM_RUNS, arm_claims
from baornn_cli.analysis.paper import (
    CONVERGE_WITHIN_S,
    STEADY_RMS_MAX_M,
    Claim,
    verdict,
)

__all__ = [
    "BALL",
    "BINDING_FACTOR",
    "BLOCKED_ERROR_MIN_M",
    "DEFAULT_RUN",
    "RUNS",
    "TRACKED_RMS_MAX_M",
    "check_claims",
    "mm",
    "row_of",
]

TRACKED_RMS_MAX_M = STEADY_RMS_MAX_M
"""A path is "tracked" if its RMS error after convergence is at most this [m] (the paper's)."""
BLOCKED_ERROR_MIN_M = 0.05
"""A path is "blocked" if, after the warm-up, the error exceeds this [m] (2.5 d_min)."""
BINDING_FACTOR = 1.5
"""A blocked run whose closest approach is within this times d_min is held by the d_min
constraint; farther, by the obstacle penalty alone."""
BALL = "ball"
"""Name of the moving obstacle of claim 1 in its scene."""

RUNS: dict[str, str] = {
    "default-circle": "default scene, circle, default velocity limits (the cost reference)",
    "ball-baornn": "moving ball crossing the circle's plane, BAORNN",
    "ball-lambda0": "moving ball crossing the circle's plane, Lambda = 0, constraint off",
    "arch-hull": "path through an arch, the arch as one convex hull",
    "arch-decomposed": "path through an arch, `decompose: true` (convex parts)",
    "two-obstacles": "a box and a sphere, circle, BAORNN",
    "two-obstacles-lambda0": "a box and a sphere, circle, Lambda = 0, constraint off",
    "fold-free": "a path that folds the hand onto the base, no self-collision",
    "fold-self-collision": "the same path with `self_collision: true`",
    "limits-off": "default scene, circle, no velocity limits (the paper's setting)",
    "limits-accel": "default scene, circle, velocity limits and a 50 rad/s² acceleration limit",
    "down-circle": "circle with the tool held down (a constant orientation), BAORNN",
    "down-circle-lambda0": "circle with the tool held down, Lambda = 0, constraint off",
    **ARM_RUNS,
}
"""The runs of ``make beyond`` by name (config stem) and what each is (the tool-down claim's
verdict: :mod:`~baornn_cli.analysis.beyond_orientation`)."""
DEFAULT_RUN = "default-circle"
"""The run whose control step the other worlds' are compared with."""


def mm(v: Any) -> str:
    """A length in metres as millimetres for the report ("—" if missing, "∞")."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    return f"{v * 1e3:.2f} mm"


def row_of(table: pl.DataFrame, run: str) -> dict[str, Any] | None:
    """The row of ``run`` as a dict, or None."""
    rows = table.filter(pl.col("run") == run)
    return rows.row(0, named=True) if rows.height else None


def _obstacle_rows(obstacles: pl.DataFrame, run: str) -> list[dict[str, Any]]:
    return list(obstacles.filter(pl.col("run") == run).iter_rows(named=True))


def _complete(r: dict[str, Any]) -> bool:
    return r["status"] == "complete"


def _tracked(r: dict[str, Any]) -> tuple[bool, str]:
    tc, rms = r["t_converge_s"], r["settled_error_rms_m"]
    ok = tc is not None and tc <= CONVERGE_WITHIN_S and rms is not None and rms <= TRACKED_RMS_MAX_M
    if tc is None:
        return False, "does not converge (the last step is outside the 3 mm band)"
    return ok, (
        f"converges (3 mm band) at t = {tc:.2f} s, then RMS {mm(rms)}, "
        f"p99 {mm(r['settled_error_p99_m'])}"
    )


def _status(r: dict[str, Any]) -> str:
    return "" if _complete(r) else f" (run {r['status']})"


def _ball(table: pl.DataFrame, obstacles: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    for run, avoid in (("ball-baornn", True), ("ball-lambda0", False)):
        r = row_of(table, run)
        if r is None:
            continue
        ball = [o for o in _obstacle_rows(obstacles, run) if o["obstacle"] == BALL]
        if not ball:
            ok.append(False)
            ev.append(f"{run}: no distance to an obstacle named {BALL!r} logged")
            continue
        d, dmin = ball[0]["min_distance_m"], r["d_min"]
        if avoid:
            good = _complete(r) and d >= dmin
            what = f"≥ d_min = {mm(dmin)}" if d >= dmin else f"< d_min = {mm(dmin)}"
        else:
            good = _complete(r) and d < dmin
            what = "hit (≤ 0)" if d <= 0 else ("< d_min" if d < dmin else "never within d_min")
        ok.append(good)
        ev.append(
            f"{run} (Lambda {r['Lambda']:g}): min distance to the ball {mm(d)} at "
            f"t = {ball[0]['t_s']:.2f} s ({ball[0]['link']}), {what}{_status(r)}; "
            f"tracking: {_tracked(r)[1]}; after t = {CONVERGE_WITHIN_S:g} s max error "
            f"{mm(r['error_max_late_m'])}, {r['time_blocked_s']:.2f} s above "
            f"{mm(BLOCKED_ERROR_MIN_M)}"
        )
    if len(ok) < 2:
        ok = []  # needs both runs
    return Claim(
        "A moving ball crossing the circle's plane: BAORNN keeps d_min from it, Lambda = 0 hits it",
        verdict(ok),
        tuple(ev),
    )


def _arch(table: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    hull, parts = row_of(table, "arch-hull"), row_of(table, "arch-decomposed")
    if hull is not None:
        if not _complete(hull) and hull["steps"] <= 1:
            ok.append(True)
            ev.append(f"arch-hull: blocked at the start check (run {hull['status']})")
        else:
            late = hull["error_max_late_m"]
            blocked = late is not None and late > BLOCKED_ERROR_MIN_M
            held = (hull["steps_below_dmin"] or 0) == 0
            d, dmin = hull["min_distance_m"], hull["d_min"]
            if not held:
                how = f"{hull['steps_below_dmin']} steps below d_min"
            elif d is not None and d <= BINDING_FACTOR * dmin:
                how = (
                    f"the d_min constraint holds the arm out of the hull (min distance {mm(d)}, "
                    f"d_min {mm(dmin)}; the start check passed)"
                )
            else:
                how = (
                    f"the obstacle penalty Lambda/d^beta holds the arm out of the hull, before "
                    f"the d_min constraint binds (min distance {mm(d)} > "
                    f"{BINDING_FACTOR:g} × d_min = {mm(BINDING_FACTOR * dmin)}; the start check "
                    "passed)"
                )
            ok.append(blocked and held)
            ev.append(
                f"arch-hull: {'blocked' if blocked else 'not blocked'}: after "
                f"t = {CONVERGE_WITHIN_S:g} s the error reaches {mm(late)} "
                f"({'>' if blocked else '≤'} {mm(BLOCKED_ERROR_MIN_M)}), "
                f"{hull['time_blocked_s']:.2f} s above it; {how}{_status(hull)}"
            )
    if parts is not None:
        good, text = _tracked(parts)
        below = parts["steps_below_dmin"] or 0
        good = good and below == 0 and _complete(parts)
        ok.append(good)
        ev.append(
            f"arch-decomposed: {'tracked' if good else 'not tracked'}: {text}; max error "
            f"after t = {CONVERGE_WITHIN_S:g} s {mm(parts['error_max_late_m'])}; "
            f"{below} steps below d_min (min distance {mm(parts['min_distance_m'])})"
            f"{_status(parts)}"
        )
    if hull is None or parts is None:
        ok = []
    return Claim(
        "An arch whose opening the path goes through: one hull blocks the path, "
        "`decompose: true` lets it be tracked",
        verdict(ok),
        tuple(ev),
    )


def _two(table: pl.DataFrame, obstacles: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    r = row_of(table, "two-obstacles")
    if r is not None:
        obs = _obstacle_rows(obstacles, "two-obstacles")
        good = _complete(r) and len(obs) >= 2
        parts = []
        for o in obs:
            kept = o["min_distance_m"] >= r["d_min"]
            good = good and kept
            parts.append(
                f"{o['obstacle']} {mm(o['min_distance_m'])} at t = {o['t_s']:.2f} s "
                f"({o['link']}, {'≥' if kept else '<'} d_min)"
            )
        tracked, text = _tracked(r)
        ok.append(good and tracked)
        ev.append(
            f"two-obstacles: {len(obs)} obstacles, min distance {'; '.join(parts) or '—'}; "
            f"tracking: {text}{_status(r)}"
        )
    off = row_of(table, "two-obstacles-lambda0")
    if r is not None and off is not None:
        obs = _obstacle_rows(obstacles, "two-obstacles-lambda0")
        hit = [o for o in obs if o["min_distance_m"] < off["d_min"]]
        ok.append(len(obs) >= 2 and len(hit) == len(obs))
        ev.append(
            "two-obstacles-lambda0 (both in the way?): "
            + "; ".join(
                f"{o['obstacle']} {mm(o['min_distance_m'])}"
                f" ({'hit' if o['min_distance_m'] <= 0 else '< d_min' if o in hit else 'clear'})"
                for o in obs
            )
        )
    return Claim(
        "Two obstacles at once: both kept at ≥ d_min and the path tracked",
        verdict(ok),
        tuple(ev),
    )


def _fold(table: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    for run, on in (("fold-free", False), ("fold-self-collision", True)):
        r = row_of(table, run)
        if r is None:
            continue
        d = r["self_min_distance_m"]
        pair = r["self_pair"] or "—"
        flag = bool(r["self_collision"])
        if d is None:
            ok.append(False)
            ev.append(f"{run}: no self distance measured")
            continue
        if on:
            good = flag and d >= r["dself_min"]
            what = f"{'≥' if d >= r['dself_min'] else '<'} dself_min = {mm(r['dself_min'])}"
        else:
            good = not flag and d <= 0
            what = "links intersect (≤ 0)" if d <= 0 else "links stay apart"
        good = good and _complete(r)
        ok.append(good)
        logged = r["self_min_logged_m"]
        ev.append(
            f"{run} (self_collision {'on' if flag else 'off'}): min self distance {mm(d)} "
            f"({pair}, t = {r['t_self_min_s']:.2f} s), {what}"
            + (f"; logged self_distance min {mm(logged)}" if logged is not None else "")
            + f"; tracking error then {mm(r['error_at_self_min_m'])}{_status(r)}"
        )
    free, held = row_of(table, "fold-free"), row_of(table, "fold-self-collision")
    if free is not None and held is not None and held.get("self_at_fold_m") is not None:
        ev.append(
            f"at t = {free['t_self_min_s']:.2f} s (fold-free's deepest intersection): "
            f"fold-self-collision's links {mm(held['self_at_fold_m'])} apart, tracking error "
            f"{mm(held['error_at_fold_m'])} (fold-free {mm(free['error_at_fold_m'])}): the "
            "constraint holds the arm back where the path would fold it into itself"
        )
    if len(ok) < 2:
        ok = []
    return Claim(
        "A path that folds the arm onto itself: links intersect without `--self-collision`, "
        "stay ≥ dself_min apart with it",
        verdict(ok),
        tuple(ev),
    )


def check_claims(table: pl.DataFrame, obstacles: pl.DataFrame) -> list[Claim]:
    """Return the verdict on each claim beyond the paper from the run and obstacle tables.

    A claim whose runs are missing is :data:`~baornn_cli.analysis.paper.NOT_TESTED`.

    Args:
        table: One row per run (:func:`beyond_table`); needs ``run``, ``status``, ``steps``,
            ``Lambda``, ``d_min``, ``t_converge_s``, ``settled_error_rms_m``,
            ``settled_error_p99_m``, ``min_distance_m``, ``steps_below_dmin``,
            ``error_max_late_m``, ``time_blocked_s``, ``self_collision``, ``dself_min``,
            ``self_min_distance_m``, ``self_min_logged_m``, ``self_pair``, ``t_self_min_s``,
            ``error_at_self_min_m``; optional ``self_at_fold_m``, ``error_at_fold_m`` (the
            self distance and error of a fold run when fold-free's self distance is smallest).
        obstacles: Per-obstacle minimum distances, long format: ``run``, ``obstacle``,
            ``min_distance_m``, ``t_s``, ``link``.
    """
    claims = [_ball(table, obstacles), _arch(table), _two(table, obstacles), _fold(table)]
    return claims + arm_claims(table)
