"""Report metrics of runs of several robots or tasks: the arm–arm minimum and each task's error.

``arm_*`` keys are fixed columns of the report (:data:`~baornn_cli.analysis.report_keys.JSON_KEYS`;
null in a run of one robot). Per-task keys are ``task<j>_...`` for j = 1..T
(:data:`~baornn_cli.analysis.report_keys.TASK_KEYS`), columns the report adds when a log has
several tasks, from the log's ``task_error`` field (each task's ``||x_ref,j - f_j(q)||``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from baornn_cli.analysis.steps import RunLogLike, list_array, settle_index, step_period

__all__ = ["arm_metrics", "task_count", "task_metrics"]


def arm_metrics(log: RunLogLike, dmin: float | None) -> dict[str, Any]:
    """The arm–arm minimum over the run, when, and the steps below d_min and in contact."""
    none = dict.fromkeys(
        ("arm_distance_min_m", "t_arm_distance_min_s", "arm_steps_below_dmin",
         "arm_collision_steps"),
    )  # fmt: skip
    steps = log.steps
    if "arm_distance" not in steps.columns or steps.height == 0:
        return none
    d = steps["arm_distance"].cast(float).fill_null(np.nan).to_numpy()
    if np.isnan(d).all():
        return none
    i = int(np.nanargmin(d))
    return {
        "arm_distance_min_m": float(d[i]),
        "t_arm_distance_min_s": float(steps["t"][i]),
        "arm_steps_below_dmin": None if dmin is None else int((d < dmin).sum()),
        "arm_collision_steps": int((d <= 0.0).sum()),
    }


def task_count(log: RunLogLike) -> int:
    """T: the number of tasks the log's per-task fields carry (0: one task, no such fields)."""
    if "task_error" not in log.steps.columns or log.steps.height == 0:
        return 0
    return list_array(log.steps, "task_error").shape[1]


def task_metrics(log: RunLogLike, settle_tol: float) -> dict[str, Any]:
    """Each task's end effector and error statistics, keys ``task<j>_...`` (empty for one)."""
    n = task_count(log)
    if n == 0:
        return {}
    e = list_array(log.steps, "task_error", n)
    t = log.steps["t"].to_numpy().astype(float)
    late = t >= t[-1] / 2
    tasks = list(log.meta.get("tasks") or [])
    out: dict[str, Any] = {}
    for j in range(n):
        ej, p = e[:, j], f"task{j + 1}_"
        k = settle_index(ej, settle_tol)
        out[p + "ee_link"] = tasks[j]["ee_link"] if j < len(tasks) else None
        out[p + "error_rms_m"] = float(np.sqrt(np.mean(ej**2)))
        out[p + "error_mean_m"] = float(ej.mean())
        out[p + "error_max_m"] = float(ej.max())
        out[p + "t_converge_s"] = None if k is None else float(t[k])
        out[p + "late_error_rms_m"] = float(np.sqrt(np.mean(ej[late] ** 2)))
        out[p + "late_error_max_m"] = float(ej[late].max())
        out[p + "time_above_tol_s"] = float((ej > settle_tol).sum() * step_period(log))
    return out
