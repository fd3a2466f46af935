"""The metrics of one run: tracking error, clearance, joint limits, run statistics.

Every function is pure: it reads the decoded ``/baornn/step`` columns of a run log and its
``baornn.run`` metadata and returns a dict keyed as in
:data:`~baornn_cli.analysis.report_keys.JSON_KEYS` (docs/method.md, "Report definitions").

Conventions:

- A step is *settled* from the first time after which ``error <= settle_tol``
  (and with an orientation task ``orientation_error <= settle_tol_deg``) holds at every
  remaining step (as in ``runstats``); ``t_converge_s`` is the sim time of that step.
- *Below d_min* means ``min_distance < d_min``; a *collision* means
  ``min_distance <= 0``; a collision *episode* is a maximal run of consecutive
  collision steps.
- Time spent in a condition is (number of steps) × ``Ts``.
- ``objective_increases`` (Theorem 1) does not trust the controller's logged ``objective``:
  it recomputes ``g = error + Lambda / min_distance**beta`` from the logged ``error`` and
  ``min_distance`` (the minimum over the links' distances) with the run's ``Lambda`` and
  ``beta`` (:func:`objective_values`), and counts the steps where g rises by more than
  :data:`OBJECTIVE_TOL` relative to ``max(1, |g|)`` (:func:`objective_increases`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.orientation_metrics import (
    DEFAULT_SETTLE_TOL_DEG,
    orientation_errors,
    orientation_metrics,
    settle_errors,
)
from baornn_cli.analysis.steps import (
    RunLogLike,
    episodes,
    list_array,
    settle_index,
    step_period,
)
from baornn_cli.inputs.orientation import DEFAULT_ORIENTATION_WEIGHT
from baornn_cli.runlog.runparams import joint_limits, run_config, run_params

__all__ = [
    "DEFAULT_BETA",
    "DEFAULT_SETTLE_TOL",
    "OBJECTIVE_TOL",
    "distance_metrics",
    "joint_limit_metrics",
    "objective_increases",
    "objective_values",
    "penalty_params",
    "run_metrics",
    "tracking_metrics",
]

DEFAULT_SETTLE_TOL = 0.003
"""Default convergence band [m] (the band ``baornn run``'s acceptance uses)."""

OBJECTIVE_TOL = 1e-9
"""Rise of the recomputed g that counts as an increase, relative to ``max(1, |g|)``.

The log's distances are queried apart from the controller's and may differ from the ones
it compared in the last bits (coal's warm start, <= 1e-12 m, i.e. ~1e-11 in g)."""

DEFAULT_BETA = 1.0
"""Penalty exponent of a run whose config has no ``beta`` (the ``RunConfig`` default)."""


def _error_stats(e: np.ndarray, comp: np.ndarray, prefix: str) -> dict[str, float | None]:
    """RMS/mean/median/max of ``e`` and per-axis RMS of ``comp`` (N,3), keyed with prefix."""
    if e.size == 0:
        keys = ("rms", "mean", "median", "max", "rms_x", "rms_y", "rms_z")
        return {f"{prefix}error_{k}_m": None for k in keys}
    s = pl.DataFrame({"e": e, "x": comp[:, 0], "y": comp[:, 1], "z": comp[:, 2]}).select(
        rms=(pl.col("e") ** 2).mean().sqrt(),
        mean=pl.col("e").mean(),
        median=pl.col("e").median(),
        max=pl.col("e").max(),
        rms_x=(pl.col("x") ** 2).mean().sqrt(),
        rms_y=(pl.col("y") ** 2).mean().sqrt(),
        rms_z=(pl.col("z") ** 2).mean().sqrt(),
    )
    return {f"{prefix}error_{k}_m": float(v) for k, v in s.row(0, named=True).items()}


def tracking_metrics(
    log: RunLogLike,
    settle_tol: float = DEFAULT_SETTLE_TOL,
    settle_tol_deg: float = DEFAULT_SETTLE_TOL_DEG,
) -> dict[str, Any]:
    """Return the tracking-error metrics of one run (keys: see ``JSON_KEYS``).

    Args:
        log: A decoded run log.
        settle_tol: Convergence band [m].
        settle_tol_deg: Orientation band of convergence [degrees] (runs with an
            orientation task; :mod:`~baornn_cli.analysis.orientation_metrics`).

    """
    steps = log.steps
    e = steps["error"].to_numpy().astype(float)
    t = steps["t"].to_numpy().astype(float)
    comp = list_array(steps, "x_ref", 3) - list_array(steps, "x_ee", 3)
    out: dict[str, Any] = _error_stats(e, comp, "")
    out["error_final_m"] = float(e[-1]) if e.size else None
    out["settle_tol_m"] = float(settle_tol)
    k = settle_index(*settle_errors(log, e, settle_tol, settle_tol_deg))
    out["t_converge_s"] = None if k is None else float(t[k])
    out["settled_steps"] = 0 if k is None else int(e.size - k)
    sl = slice(k if k is not None else e.size, None)
    settled = _error_stats(e[sl], comp[sl], "settled_")
    del settled["settled_error_max_m"]  # <= settle_tol by definition: it cannot tell runs apart
    out.update(settled)
    out["settled_error_p99_m"] = float(np.quantile(e[sl], 0.99)) if e[sl].size else None
    # The second half of the run: the settled statistics start where the error has just
    # entered the band (so their max is about settle_tol); these do not depend on it.
    late = t >= t[-1] / 2 if t.size else np.zeros(0, dtype=bool)
    out["late_error_rms_m"] = float(np.sqrt(np.mean(e[late] ** 2))) if late.any() else None
    out["late_error_max_m"] = float(e[late].max()) if late.any() else None
    out.update(orientation_metrics(log, k, settle_tol_deg))
    return out


def distance_metrics(log: RunLogLike) -> dict[str, Any]:
    """Return the clearance and joint-limit metrics of one run (keys: ``JSON_KEYS``)."""
    steps, meta = log.steps, log.meta
    d = steps["min_distance"].to_numpy().astype(float)
    t = steps["t"].to_numpy().astype(float)
    n, ts = d.size, step_period(log)
    dmin = run_params(meta)["d_min"]
    out: dict[str, Any] = {}
    if n and np.isfinite(d).any():  # no obstacles: every distance +inf, no closest approach
        i = int(np.argmin(d))
        ld = list_array(steps, "link_distances")
        names = list(meta.get("link_names") or [])
        j = int(np.argmin(ld[i])) if ld.shape[1] else -1
        out["min_distance_m"] = float(d[i])
        out["t_min_distance_s"] = float(t[i])
        out["min_distance_link"] = (names[j] if j < len(names) else str(j)) if j >= 0 else None
    else:
        out.update(min_distance_m=None, t_min_distance_s=None, min_distance_link=None)
    below = d < dmin if dmin is not None else None
    out["steps_below_dmin"] = None if below is None else int(below.sum())
    out["time_below_dmin_s"] = None if below is None else float(below.sum() * ts)
    out["fraction_below_dmin"] = None if below is None or not n else float(below.mean())
    hit = d <= 0.0
    out["collision_steps"] = int(hit.sum())
    out["time_in_collision_s"] = float(hit.sum() * ts)
    out["fraction_in_collision"] = float(hit.mean()) if n else None
    out["collision_episodes"] = episodes(hit)
    out["self_min_distance_m"] = _self_min(steps)
    out.update(joint_limit_metrics(log))
    return out


def _self_min(steps: pl.DataFrame) -> float | None:
    """Smallest logged ``self_distance`` [m]; None if self-collision was off (+inf) or unlogged."""
    if "self_distance" not in steps.columns or steps.height == 0:
        return None
    d = steps["self_distance"].to_numpy().astype(float)
    d = d[~np.isnan(d)]
    return float(d.min()) if d.size and np.isfinite(d.min()) else None


def joint_limit_metrics(log: RunLogLike) -> dict[str, Any]:
    """Return the closest approach to any joint limit: margin [rad or m], joint, time [s].

    The margin is ``min over steps and joints of min(q - lower, upper - q)``;
    negative means a limit was exceeded. All None if the log carries no limits.
    """
    none = {"joint_limit_margin": None, "joint_limit_joint": None, "t_joint_limit_s": None}
    limits = joint_limits(log.meta)
    if limits is None or log.steps.height == 0:
        return none
    q = list_array(log.steps, "q")
    lo, up = limits
    if q.shape[1] != lo.size:
        return none
    margin = np.minimum(q - lo, up - q)
    if not np.isfinite(margin).any():
        return none
    i, j = np.unravel_index(int(np.nanargmin(margin)), margin.shape)
    names = list(log.meta.get("joint_names") or [])
    return {
        "joint_limit_margin": float(margin[i, j]),
        "joint_limit_joint": names[j] if j < len(names) else str(j),
        "t_joint_limit_s": float(log.steps["t"][int(i)]),
    }


def penalty_params(meta: Mapping[str, Any]) -> tuple[float | None, float]:
    """Return the run's ``(Lambda, beta)`` from its ``baornn.run`` metadata.

    ``Lambda`` as the report's ``Lambda`` column reads it (run-file key ``lambda``; None if
    not recorded); ``beta`` from the config's ``beta`` (or ``params.beta``, or the metadata),
    :data:`DEFAULT_BETA` if absent.
    """
    cfg = run_config(meta)
    params = cfg.get("params", {})
    scopes = [cfg, params if isinstance(params, Mapping) else {}, meta]
    beta = next((s["beta"] for s in scopes if s.get("beta") is not None), DEFAULT_BETA)
    return run_params(meta)["Lambda"], float(beta)


def objective_values(log: RunLogLike) -> np.ndarray | None:
    """Return g per step recomputed from the log, not read from its ``objective`` field.

    ``g = error + Lambda / min_distance**beta`` (paper eq. 13, as
    ``control.objective.Objective``): ``+inf`` where ``min_distance <= 0`` with
    ``Lambda > 0`` (contact), ``g = error`` for ``Lambda = 0``; ``min_distance`` is the
    logged minimum over the links' distances (and the arm–arm distance in a run of several
    robots). With an orientation task ``error`` is the weighted pose error
    ``hypot(error, w_o orientation_error)`` (``OrientedObjective``). None if the metadata has
    no ``Lambda``.
    """
    lam, beta = penalty_params(log.meta)
    if lam is None:
        return None
    e = log.steps["error"].to_numpy().astype(float)
    o = orientation_errors(log)
    if o is not None:
        w = run_config(log.meta).get("orientation_weight", DEFAULT_ORIENTATION_WEIGHT)
        e = np.hypot(e, float(w) * o)
    if lam == 0.0:
        return e
    d = log.steps["min_distance"].to_numpy().astype(float)
    if "arm_distance" in log.steps.columns:  # several robots: the objective's d sees both
        arm = log.steps["arm_distance"].cast(float).fill_null(np.nan).to_numpy()
        d = np.where(np.isnan(arm), d, np.fmin(d, arm))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        penalty = np.where(d > 0.0, lam / np.where(d > 0.0, d, 1.0) ** beta, math.inf)
    return e + np.where(np.isnan(d), math.nan, penalty)


def objective_increases(log: RunLogLike) -> int | None:
    """Return the number of steps whose recomputed g exceeds the previous step's.

    A step counts when ``g_k > g_{k-1} + OBJECTIVE_TOL * max(1, |g_{k-1}|)``, g from
    :func:`objective_values` (so entering contact, finite -> +inf, counts; staying in it
    does not). None if g cannot be recomputed (no ``Lambda`` in the metadata).
    """
    g = objective_values(log)
    if g is None:
        return None
    prev, cur = g[:-1], g[1:]
    with np.errstate(invalid="ignore"):
        rise = cur > prev + OBJECTIVE_TOL * np.maximum(1.0, np.abs(prev))
    return int(np.count_nonzero(rise))


def run_metrics(log: RunLogLike) -> dict[str, Any]:
    """Return steps, duration, acceptance, Theorem 1 increases and step compute time."""
    s = log.steps
    n = s.height
    agg = s.select(
        accepted=pl.col("accepted").cast(pl.Float64).mean(),
        cu_med=pl.col("compute_us").cast(pl.Float64).median(),
        cu_p99=pl.col("compute_us").cast(pl.Float64).quantile(0.99, "linear"),
        t_end=pl.col("t").max(),
    ).row(0, named=True)
    return {
        "status": log.status,
        "steps": n,
        "duration_s": agg["t_end"] if n else None,
        "accepted_fraction": agg["accepted"] if n else None,
        "objective_increases": objective_increases(log),
        "compute_us_median": agg["cu_med"] if n else None,
        "compute_us_p99": agg["cu_p99"] if n else None,
    }
