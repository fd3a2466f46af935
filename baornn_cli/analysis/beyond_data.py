"""Measuring the run logs of ``make beyond``: the run table, self distances, the step cost.

:func:`beyond_table` reads the logs into the tables that
:func:`~baornn_cli.analysis.beyond_claims.check_claims` judges; :func:`self_distance_series`
recomputes a run's self distances from its logged joint values with the engine's self pairs
(the run without self-collision logs none); :func:`check_cost` compares each world's mean
control step with the default scene's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.beyond_arms import ARM_COLUMNS, ARM_RUNS, arm_rows
from baornn_cli.analysis.beyond_claims import BLOCKED_ERROR_MIN_M, DEFAULT_RUN, row_of
from baornn_cli.analysis.beyond_orientation import hand_range_deg
from baornn_cli.analysis.paper import CONVERGE_WITHIN_S, NOT_TESTED, Claim, verdict
from baornn_cli.analysis.steps import step_period

__all__ = [
    "COST_MAX_RATIO",
    "COST_MAX_RATIO_SELF",
    "PREEMPTED_FACTOR",
    "SELF_STRIDE",
    "BeyondData",
    "SelfSeries",
    "beyond_table",
    "check_cost",
    "self_distance_series",
]

COST_MAX_RATIO = 1.5
"""A beyond world's mean control step may cost at most this times the default scene's."""
COST_MAX_RATIO_SELF = 2.0
"""... and at most this with self-collision on (21 more pairs on the iiwa)."""
COST_MAX_RATIO_ARMS = 2.0
"""... and at most this for the two-arm worlds (:data:`ARM_RUNS`: two 7-link arms, 49 and more
arm–arm pairs, 14 or 15 joints)."""
SELF_STRIDE = 10
"""Self distances are recomputed from the logged q on every this-many-th step (and the last)."""
PREEMPTED_FACTOR = 10.0
"""A step that took more than this times its run's median ``compute_us`` was preempted (the
process descheduled: on a loaded machine ~3 % of the steps take > 1 ms, and they make up
most of the plain mean); the cost verdict uses the mean of the other steps."""


def check_cost(table: pl.DataFrame) -> tuple[Claim, pl.DataFrame]:
    """Mean control step of each world against :data:`DEFAULT_RUN`: the verdict and the table.

    Every run but the reference is held to :data:`COST_MAX_RATIO` times the reference's mean
    ``compute_us`` without preempted steps (``compute_us_mean_unpreempted``, see
    :data:`PREEMPTED_FACTOR`; :data:`COST_MAX_RATIO_SELF` with self-collision on,
    :data:`COST_MAX_RATIO_ARMS` for the two-arm worlds).

    Args:
        table: Needs ``run``, ``compute_us_mean``, ``compute_us_mean_unpreempted``,
            ``compute_us_median``, ``self_collision``.

    Returns:
        The claim and a table ``run, compute_us_mean, compute_us_mean_unpreempted,
        compute_us_median, ratio, ratio_median, limit, ok``.
    """
    ref = row_of(table, DEFAULT_RUN)
    schema = {"run": pl.String, "compute_us_mean": pl.Float64,
              "compute_us_mean_unpreempted": pl.Float64, "compute_us_median": pl.Float64,
              "ratio": pl.Float64, "ratio_median": pl.Float64, "limit": pl.Float64,
              "ok": pl.Boolean}  # fmt: skip
    title = (
        f"Each world's mean control step ≤ {COST_MAX_RATIO:g}× the default scene's "
        f"(self-collision ≤ {COST_MAX_RATIO_SELF:g}×, two arms ≤ {COST_MAX_RATIO_ARMS:g}×)"
    )
    if ref is None or not ref["compute_us_mean_unpreempted"]:
        return Claim(title, NOT_TESTED, (f"no {DEFAULT_RUN} run",)), pl.DataFrame(schema=schema)
    rows, ev, ok = [], [], []
    for r in table.filter(pl.col("run") != DEFAULT_RUN).iter_rows(named=True):
        limit = COST_MAX_RATIO_SELF if r["self_collision"] else COST_MAX_RATIO
        limit = COST_MAX_RATIO_ARMS if r["run"] in ARM_RUNS else limit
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
    return Claim(title, verdict(ok), tuple(ev)), pl.DataFrame(rows, schema=schema, orient="row")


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
    from baornn_cli.robot.loader import load_robot_of
    from baornn_cli.runlog.runparams import run_config

    cfg = run_config(log.meta)
    if cfg.get("robots") or cfg.get("tasks"):  # several robots or tasks: composed as the run did
        from baornn_cli.inputs.config import RunConfig
        from baornn_cli.sim.assembly import assemble

        robot = assemble(RunConfig.from_dict(cfg)).robot
    else:
        robot = load_robot_of(cfg)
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
    return float(e[late].max()), float((e[late] > BLOCKED_ERROR_MIN_M).sum() * step_period(log))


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
            "error_at_self_min_m": _error_at(log, float(s.t[k])) if k >= 0 else None,
            "hand_range_deg": hand_range_deg(log),
        })  # fmt: skip
    schema = {"run": pl.String, "dmin_constraint": pl.Boolean, "self_collision": pl.Boolean,
              "dself_min": pl.Float64, "compute_us_mean": pl.Float64,
              "compute_us_mean_unpreempted": pl.Float64, "error_at_self_min_m": pl.Float64,
              "error_max_late_m": pl.Float64, "time_blocked_s": pl.Float64,
              "self_min_distance_m": pl.Float64, "t_self_min_s": pl.Float64,
              "self_pair": pl.String, "hand_range_deg": pl.Float64}  # fmt: skip
    cols = ["run", "status", "steps", "trajectory", "Lambda", "d_min", "t_converge_s",
            "settled_error_rms_m", "settled_error_p99_m", "min_distance_m", "steps_below_dmin",
            "compute_us_median", "settled_orientation_error_rms_deg", "qdot_max_ratio",
            "qdot_ratio_joint", "time_over_velocity_limit_s", "qddot_max_rad_s2",
            "qddot_10ms_max_rad_s2"]  # fmt: skip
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
    # The logged self_distance minimum is the report's (None with self-collision off).
    logged = pl.col("self_min_distance_m").alias("self_min_logged_m")
    table = report.select(*cols, logged).join(
        pl.DataFrame(extra, schema=schema, orient="row"), on="run", how="left"
    )
    arms = arm_rows(dict(zip(names, logs, strict=True)))
    table = table.join(
        pl.DataFrame(arms, schema={"run": pl.String, **ARM_COLUMNS}, orient="row"),
        on="run",
        how="left",
    )
    return BeyondData(
        table,
        metrics.obstacle_table(logs, names),
        metrics.link_table(logs, names),
        report,
        dict(zip(names, logs, strict=True)),
        series,
    )
