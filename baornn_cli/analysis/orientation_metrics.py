"""Orientation-error metrics of a run with an orientation task, in degrees.

Read from the log's ``orientation_error`` field (the angle between the reference and the
end-effector frame); a position-only run has none of them (every key null). In such a run
*convergence* needs both bands: the first step from which ``error <= settle_tol`` and
``orientation_error <= settle_tol_deg`` hold at every remaining step
(:func:`settle_errors`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from baornn_cli.analysis.steps import RunLogLike

__all__ = ["DEFAULT_SETTLE_TOL_DEG", "orientation_errors", "orientation_metrics", "settle_errors"]

DEFAULT_SETTLE_TOL_DEG = 1.0
"""Default orientation band of convergence [degrees] (``baornn report --settle-tol-deg``)."""

_STATS = ("rms", "mean", "median", "max")


def orientation_errors(log: RunLogLike) -> np.ndarray | None:
    """The logged orientation error per step [rad], shape (N,); None for a position-only run."""
    if "orientation_error" not in log.steps.columns:
        return None
    o = log.steps["orientation_error"].cast(float).fill_null(math.nan).to_numpy()
    return None if o.size == 0 or np.isnan(o).all() else o


def settle_errors(
    log: RunLogLike, error: np.ndarray, settle_tol: float, settle_tol_deg: float
) -> tuple[np.ndarray, float]:
    """The per-step values and band whose settle index is the run's convergence.

    Position-only: ``(error, settle_tol)``. With orientation: the larger of the two errors
    in units of their bands, ``max(error / settle_tol, theta / settle_tol_deg)``, and 1.
    """
    o = orientation_errors(log)
    if o is None:
        return error, settle_tol
    return np.maximum(error / settle_tol, np.degrees(o) / settle_tol_deg), 1.0


def _stats(o: np.ndarray, prefix: str) -> dict[str, float | None]:
    if not o.size:
        return {f"{prefix}orientation_error_{k}_deg": None for k in _STATS}
    values = (math.sqrt(float(np.mean(o**2))), float(o.mean()), float(np.median(o)), float(o.max()))
    return {f"{prefix}orientation_error_{k}_deg": v for k, v in zip(_STATS, values, strict=True)}


def orientation_metrics(
    log: RunLogLike, settled_from: int | None, settle_tol_deg: float = DEFAULT_SETTLE_TOL_DEG
) -> dict[str, Any]:
    """The orientation keys of the report (``JSON_KEYS``, section ``orientation``).

    Args:
        log: A decoded run log.
        settled_from: The run's settle index (None: never converged).
        settle_tol_deg: The orientation band [degrees].
    """
    o = orientation_errors(log)
    if o is None:
        out: dict[str, Any] = {"settle_tol_deg": None, "orientation_error_final_deg": None}
        out.update(_stats(np.zeros(0), ""))
        out.update(_stats(np.zeros(0), "settled_"))
        return out
    deg = np.degrees(o)
    out = {"settle_tol_deg": float(settle_tol_deg), "orientation_error_final_deg": float(deg[-1])}
    out.update(_stats(deg, ""))
    out.update(_stats(deg[settled_from:] if settled_from is not None else np.zeros(0), "settled_"))
    return out
