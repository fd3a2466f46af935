"""Joint motion of one run: speeds against the URDF's velocity limits, accelerations, jerks.

Everything is recomputed from the logged ``q`` (never from the controller), with the start
pose (metadata ``q0``) before step 0 and the arm at rest before that, so the first step
counts. Differences, per joint, with ``Ts`` the control period:

- speed ``|q_k - q_{k-1}| / Ts`` (1-step difference: what the controller commands);
- acceleration and jerk from **1-step differences**: ``|Δ²q| / Ts²``, ``|Δ³q| / Ts³``;
- acceleration and jerk from **10-ms differences** (``n = round(0.01 / Ts)`` steps):
  ``|q_{k+n} - 2 q_k + q_{k-n}| / (n Ts)²`` and the third difference over ``n`` steps over
  ``(n Ts)³``: the rates a drive filtering at ~100 Hz sees, not the 1-ms ripple.

A joint runs *above its limit* at a step whose speed exceeds ``(1 + 1e-9) v_max``; a run
is *executable* when no joint ever does (``qdot_max_ratio <= 1``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.steps import RunLogLike, list_array, step_period
from baornn_cli.runlog.runparams import run_config
from baornn_cli.sim.motion_stats import OVER_TOL

__all__ = [
    "JOINT_COLUMNS",
    "WINDOW_S",
    "joint_motion_table",
    "motion_metrics",
    "velocity_limits",
]

ACCEL_KEYS = (
    "qddot_max_rad_s2",
    "qddot_10ms_max_rad_s2",
    "jerk_max_rad_s3",
    "jerk_10ms_max_rad_s3",
)
MOTION_KEYS = (
    "qdot_max_rad_s", "qdot_max_joint", "qdot_max_ratio", "qdot_ratio_joint", "t_qdot_ratio_s",
    "time_over_velocity_limit_s", "executable", "unlimited_joints", *ACCEL_KEYS,
)  # fmt: skip
"""The run-level keys :func:`motion_metrics` fills (besides the two run options)."""

WINDOW_S = 0.01
"""The longer difference of accelerations and jerks [s] (10 ms)."""

JOINT_COLUMNS: dict[str, Any] = {
    "run": pl.String,
    "joint": pl.String,
    "velocity_limit_rad_s": pl.Float64,
    "qdot_max_rad_s": pl.Float64,
    "qdot_max_ratio": pl.Float64,
    "t_qdot_max_s": pl.Float64,
    "time_over_velocity_limit_s": pl.Float64,
    "qddot_max_rad_s2": pl.Float64,
    "qddot_10ms_max_rad_s2": pl.Float64,
    "jerk_max_rad_s3": pl.Float64,
    "jerk_10ms_max_rad_s3": pl.Float64,
}
"""The per-joint table (JSON ``joint_motion``): the run's keys of the same names, per joint."""


def velocity_limits(meta: Mapping[str, Any]) -> np.ndarray | None:
    """The URDF's velocity limits recorded in the metadata (inf: none), or None if absent."""
    v = meta.get("joint_velocity")
    if v is None:
        return None
    return np.array([math.inf if x is None else float(x) for x in v], dtype=float)


def _with_start(log: RunLogLike) -> np.ndarray:
    """``q`` with the start pose before step 0 (and once more: at rest before it)."""
    q = list_array(log.steps, "q")
    q0 = log.meta.get("q0")
    if q0 is None or len(q0) != q.shape[1]:
        return q
    start = np.asarray(q0, dtype=float)[None, :]
    return np.vstack([start, start, q])


def _peaks(d: np.ndarray, scale: float) -> np.ndarray:
    """Per-joint max of ``|d| / scale`` (NaN without rows)."""
    if d.shape[0] == 0:
        return np.full(d.shape[1], math.nan)
    return np.abs(d).max(axis=0) / scale


def _joint_values(log: RunLogLike) -> dict[str, Any] | None:
    """Per-joint arrays of every metric, or None for a run without steps."""
    if log.steps.height == 0:
        return None
    ts = step_period(log)
    q = _with_start(log)
    lead = q.shape[0] - log.steps.height  # rows before step 0 (0 or 2)
    m = q.shape[1]
    speed = np.abs(np.diff(q, axis=0))[max(lead - 1, 0) :] / ts  # one per step
    t = log.steps["t"].to_numpy()[-len(speed) :] if len(speed) else np.zeros(0)
    limit = velocity_limits(log.meta)
    if limit is None or len(limit) != m:
        limit = np.full(m, math.nan)
    n = max(1, round(WINDOW_S / ts))
    d2 = q[2:] - 2 * q[1:-1] + q[:-2]
    d3 = q[3:] - 3 * q[2:-1] + 3 * q[1:-2] - q[:-3]
    d2n = q[2 * n :] - 2 * q[n:-n] + q[: -2 * n] if len(q) > 2 * n else np.zeros((0, m))
    d3n = (
        q[3 * n :] - 3 * q[2 * n : -n] + 3 * q[n : -2 * n] - q[: -3 * n]
        if len(q) > 3 * n
        else np.zeros((0, m))
    )
    finite = np.isfinite(limit)
    over = speed > np.where(finite, limit, math.inf) * (1 + OVER_TOL)
    i_peak = np.argmax(speed, axis=0) if len(speed) else np.zeros(m, int)
    peak = _peaks(speed, 1.0)
    ratio = np.where(finite, peak / np.where(finite, limit, 1.0), math.nan)
    return {
        "velocity_limit_rad_s": limit,
        "qdot_max_rad_s": peak,
        "qdot_max_ratio": ratio,
        "t_qdot_max_s": t[i_peak] if len(t) else np.full(m, math.nan),
        "time_over_velocity_limit_s": over.sum(axis=0) * ts,
        "any_over_s": float(over.any(axis=1).sum() * ts),
        "qddot_max_rad_s2": _peaks(d2, ts**2),
        "qddot_10ms_max_rad_s2": _peaks(d2n, (n * ts) ** 2),
        "jerk_max_rad_s3": _peaks(d3, ts**3),
        "jerk_10ms_max_rad_s3": _peaks(d3n, (n * ts) ** 3),
    }


def _names(log: RunLogLike, m: int) -> list[str]:
    names = list(log.meta.get("joint_names") or [])
    return names if len(names) == m else [str(j) for j in range(m)]


def motion_metrics(log: RunLogLike) -> dict[str, Any]:
    """The run's joint-motion keys of :data:`~baornn_cli.analysis.report_keys.JSON_KEYS`.

    Peaks are over the joints; the ratio and the verdict consider the joints with a
    velocity limit (None if none has one or the log does not record them).
    """
    cfg = run_config(log.meta)
    out: dict[str, Any] = {
        "velocity_limits": cfg.get("velocity_limits"),
        "velocity_scale": cfg.get("velocity_scale"),
        **dict.fromkeys(MOTION_KEYS),
    }  # fmt: skip
    v = _joint_values(log)
    if v is None:
        return out
    names = _names(log, len(v["qdot_max_rad_s"]))
    j = int(np.nanargmax(v["qdot_max_rad_s"]))
    out.update(qdot_max_rad_s=float(v["qdot_max_rad_s"][j]), qdot_max_joint=names[j])
    for key in ACCEL_KEYS:
        out[key] = float(np.nanmax(v[key])) if np.isfinite(v[key]).any() else None
    ratio = v["qdot_max_ratio"]
    if np.isfinite(ratio).any():
        r = int(np.nanargmax(ratio))
        free = [
            n for n, lim in zip(names, v["velocity_limit_rad_s"], strict=True) if lim == math.inf
        ]
        out.update(
            qdot_max_ratio=float(ratio[r]),
            qdot_ratio_joint=names[r],
            t_qdot_ratio_s=float(v["t_qdot_max_s"][r]),
            time_over_velocity_limit_s=v["any_over_s"],
            executable=v["any_over_s"] == 0.0,
            unlimited_joints=", ".join(free),
        )
    return out


def joint_motion_table(logs: Sequence[RunLogLike], names: Sequence[str]) -> pl.DataFrame:
    """One row per run and joint: the columns of :data:`JOINT_COLUMNS`."""
    rows: list[dict[str, Any]] = []
    for log, run in zip(logs, names, strict=True):
        v = _joint_values(log)
        if v is None:
            continue
        for j, joint in enumerate(_names(log, len(v["qdot_max_rad_s"]))):
            row: dict[str, Any] = {"run": run, "joint": joint}
            for key in list(JOINT_COLUMNS)[2:]:
                x = float(v[key][j])
                row[key] = x if math.isfinite(x) else None
            rows.append(row)
    return pl.DataFrame(rows, schema=JOINT_COLUMNS, orient="row")
