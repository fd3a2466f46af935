"""Run-log metrics: one row per run, as polars tables (returned, never printed).

Every function here is pure: it reads the decoded ``/baornn/step`` columns of a
run log (see ``runlog.read_run``) and its ``baornn.run`` metadata, and
returns numbers. Rendering to text lives in :mod:`baornn_cli.analysis.report`.

Conventions (docs/method.md, "Report definitions"; every key in ``report.JSON_KEYS``):

- A step is *settled* from the first time after which ``error <= settle_tol``
  holds at every remaining step (as in ``runstats``); ``t_converge_s`` is the sim
  time of that step.
- *Below d_min* means ``min_distance < d_min``; a *collision* means
  ``min_distance <= 0``; a collision *episode* is a maximal run of consecutive
  collision steps.
- Time spent in a condition is (number of steps) × ``Ts``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np
import polars as pl

from baornn_cli.runlog.runparams import PARAM_COLUMNS, joint_limits, run_params

__all__ = [
    "DEFAULT_SETTLE_TOL",
    "GROUP_CONFIG",
    "PARAM_COLUMNS",
    "RunLogLike",
    "distance_metrics",
    "episodes",
    "group_runs",
    "joint_limit_metrics",
    "link_table",
    "list_width",
    "obstacle_table",
    "report_table",
    "run_metrics",
    "run_row",
    "settle_index",
    "step_period",
    "tracking_metrics",
]

DEFAULT_SETTLE_TOL = 0.003
"""Default convergence band [m] (the band ``baornn run``'s acceptance uses)."""


class RunLogLike(Protocol):
    """What the metrics need from a run log (``runlog.RunLog`` satisfies it)."""

    @property
    def meta(self) -> Mapping[str, Any]: ...  # noqa: D102
    @property
    def result(self) -> Mapping[str, Any] | None: ...  # noqa: D102
    @property
    def status(self) -> str: ...  # noqa: D102
    @property
    def steps(self) -> pl.DataFrame: ...  # noqa: D102


def step_period(log: RunLogLike) -> float:
    """Return the control period Ts [s]: from the config, else the median step of ``t``."""
    ts = run_params(log.meta)["Ts"]
    if ts is not None and ts > 0:
        return float(ts)
    t = log.steps["t"].to_numpy()
    return float(np.median(np.diff(t))) if t.size > 1 else math.nan


def list_width(s: pl.Series) -> int:
    """Return the longest list length of a list column (0 if empty)."""
    n = s.list.len().max() if len(s) else 0
    return int(n) if isinstance(n, int) else 0


def _vec(steps: pl.DataFrame, col: str, width: int | None = None) -> np.ndarray:
    """Return a list column as a (N, width) float array."""
    s = steps[col]
    if width is None:
        width = list_width(s)
    if len(s) == 0 or width == 0:
        return np.zeros((len(s), width))
    return s.list.to_array(width).to_numpy().astype(float, copy=False).reshape(len(s), width)


def settle_index(error: np.ndarray, tol: float) -> int | None:
    """Return the first index from which ``error <= tol`` at every step, or None if never.

    Args:
        error: Tracking error per step [m], shape (N,).
        tol: Convergence band [m].

    """
    bad = np.flatnonzero(~(error <= tol))  # NaN counts as outside the band
    if bad.size == 0:
        return 0 if error.size else None
    idx = int(bad[-1]) + 1
    return idx if idx < error.size else None


def episodes(mask: np.ndarray) -> int:
    """Return the number of maximal runs of consecutive True values in ``mask``."""
    m = np.asarray(mask, dtype=np.int8)
    return int(np.count_nonzero(np.diff(m, prepend=0) == 1))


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


def tracking_metrics(log: RunLogLike, settle_tol: float = DEFAULT_SETTLE_TOL) -> dict[str, Any]:
    """Return the tracking-error metrics of one run (keys: see ``report.JSON_KEYS``).

    Args:
        log: A decoded run log.
        settle_tol: Convergence band [m].

    """
    steps = log.steps
    e = steps["error"].to_numpy().astype(float)
    t = steps["t"].to_numpy().astype(float)
    comp = _vec(steps, "x_ref", 3) - _vec(steps, "x_ee", 3)
    out: dict[str, Any] = _error_stats(e, comp, "")
    out["error_final_m"] = float(e[-1]) if e.size else None
    out["settle_tol_m"] = float(settle_tol)
    k = settle_index(e, settle_tol)
    out["t_converge_s"] = None if k is None else float(t[k])
    out["settled_steps"] = 0 if k is None else int(e.size - k)
    sl = slice(k if k is not None else e.size, None)
    out.update(_error_stats(e[sl], comp[sl], "settled_"))
    # The second half of the run: the settled statistics start where the error has just
    # entered the band (so their max is about settle_tol); these do not depend on it.
    late = t >= t[-1] / 2 if t.size else np.zeros(0, dtype=bool)
    out["late_error_rms_m"] = float(np.sqrt(np.mean(e[late] ** 2))) if late.any() else None
    out["late_error_max_m"] = float(e[late].max()) if late.any() else None
    return out


def distance_metrics(log: RunLogLike) -> dict[str, Any]:
    """Return the clearance and joint-limit metrics of one run (keys: ``JSON_KEYS``)."""
    steps, meta = log.steps, log.meta
    d = steps["min_distance"].to_numpy().astype(float)
    t = steps["t"].to_numpy().astype(float)
    n, ts = d.size, step_period(log)
    dmin = run_params(meta)["d_min"]
    out: dict[str, Any] = {}
    if n:
        i = int(np.argmin(d))
        ld = _vec(steps, "link_distances")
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
    q = _vec(log.steps, "q")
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


def run_metrics(log: RunLogLike) -> dict[str, Any]:
    """Return steps, duration, acceptance and step compute time of one run."""
    s = log.steps
    n = s.height
    agg = s.select(
        accepted=pl.col("accepted").cast(pl.Float64).mean(),
        cu_med=pl.col("compute_us").cast(pl.Float64).median(),
        cu_p99=pl.col("compute_us").cast(pl.Float64).quantile(0.99, "linear"),
        t_end=pl.col("t").max(),
        g_up=(pl.col("objective").diff() > 0).sum(),
    ).row(0, named=True)
    return {
        "status": log.status,
        "steps": n,
        "duration_s": agg["t_end"] if n else None,
        "accepted_fraction": agg["accepted"] if n else None,
        "objective_increases": int(agg["g_up"] or 0),
        "compute_us_median": agg["cu_med"] if n else None,
        "compute_us_p99": agg["cu_p99"] if n else None,
    }


def run_row(log: RunLogLike, name: str, settle_tol: float = DEFAULT_SETTLE_TOL) -> dict[str, Any]:
    """Return every metric of one run as one flat dict (the JSON report's run object)."""
    row: dict[str, Any] = {"run": name}
    row.update(run_params(log.meta))
    row.update(run_metrics(log))
    row.update(tracking_metrics(log, settle_tol))
    row.update(distance_metrics(log))
    return row


def report_table(
    logs: Sequence[RunLogLike], names: Sequence[str], settle_tol: float = DEFAULT_SETTLE_TOL
) -> pl.DataFrame:
    """Return one row per run with every metric (columns: ``report.JSON_KEYS``)."""
    from baornn_cli.analysis.report import JSON_KEYS

    rows = [run_row(log, name, settle_tol) for log, name in zip(logs, names, strict=True)]
    schema = {k: spec[0] for k, spec in JSON_KEYS.items()}
    return pl.DataFrame(rows, schema=schema, orient="row")


def link_table(logs: Sequence[RunLogLike], names: Sequence[str]) -> pl.DataFrame:
    """Return the per-link minimum distance, long format: run, link, min_distance_m, t_s."""
    rows: list[dict[str, Any]] = []
    for log, name in zip(logs, names, strict=True):
        ld = _vec(log.steps, "link_distances")
        if ld.shape[0] == 0:
            continue
        t = log.steps["t"].to_numpy()
        links = list(log.meta.get("link_names") or [])
        for j in range(ld.shape[1]):
            i = int(np.argmin(ld[:, j]))
            link = links[j] if j < len(links) else str(j)
            rows.append(
                {"run": name, "link": link, "min_distance_m": float(ld[i, j]), "t_s": float(t[i])}
            )
    schema = {"run": pl.String, "link": pl.String, "min_distance_m": pl.Float64, "t_s": pl.Float64}
    return pl.DataFrame(rows, schema=schema, orient="row")


def obstacle_table(logs: Sequence[RunLogLike], names: Sequence[str]) -> pl.DataFrame:
    """Return the per-obstacle minimum distance, long format (run, obstacle, ..., link).

    Columns run, obstacle, min_distance_m, t_s, link. Per obstacle (metadata
    ``obstacle_names`` order): the smallest logged ``obstacle_distances`` entry over the
    run, its sim time (the first step if tied) and the link closest to it then: the link
    whose logged distance equals it (its nearest obstacle is this one), None if every link
    is nearer to another obstacle at that step.
    """
    rows: list[dict[str, Any]] = []
    for log, name in zip(logs, names, strict=True):
        steps = log.steps
        if "obstacle_distances" not in steps.columns or steps.height == 0:
            continue
        od = _vec(steps, "obstacle_distances")
        ld = _vec(steps, "link_distances")
        t = steps["t"].to_numpy()
        obstacles = list(log.meta.get("obstacle_names") or log.meta.get("obstacles") or [])
        links = list(log.meta.get("link_names") or [])
        for o in range(od.shape[1]):
            i = int(np.argmin(od[:, o]))
            d = float(od[i, o])
            match = np.flatnonzero(ld[i] == d) if ld.shape[1] else np.zeros(0, int)
            j = int(match[0]) if match.size else -1
            rows.append({
                "run": name,
                "obstacle": obstacles[o] if o < len(obstacles) else str(o),
                "min_distance_m": d,
                "t_s": float(t[i]),
                "link": None if j < 0 else (links[j] if j < len(links) else str(j)),
            })  # fmt: skip
    schema = {"run": pl.String, "obstacle": pl.String, "min_distance_m": pl.Float64,
              "t_s": pl.Float64, "link": pl.String}  # fmt: skip
    return pl.DataFrame(rows, schema=schema, orient="row")


GROUP_CONFIG = "config"
"""``group_by`` value meaning: every parameter except the seed."""


def group_runs(table: pl.DataFrame, by: str | Sequence[str]) -> pl.DataFrame:
    """Summarise runs sharing ``by`` (e.g. the same config over seeds): mean and std.

    Args:
        table: The output of ``report_table``.
        by: Column name(s) to group on; ``"config"`` means every parameter but the seed.

    Returns:
        One row per group: the ``by`` columns, ``n_runs``, and ``<col>_mean`` /
        ``<col>_std`` (sample std, null for a single run) for every numeric column.

    Raises:
        KeyError: If a ``by`` column is not in the table.

    """
    keys = (
        [c for c in PARAM_COLUMNS if c != "seed"]
        if by == GROUP_CONFIG
        else ([by] if isinstance(by, str) else list(by))
    )
    missing = [k for k in keys if k not in table.columns]
    if missing:
        raise KeyError(", ".join(missing))
    numeric = [c for c, dt in table.schema.items() if dt.is_numeric() and c not in keys]
    aggs: list[pl.Expr] = [pl.len().alias("n_runs")]
    for c in numeric:
        aggs += [pl.col(c).mean().alias(f"{c}_mean"), pl.col(c).std().alias(f"{c}_std")]
    return table.group_by(keys, maintain_order=True).agg(aggs)
