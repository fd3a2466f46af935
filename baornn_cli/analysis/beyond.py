"""The report of the worlds beyond the paper (``results/beyond/REPORT.md``, issue 12).

:func:`beyond_report` reads the run logs of ``make beyond`` (configs in
``experiments/beyond/``) and writes markdown: one verdict per claim, the numbers behind it,
the cost of a control step in each world against the default scene, the per-obstacle and
self-distance tables, then the ``baornn report`` tables; and one figure per claim next to it.
:func:`check_claims` and :func:`check_cost` are the pure verdict logic over a run table
(:func:`beyond_table`) and the per-obstacle table (``metrics.obstacle_table``), testable on
synthetic tables.

Runs are recognised by name (the config file's stem, :data:`RUNS`). The claims:

1. A ball that crosses the circle's plane while the arm tracks the circle: BAORNN keeps
   ``d_min`` from it; Lambda = 0 (constraint off) comes within ``d_min`` of it or hits it.
2. An arch whose opening the path goes through: with one convex hull the path is blocked
   (how: the run is refused at its start check, or the arm is held out of the hull, by the
   ``d_min`` constraint or already by the obstacle penalty, so the tracking error stays
   large), with ``decompose: true`` it is tracked.
3. Two obstacles at once: both kept at ``>= d_min`` and the path tracked; with Lambda = 0
   each of them is hit (or comes within ``d_min``), so both are in the way.
4. A path that folds the arm onto itself: without ``--self-collision`` links intersect,
   with it they stay ``>= dself_min`` apart. Self distances are measured with the self pairs
   of the engine (:meth:`~baornn_cli.geometry.engine.Engine.self_distances`) on the logged
   joint values (:func:`self_distance_series`), so the run without self-collision, whose log
   holds no self distance, is measured the same way as the run with it.

"Tracked" is the paper pack's criterion (:mod:`baornn_cli.analysis.paper`): the error settles
in the report's 3 mm band within :data:`~baornn_cli.analysis.paper.CONVERGE_WITHIN_S` and its
RMS after that is at most :data:`TRACKED_RMS_MAX_M`. "Blocked": after that warm-up the error
exceeds :data:`BLOCKED_ERROR_MIN_M`.

``make beyond`` runs it as ``baornn write-report beyond REPORT.md RUN.mcap [RUN.mcap ...]``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.paper import (
    CONVERGE_WITHIN_S,
    NOT_REPRODUCED,
    NOT_TESTED,
    REPRODUCED,
    Claim,
    render_claims,
)

__all__ = [
    "BINDING_FACTOR",
    "BLOCKED_ERROR_MIN_M",
    "COST_MAX_RATIO",
    "COST_MAX_RATIO_SELF",
    "DEFAULT_RUN",
    "PREEMPTED_FACTOR",
    "RUNS",
    "SELF_STRIDE",
    "TRACKED_RMS_MAX_M",
    "Claim",
    "beyond_report",
    "beyond_table",
    "check_claims",
    "check_cost",
    "self_distance_series",
]

TRACKED_RMS_MAX_M = 0.001
"""A path is "tracked" if its RMS error after convergence is at most this [m] (as the paper's)."""
BLOCKED_ERROR_MIN_M = 0.05
"""A path is "blocked" if, after the warm-up, the error exceeds this [m] (2.5 d_min)."""
BINDING_FACTOR = 1.5
"""A blocked run whose closest approach is within this times d_min is held by the d_min
constraint; farther, by the obstacle penalty alone."""
COST_MAX_RATIO = 1.5
"""A beyond world's mean control step may cost at most this times the default scene's."""
COST_MAX_RATIO_SELF = 2.0
"""... and at most this with self-collision on (21 more pairs on the iiwa)."""
SELF_STRIDE = 10
"""Self distances are recomputed from the logged q on every this-many-th step (and the last)."""
PREEMPTED_FACTOR = 10.0
"""A step that took more than this times its run's median ``compute_us`` was preempted (the
process descheduled: on a loaded machine ~3 % of the steps take > 1 ms, and they make up
most of the plain mean); the cost verdict uses the mean of the other steps."""

BALL = "ball"
"""Name of the moving obstacle of claim 1 in its scene."""

RUNS: dict[str, str] = {
    "default-circle": "default scene, circle (the cost reference)",
    "ball-baornn": "moving ball crossing the circle's plane, BAORNN",
    "ball-lambda0": "moving ball crossing the circle's plane, Lambda = 0, constraint off",
    "arch-hull": "path through an arch, the arch as one convex hull",
    "arch-decomposed": "path through an arch, `decompose: true` (convex parts)",
    "two-obstacles": "a box and a sphere, circle, BAORNN",
    "two-obstacles-lambda0": "a box and a sphere, circle, Lambda = 0, constraint off",
    "fold-free": "a path that folds the hand onto the base, no self-collision",
    "fold-self-collision": "the same path with `self_collision: true`",
}
"""The runs of ``make beyond`` by name (config stem) and what each is."""
DEFAULT_RUN = "default-circle"
"""The run whose control step the other worlds' are compared with."""


def _mm(v: Any) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    return f"{v * 1e3:.2f} mm"


def _verdict(checks: Sequence[bool]) -> str:
    if not checks:
        return NOT_TESTED
    return REPRODUCED if all(checks) else NOT_REPRODUCED


def _row(table: pl.DataFrame, run: str) -> dict[str, Any] | None:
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
        f"converges (3 mm band) at t = {tc:.2f} s, then RMS {_mm(rms)}, "
        f"max {_mm(r['settled_error_max_m'])}"
    )


def _status(r: dict[str, Any]) -> str:
    return "" if _complete(r) else f" (run {r['status']})"


def _ball(table: pl.DataFrame, obstacles: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    for run, avoid in (("ball-baornn", True), ("ball-lambda0", False)):
        r = _row(table, run)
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
            what = f"≥ d_min = {_mm(dmin)}" if d >= dmin else f"< d_min = {_mm(dmin)}"
        else:
            good = _complete(r) and d < dmin
            what = "hit (≤ 0)" if d <= 0 else ("< d_min" if d < dmin else "never within d_min")
        ok.append(good)
        ev.append(
            f"{run} (Lambda {r['Lambda']:g}): min distance to the ball {_mm(d)} at "
            f"t = {ball[0]['t_s']:.2f} s ({ball[0]['link']}), {what}{_status(r)}; "
            f"tracking: {_tracked(r)[1]}; after t = {CONVERGE_WITHIN_S:g} s max error "
            f"{_mm(r['error_max_late_m'])}, {r['time_blocked_s']:.2f} s above "
            f"{_mm(BLOCKED_ERROR_MIN_M)}"
        )
    if len(ok) < 2:
        ok = []  # needs both runs
    return Claim(
        "A moving ball crossing the circle's plane: BAORNN keeps d_min from it, Lambda = 0 hits it",
        _verdict(ok),
        tuple(ev),
    )


def _arch(table: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    hull, parts = _row(table, "arch-hull"), _row(table, "arch-decomposed")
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
                    f"the d_min constraint holds the arm out of the hull (min distance {_mm(d)}, "
                    f"d_min {_mm(dmin)}; the start check passed)"
                )
            else:
                how = (
                    f"the obstacle penalty Lambda/d^beta holds the arm out of the hull, before "
                    f"the d_min constraint binds (min distance {_mm(d)} > "
                    f"{BINDING_FACTOR:g} × d_min = {_mm(BINDING_FACTOR * dmin)}; the start check "
                    "passed)"
                )
            ok.append(blocked and held)
            ev.append(
                f"arch-hull: {'blocked' if blocked else 'not blocked'}: after "
                f"t = {CONVERGE_WITHIN_S:g} s the error reaches {_mm(late)} "
                f"({'>' if blocked else '≤'} {_mm(BLOCKED_ERROR_MIN_M)}), "
                f"{hull['time_blocked_s']:.2f} s above it; {how}{_status(hull)}"
            )
    if parts is not None:
        good, text = _tracked(parts)
        below = parts["steps_below_dmin"] or 0
        good = good and below == 0 and _complete(parts)
        ok.append(good)
        ev.append(
            f"arch-decomposed: {'tracked' if good else 'not tracked'}: {text}; max error "
            f"after t = {CONVERGE_WITHIN_S:g} s {_mm(parts['error_max_late_m'])}; "
            f"{below} steps below d_min (min distance {_mm(parts['min_distance_m'])})"
            f"{_status(parts)}"
        )
    if hull is None or parts is None:
        ok = []
    return Claim(
        "An arch whose opening the path goes through: one hull blocks the path, "
        "`decompose: true` lets it be tracked",
        _verdict(ok),
        tuple(ev),
    )


def _two(table: pl.DataFrame, obstacles: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    r = _row(table, "two-obstacles")
    if r is not None:
        obs = _obstacle_rows(obstacles, "two-obstacles")
        good = _complete(r) and len(obs) >= 2
        parts = []
        for o in obs:
            kept = o["min_distance_m"] >= r["d_min"]
            good = good and kept
            parts.append(
                f"{o['obstacle']} {_mm(o['min_distance_m'])} at t = {o['t_s']:.2f} s "
                f"({o['link']}, {'≥' if kept else '<'} d_min)"
            )
        tracked, text = _tracked(r)
        ok.append(good and tracked)
        ev.append(
            f"two-obstacles: {len(obs)} obstacles, min distance {'; '.join(parts) or '—'}; "
            f"tracking: {text}{_status(r)}"
        )
    off = _row(table, "two-obstacles-lambda0")
    if r is not None and off is not None:
        obs = _obstacle_rows(obstacles, "two-obstacles-lambda0")
        hit = [o for o in obs if o["min_distance_m"] < off["d_min"]]
        ok.append(len(obs) >= 2 and len(hit) == len(obs))
        ev.append(
            "two-obstacles-lambda0 (both in the way?): "
            + "; ".join(
                f"{o['obstacle']} {_mm(o['min_distance_m'])}"
                f" ({'hit' if o['min_distance_m'] <= 0 else '< d_min' if o in hit else 'clear'})"
                for o in obs
            )
        )
    return Claim(
        "Two obstacles at once: both kept at ≥ d_min and the path tracked",
        _verdict(ok),
        tuple(ev),
    )


def _fold(table: pl.DataFrame) -> Claim:
    ev: list[str] = []
    ok: list[bool] = []
    for run, on in (("fold-free", False), ("fold-self-collision", True)):
        r = _row(table, run)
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
            what = f"{'≥' if d >= r['dself_min'] else '<'} dself_min = {_mm(r['dself_min'])}"
        else:
            good = not flag and d <= 0
            what = "links intersect (≤ 0)" if d <= 0 else "links stay apart"
        good = good and _complete(r)
        ok.append(good)
        logged = r["self_min_logged_m"]
        ev.append(
            f"{run} (self_collision {'on' if flag else 'off'}): min self distance {_mm(d)} "
            f"({pair}, t = {r['t_self_min_s']:.2f} s), {what}"
            + (f"; logged self_distance min {_mm(logged)}" if logged is not None else "")
            + f"; tracking error then {_mm(r['error_at_self_min_m'])}{_status(r)}"
        )
    free, held = _row(table, "fold-free"), _row(table, "fold-self-collision")
    if free is not None and held is not None and held.get("self_at_fold_m") is not None:
        ev.append(
            f"at t = {free['t_self_min_s']:.2f} s (fold-free's deepest intersection): "
            f"fold-self-collision's links {_mm(held['self_at_fold_m'])} apart, tracking error "
            f"{_mm(held['error_at_fold_m'])} (fold-free {_mm(free['error_at_fold_m'])}): the "
            "constraint holds the arm back where the path would fold it into itself"
        )
    if len(ok) < 2:
        ok = []
    return Claim(
        "A path that folds the arm onto itself: links intersect without `--self-collision`, "
        "stay ≥ dself_min apart with it",
        _verdict(ok),
        tuple(ev),
    )


def check_claims(table: pl.DataFrame, obstacles: pl.DataFrame) -> list[Claim]:
    """Return the verdict on each claim of issue 12 from the run and obstacle tables.

    A claim whose runs are missing is :data:`NOT_TESTED`.

    Args:
        table: One row per run (:func:`beyond_table`); needs ``run``, ``status``, ``steps``,
            ``Lambda``, ``d_min``, ``t_converge_s``, ``settled_error_rms_m``,
            ``settled_error_max_m``, ``min_distance_m``, ``steps_below_dmin``,
            ``error_max_late_m``, ``time_blocked_s``, ``self_collision``, ``dself_min``,
            ``self_min_distance_m``, ``self_min_logged_m``, ``self_pair``, ``t_self_min_s``,
            ``error_at_self_min_m``; optional ``self_at_fold_m``, ``error_at_fold_m`` (the
            self distance and error of a fold run when fold-free's self distance is smallest).
        obstacles: Per-obstacle minimum distances, long format: ``run``, ``obstacle``,
            ``min_distance_m``, ``t_s``, ``link``.
    """
    return [_ball(table, obstacles), _arch(table), _two(table, obstacles), _fold(table)]


def check_cost(table: pl.DataFrame) -> tuple[Claim, pl.DataFrame]:
    """Mean control step of each world against :data:`DEFAULT_RUN`: the verdict and the table.

    Every run but the reference is held to :data:`COST_MAX_RATIO` times the reference's mean
    ``compute_us`` without preempted steps (``compute_us_mean_unpreempted``, see
    :data:`PREEMPTED_FACTOR`; :data:`COST_MAX_RATIO_SELF` with self-collision on).

    Args:
        table: Needs ``run``, ``compute_us_mean``, ``compute_us_mean_unpreempted``,
            ``compute_us_median``, ``self_collision``.

    Returns:
        The claim and a table ``run, compute_us_mean, compute_us_mean_unpreempted,
        compute_us_median, ratio, ratio_median, limit, ok``.
    """
    ref = _row(table, DEFAULT_RUN)
    schema = {"run": pl.String, "compute_us_mean": pl.Float64,
              "compute_us_mean_unpreempted": pl.Float64, "compute_us_median": pl.Float64,
              "ratio": pl.Float64, "ratio_median": pl.Float64, "limit": pl.Float64,
              "ok": pl.Boolean}  # fmt: skip
    title = (
        f"Each world's mean control step ≤ {COST_MAX_RATIO:g}× the default scene's "
        f"(self-collision ≤ {COST_MAX_RATIO_SELF:g}×)"
    )
    if ref is None or not ref["compute_us_mean_unpreempted"]:
        return Claim(title, NOT_TESTED, (f"no {DEFAULT_RUN} run",)), pl.DataFrame(schema=schema)
    rows, ev, ok = [], [], []
    for r in table.filter(pl.col("run") != DEFAULT_RUN).iter_rows(named=True):
        limit = COST_MAX_RATIO_SELF if r["self_collision"] else COST_MAX_RATIO
        ratio = r["compute_us_mean_unpreempted"] / ref["compute_us_mean_unpreempted"]
        ratio_median = r["compute_us_median"] / ref["compute_us_median"]
        rows.append({"run": r["run"], "compute_us_mean": r["compute_us_mean"],
                     "compute_us_mean_unpreempted": r["compute_us_mean_unpreempted"],
                     "compute_us_median": r["compute_us_median"], "ratio": ratio,
                     "ratio_median": ratio_median, "limit": limit,
                     "ok": ratio <= limit})  # fmt: skip
        ok.append(ratio <= limit)
        ev.append(
            f"{r['run']}: {r['compute_us_mean_unpreempted']:.1f} µs = {ratio:.2f}× "
            f"({'≤' if ratio <= limit else '>'} {limit:g}×; median {ratio_median:.2f}×)"
        )
    ev.insert(
        0,
        f"{DEFAULT_RUN} (reference): mean {ref['compute_us_mean_unpreempted']:.1f} µs "
        f"(median {ref['compute_us_median']:.1f} µs)",
    )
    return Claim(title, _verdict(ok), tuple(ev)), pl.DataFrame(rows, schema=schema, orient="row")


# ------------------------------------------------------------------ measuring the logs
@dataclass(frozen=True, slots=True)
class SelfSeries:
    """Self distances of a run recomputed from its logged joint values.

    Attributes:
        t: Sim times of the steps evaluated [s], shape (K,).
        d: Minimum over the self pairs at each [m], shape (K,) (+inf without pairs).
        pair: Index into ``pairs`` of the closest pair at each, shape (K,).
        pairs: The self pairs by link name.
    """

    t: np.ndarray
    d: np.ndarray
    pair: np.ndarray
    pairs: tuple[tuple[str, str], ...]


def self_distance_series(log: Any, stride: int = SELF_STRIDE) -> SelfSeries:
    """Recompute a run's self distances from its logged ``q`` with the engine's self pairs.

    The robot and engine are the run's (its config); the pairs are those of
    ``--self-collision`` (non-adjacent, apart at home) whether or not the run used it.

    Args:
        log: A run log (``read_run``).
        stride: Evaluate every ``stride``-th step, and the last one.
    """
    from baornn_cli.geometry.engines import make_engine
    from baornn_cli.inputs.scene import Scene
    from baornn_cli.robot.loader import load_robot
    from baornn_cli.runlog.runparams import run_config

    cfg = run_config(log.meta)
    robot = load_robot(
        Path(cfg["urdf"]) if cfg.get("urdf") else None,
        cfg.get("ee_link"),
        tuple(Path(p) for p in cfg.get("package_paths") or ()),
    )
    engine = make_engine(cfg.get("engine") or "coal", robot, Scene(()), self_collision=True)
    names = [link.name for link in robot.collision_links]
    pairs = tuple((names[a], names[b]) for a, b in engine.self_pairs)
    n = log.steps.height
    idx = np.unique(np.r_[np.arange(0, n, max(1, stride)), n - 1]) if n else np.zeros(0, int)
    q = np.asarray(log.steps["q"].to_list(), dtype=float)
    t = log.steps["t"].to_numpy()
    d = np.full(len(idx), np.inf)
    arg = np.full(len(idx), -1, dtype=np.intp)
    if pairs:
        for k, i in enumerate(idx):
            ds = np.asarray(engine.self_distances(q[i]), dtype=float)
            arg[k] = int(np.argmin(ds))
            d[k] = float(ds[arg[k]])
    return SelfSeries(t[idx], d, arg, pairs)


def _logged_self_min(log: Any) -> float | None:
    if "self_distance" not in log.steps.columns or log.steps.height == 0:
        return None
    d = log.steps["self_distance"].to_numpy().astype(float)
    d = d[np.isfinite(d)]
    return float(d.min()) if d.size else None


def _error_at(log: Any, t: float) -> float | None:
    """Tracking error [m] at the first step at or after sim time ``t``."""
    ts = log.steps["t"].to_numpy()
    i = int(np.searchsorted(ts, t - 1e-9))
    return float(log.steps["error"][i]) if i < len(ts) else None


def _unpreempted_mean(cu: np.ndarray) -> float | None:
    """Mean of the steps' ``compute_us`` without the preempted ones (:data:`PREEMPTED_FACTOR`)."""
    if not cu.size:
        return None
    kept = cu[cu <= PREEMPTED_FACTOR * float(np.median(cu))]
    return float(kept.mean()) if kept.size else None


def _late_error(log: Any) -> tuple[float | None, float]:
    """Max error after the warm-up [m] and the time it is above ``BLOCKED_ERROR_MIN_M`` [s]."""
    t = log.steps["t"].to_numpy()
    e = log.steps["error"].to_numpy()
    late = t >= CONVERGE_WITHIN_S
    if not late.any():
        return None, 0.0
    ts = float(log.meta.get("ts") or 0.0) or (float(np.median(np.diff(t))) if len(t) > 1 else 0.0)
    return float(e[late].max()), float((e[late] > BLOCKED_ERROR_MIN_M).sum() * ts)


@dataclass(frozen=True, slots=True)
class BeyondData:
    """Everything the report needs from the run logs.

    Attributes:
        table: One row per run (:func:`check_claims` lists the columns).
        obstacles: Per-obstacle minimum distances (``metrics.obstacle_table``).
        links: Per-link minimum distances (``metrics.link_table``).
        report: The ``baornn report`` table of the runs.
        logs: The run logs by run name.
        self_series: Recomputed self distances by run name.
    """

    table: pl.DataFrame
    obstacles: pl.DataFrame
    links: pl.DataFrame
    report: pl.DataFrame
    logs: Mapping[str, Any]
    self_series: Mapping[str, SelfSeries]


def beyond_table(mcaps: Sequence[Path]) -> BeyondData:
    """Read the run logs of ``make beyond`` and measure them (see :class:`BeyondData`)."""
    from baornn_cli.analysis import metrics
    from baornn_cli.runlog.reader import read_run
    from baornn_cli.runlog.runparams import run_config

    logs = [read_run(Path(p)) for p in mcaps]
    names = [Path(p).stem for p in mcaps]
    report = metrics.report_table(logs, names)
    extra: list[dict[str, Any]] = []
    series: dict[str, SelfSeries] = {}
    for log, name in zip(logs, names, strict=True):
        cfg = run_config(log.meta)
        s = self_distance_series(log)
        series[name] = s
        k = int(np.argmin(s.d)) if len(s.d) else -1
        late, blocked = _late_error(log)
        cu = log.steps["compute_us"].to_numpy() if log.steps.height else np.zeros(0)
        cu = cu[1:] if len(cu) > 1 else cu  # step 0 evaluates the start only
        extra.append({
            "run": name,
            "dmin_constraint": bool(cfg.get("dmin_constraint", True)),
            "self_collision": bool(cfg.get("self_collision", False)),
            "dself_min": float(cfg.get("dself_min", 0.005)),
            "compute_us_mean": float(cu.mean()) if cu.size else None,
            "compute_us_mean_unpreempted": _unpreempted_mean(cu),
            "error_max_late_m": late,
            "time_blocked_s": blocked,
            "self_min_distance_m": float(s.d[k]) if k >= 0 and np.isfinite(s.d[k]) else None,
            "t_self_min_s": float(s.t[k]) if k >= 0 else None,
            "self_pair": "|".join(s.pairs[s.pair[k]]) if k >= 0 and s.pair[k] >= 0 else None,
            "self_min_logged_m": _logged_self_min(log),
            "error_at_self_min_m": _error_at(log, float(s.t[k])) if k >= 0 else None,
        })  # fmt: skip
    schema = {"run": pl.String, "dmin_constraint": pl.Boolean, "self_collision": pl.Boolean,
              "dself_min": pl.Float64, "compute_us_mean": pl.Float64,
              "compute_us_mean_unpreempted": pl.Float64, "error_at_self_min_m": pl.Float64,
              "error_max_late_m": pl.Float64, "time_blocked_s": pl.Float64,
              "self_min_distance_m": pl.Float64, "t_self_min_s": pl.Float64,
              "self_pair": pl.String, "self_min_logged_m": pl.Float64}  # fmt: skip
    cols = ["run", "status", "steps", "trajectory", "Lambda", "d_min", "t_converge_s",
            "settled_error_rms_m", "settled_error_max_m", "min_distance_m", "steps_below_dmin",
            "compute_us_median"]  # fmt: skip
    t_fold = next((e["t_self_min_s"] for e in extra if e["run"] == "fold-free"), None)
    for e in extra:
        at = t_fold is not None and e["run"].startswith("fold-")
        s = series[e["run"]]
        i = int(np.argmin(np.abs(s.t - t_fold))) if at and len(s.t) else -1
        e["self_at_fold_m"] = float(s.d[i]) if i >= 0 and np.isfinite(s.d[i]) else None
        e["error_at_fold_m"] = (
            _error_at(logs[names.index(e["run"])], t_fold) if at and t_fold is not None else None
        )
    schema |= {"self_at_fold_m": pl.Float64, "error_at_fold_m": pl.Float64}
    table = report.select(cols).join(
        pl.DataFrame(extra, schema=schema, orient="row"), on="run", how="left"
    )
    return BeyondData(
        table,
        metrics.obstacle_table(logs, names),
        metrics.link_table(logs, names),
        report,
        dict(zip(names, logs, strict=True)),
        series,
    )


# ------------------------------------------------------------------ figures
FIGURES = {
    "ball": "beyond-ball.png",
    "arch": "beyond-arch.png",
    "two": "beyond-two.png",
    "fold": "beyond-fold.png",
}
"""The claim figures written next to REPORT.md."""


def _obstacle_series(log: Any, obstacle: str) -> np.ndarray | None:
    names = list(log.meta.get("obstacle_names") or log.meta.get("obstacles") or [])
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
            names = list(log.meta.get("obstacle_names") or log.meta.get("obstacles") or [])
            for o in names:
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
    return out


# ------------------------------------------------------------------ the report
def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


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
    claims = check_claims(data.table, data.obstacles)
    cost, cost_table = check_cost(data.table)
    figures = write_figures(data, out_md.parent)
    t = data.table
    statuses = ", ".join(f"{r} ({s})" for r, s in zip(t["run"], t["status"], strict=True))
    runs = _md_table(["run", "world"], [[f"`{r}`", RUNS.get(r, "—")] for r in t["run"].to_list()])
    obstacle_rows = [
        [o["run"], o["obstacle"], _mm(o["min_distance_m"]), f"{o['t_s']:.2f}", o["link"] or "—"]
        for o in data.obstacles.iter_rows(named=True)
    ]
    self_rows = [
        [
            r["run"],
            "on" if r["self_collision"] else "off",
            _mm(r["self_min_distance_m"]),
            (r["self_pair"] or "—").replace("|", "\\|"),  # a table cell
            "—" if r["t_self_min_s"] is None else f"{r['t_self_min_s']:.2f}",
            _mm(r["self_min_logged_m"]),
        ]
        for r in t.iter_rows(named=True)
    ]
    cost_rows = _cost_rows(_row(t, DEFAULT_RUN), cost_table)
    fig_lines = [f"![claim {k}]({p.name})" for k, p in figures.items()]
    text = "\n".join(
        [
            "# Worlds beyond the paper (issue 12)",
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
            _md_table(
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
            _md_table(["run", "obstacle", "min distance", "t [s]", "link"], obstacle_rows),
            "",
            "## Self distance",
            "",
            _md_table(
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
