"""The run report's key table: every key of the JSON report (and column of the CSV).

``JSON_KEYS`` describes the metrics of :mod:`baornn_cli.analysis.metrics` (dtype, unit,
section, meaning) and is the stable contract scripts rely on; the metrics build their
table from it and the renderer (:mod:`baornn_cli.analysis.report`) labels cells with it.
``json_keys_markdown`` is the generated key table of docs/reports.md (``make docs-tables``).
"""

from __future__ import annotations

from typing import Any

import polars as pl

__all__ = [
    "JSON_KEYS",
    "JSON_SCHEMA",
    "TASK_KEYS",
    "json_keys_markdown",
    "key_spec",
    "task_columns",
]

JSON_SCHEMA = "baornn.report/2"
"""Value of the JSON report's ``schema`` key; bumped on any incompatible change (2:
``settled_error_max_m`` became ``settled_error_p99_m``)."""

# key: (polars dtype, unit, section, description). Order = CSV column order.
JSON_KEYS: dict[str, tuple[Any, str, str, str]] = {
    "run": (pl.String, "", "run", "run name: the MCAP file name without extension"),
    "trajectory": (pl.String, "", "run", "trajectory of the run (config `traj`)"),
    "controller": (pl.String, "", "run", "controller name (config `controller`)"),
    "Lambda": (
        pl.Float64,
        "",
        "run",
        "obstacle-penalty weight Lambda (config `lambda`); null for a controller that "
        "ignores it (the baselines)",
    ),
    "d_min": (pl.Float64, "m", "run", "distance constraint d_min (config `dmin`)"),
    "c1": (pl.Float64, "", "run", "antenna gain c1; null for a controller that ignores it"),
    "c2": (pl.Float64, "", "run", "step-size ratio c2; null for a controller that ignores it"),
    "Ts": (pl.Float64, "s", "run", "control period"),
    "seed": (pl.Int64, "", "run", "random seed"),
    "status": (
        pl.String,
        "",
        "run",
        "file status: complete, interrupted, failed or truncated (torn file or no result record)",
    ),
    "steps": (pl.Int64, "", "run", "number of /baornn/step messages read"),
    "duration_s": (pl.Float64, "s", "run", "sim time of the last step"),
    "accepted_fraction": (pl.Float64, "", "run", "fraction of steps whose candidate was accepted"),
    "objective_increases": (
        pl.Int64,
        "",
        "run",
        "steps whose g = error + Lambda / min_distance^beta, recomputed from the log "
        "(not the controller's `objective` field), exceeds the previous step's by more "
        "than 1e-9 × max(1, abs(g)) (0 for a fixed reference: Theorem 1; a moving reference "
        "raises g); null without Lambda in the metadata and for controllers other "
        "than BAORNN (the count is its Theorem 1)",
    ),
    "compute_us_median": (pl.Float64, "µs", "run", "median wall time of a control step"),
    "compute_us_p99": (pl.Float64, "µs", "run", "99th percentile of the control-step wall time"),
    "error_rms_m": (pl.Float64, "m", "tracking", "RMS of error = ‖x_ref − x_ee‖ over all steps"),
    "error_mean_m": (pl.Float64, "m", "tracking", "mean error over all steps"),
    "error_median_m": (pl.Float64, "m", "tracking", "median error over all steps"),
    "error_max_m": (pl.Float64, "m", "tracking", "maximum error over all steps"),
    "error_rms_x_m": (pl.Float64, "m", "tracking", "RMS of the x component of x_ref - x_ee"),
    "error_rms_y_m": (pl.Float64, "m", "tracking", "RMS of the y component of x_ref - x_ee"),
    "error_rms_z_m": (pl.Float64, "m", "tracking", "RMS of the z component of x_ref - x_ee"),
    "error_final_m": (pl.Float64, "m", "tracking", "error at the last step"),
    "settle_tol_m": (pl.Float64, "m", "tracking", "convergence band used (--settle-tol)"),
    "t_converge_s": (
        pl.Float64,
        "s",
        "tracking",
        "sim time from which error <= settle_tol (with an orientation task also "
        "orientation error <= settle_tol_deg) at every later step; "
        "null if the last step is outside the band",
    ),
    "settled_steps": (pl.Int64, "", "tracking", "number of steps from t_converge_s on"),
    "settled_error_rms_m": (pl.Float64, "m", "tracking", "RMS error over the settled steps"),
    "settled_error_mean_m": (pl.Float64, "m", "tracking", "mean error over the settled steps"),
    "settled_error_median_m": (pl.Float64, "m", "tracking", "median error, settled steps"),
    "settled_error_p99_m": (
        pl.Float64,
        "m",
        "tracking",
        "99th percentile (linear) of the error over the settled steps (not their max: "
        "that is about settle_tol by definition, where the error enters the band)",
    ),
    "settled_error_rms_x_m": (pl.Float64, "m", "tracking", "per-axis RMS (x), settled steps"),
    "settled_error_rms_y_m": (pl.Float64, "m", "tracking", "per-axis RMS (y), settled steps"),
    "settled_error_rms_z_m": (pl.Float64, "m", "tracking", "per-axis RMS (z), settled steps"),
    "late_error_rms_m": (
        pl.Float64,
        "m",
        "tracking",
        "RMS error over the second half of the run (t >= t_end / 2)",
    ),
    "late_error_max_m": (pl.Float64, "m", "tracking", "max error over the second half of the run"),
    "settle_tol_deg": (
        pl.Float64,
        "°",
        "orientation",
        "orientation band that convergence also needs (--settle-tol-deg); "
        "null without an orientation task",
    ),
    "orientation_error_rms_deg": (
        pl.Float64,
        "°",
        "orientation",
        "RMS of orientation_error (angle between the reference and end-effector frames; "
        "axis target: between the axes) over all steps; null without an orientation task",
    ),
    "orientation_error_mean_deg": (pl.Float64, "°", "orientation", "mean orientation error"),
    "orientation_error_median_deg": (pl.Float64, "°", "orientation", "median orientation error"),
    "orientation_error_max_deg": (pl.Float64, "°", "orientation", "max orientation error"),
    "orientation_error_final_deg": (
        pl.Float64,
        "°",
        "orientation",
        "orientation error at the last step",
    ),
    "settled_orientation_error_rms_deg": (
        pl.Float64,
        "°",
        "orientation",
        "RMS orientation error over the settled steps (from t_converge_s on)",
    ),
    "settled_orientation_error_mean_deg": (pl.Float64, "°", "orientation", "mean, settled steps"),
    "settled_orientation_error_median_deg": (
        pl.Float64,
        "°",
        "orientation",
        "median, settled steps",
    ),
    "settled_orientation_error_max_deg": (pl.Float64, "°", "orientation", "max, settled steps"),
    "min_distance_m": (
        pl.Float64,
        "m",
        "distance",
        "smallest min_distance over the run (<= 0: penetration)",
    ),
    "t_min_distance_s": (pl.Float64, "s", "distance", "sim time of that minimum"),
    "min_distance_link": (pl.String, "", "distance", "collision link closest at that time"),
    "steps_below_dmin": (pl.Int64, "", "distance", "steps with min_distance < d_min"),
    "time_below_dmin_s": (pl.Float64, "s", "distance", "steps_below_dmin × Ts"),
    "fraction_below_dmin": (pl.Float64, "", "distance", "steps_below_dmin / steps"),
    "collision_steps": (pl.Int64, "", "distance", "steps with min_distance <= 0"),
    "time_in_collision_s": (pl.Float64, "s", "distance", "collision_steps × Ts"),
    "fraction_in_collision": (pl.Float64, "", "distance", "collision_steps / steps"),
    "collision_episodes": (
        pl.Int64,
        "",
        "distance",
        "maximal runs of consecutive steps with min_distance <= 0",
    ),
    "self_min_distance_m": (
        pl.Float64,
        "m",
        "distance",
        "smallest self_distance over the run (minimum over the self-collision link pairs); "
        "null with self-collision off",
    ),
    "joint_limit_margin": (
        pl.Float64,
        "rad or m",
        "distance",
        "min over steps and joints of min(q - lower, upper - q); "
        "< 0: limit exceeded; null if the log has no joint limits",
    ),
    "joint_limit_joint": (pl.String, "", "distance", "joint of that closest approach"),
    "t_joint_limit_s": (pl.Float64, "s", "distance", "sim time of that closest approach"),
    "velocity_limits": (
        pl.Boolean,
        "",
        "motion",
        "whether the run enforced velocity limits (config `velocity_limits`); null in logs "
        "from before the option",
    ),
    "velocity_scale": (
        pl.Float64,
        "",
        "motion",
        "fraction of the URDF's velocity limits enforced (config `velocity_scale`)",
    ),
    "qdot_max_rad_s": (
        pl.Float64,
        "rad/s or m/s",
        "motion",
        "peak joint speed |q_k − q_k−1| / Ts (1-step difference, from the logged q and the "
        "start pose) over joints and steps",
    ),
    "qdot_max_joint": (pl.String, "", "motion", "joint of that peak speed"),
    "qdot_max_ratio": (
        pl.Float64,
        "",
        "motion",
        "max over joints of peak speed / the URDF's velocity limit (≤ 1: executable); null "
        "if no joint has a limit or the log does not record them",
    ),
    "qdot_ratio_joint": (pl.String, "", "motion", "joint of that largest ratio"),
    "t_qdot_ratio_s": (pl.Float64, "s", "motion", "sim time of that joint's peak speed"),
    "time_over_velocity_limit_s": (
        pl.Float64,
        "s",
        "motion",
        "steps × Ts on which some joint ran above (1 + 1e-9) × its URDF velocity limit",
    ),
    "executable": (
        pl.Boolean,
        "",
        "motion",
        "no joint ever above its URDF velocity limit (time_over_velocity_limit_s = 0)",
    ),
    "unlimited_joints": (
        pl.String,
        "",
        "motion",
        "joints whose URDF gives no velocity limit (comma-separated; empty: none)",
    ),
    "qddot_max_rad_s2": (
        pl.Float64,
        "rad/s² or m/s²",
        "motion",
        "peak joint acceleration from 1-step differences |q_k+1 − 2 q_k + q_k−1| / Ts²",
    ),
    "qddot_10ms_max_rad_s2": (
        pl.Float64,
        "rad/s² or m/s²",
        "motion",
        "peak joint acceleration from 10-ms differences |q_k+n − 2 q_k + q_k−n| / (n Ts)², "
        "n = 10 ms / Ts",
    ),
    "jerk_max_rad_s3": (
        pl.Float64,
        "rad/s³ or m/s³",
        "motion",
        "peak joint jerk from 1-step third differences / Ts³",
    ),
    "jerk_10ms_max_rad_s3": (
        pl.Float64,
        "rad/s³ or m/s³",
        "motion",
        "peak joint jerk from 10-ms third differences / (n Ts)³",
    ),
    "arm_distance_min_m": (
        pl.Float64,
        "m",
        "distance",
        "smallest arm_distance over the run (minimum over the arm–arm link pairs of a run "
        "of several robots; <= 0: the arms touch); null with one robot",
    ),
    "t_arm_distance_min_s": (pl.Float64, "s", "distance", "sim time of that minimum"),
    "arm_steps_below_dmin": (pl.Int64, "", "distance", "steps with arm_distance < d_min"),
    "arm_collision_steps": (pl.Int64, "", "distance", "steps with arm_distance <= 0"),
}
"""Every key of a JSON report run object: (dtype, unit, section, description).

The JSON report is ``{"schema": JSON_SCHEMA, "settle_tol_m": float,
"runs": [run, ...]}`` where each ``run`` has exactly the keys above plus
``"link_min_distance"``: a list of ``{"link": str, "min_distance_m": float,
"t_s": float}`` (per collision link, in ``link_distances`` order: the
link's smallest distance over the run and when) and ``"obstacle_min_distance"``: a list
of ``{"obstacle": str, "min_distance_m": float, "t_s": float, "link": str | null}`` (per
obstacle, in metadata ``obstacle_names`` order: its smallest distance to any link over
the run, when, and the link closest to it then; null if that is not in the log) and
``"joint_motion"``: a list of one object per joint, ``{"joint": str,
"velocity_limit_rad_s", "qdot_max_rad_s", "qdot_max_ratio", "t_qdot_max_s",
"time_over_velocity_limit_s", "qddot_max_rad_s2", "qddot_10ms_max_rad_s2",
"jerk_max_rad_s3", "jerk_10ms_max_rad_s3"}`` (the run keys of the same names, per joint;
:mod:`baornn_cli.analysis.motion`). With
``group_by`` it is
``{"schema", "settle_tol_m", "group_by": [keys], "groups": [group, ...]}`` where
each group has the ``group_by`` keys, ``n_runs`` and ``<key>_mean`` /
``<key>_std`` for every numeric key above. Missing values are ``null``; floats
are never NaN or infinite in JSON (they become ``null``).
"""


TASK_KEYS: dict[str, tuple[Any, str, str, str]] = {
    "task<j>_ee_link": (pl.String, "", "tasks", "end-effector link of task j (1, 2, ...)"),
    "task<j>_error_rms_m": (
        pl.Float64,
        "m",
        "tasks",
        "RMS of task j's error ‖x_ref,j − f_j(q)‖ over all steps",
    ),
    "task<j>_error_mean_m": (pl.Float64, "m", "tasks", "mean of task j's error"),
    "task<j>_error_max_m": (pl.Float64, "m", "tasks", "maximum of task j's error"),
    "task<j>_t_converge_s": (
        pl.Float64,
        "s",
        "tasks",
        "sim time from which task j's error <= settle_tol at every later step",
    ),
    "task<j>_late_error_rms_m": (
        pl.Float64,
        "m",
        "tasks",
        "RMS of task j's error over the second half of the run",
    ),
    "task<j>_late_error_max_m": (
        pl.Float64,
        "m",
        "tasks",
        "max of task j's error over the second half",
    ),
    "task<j>_time_above_tol_s": (
        pl.Float64,
        "s",
        "tasks",
        "time task j's error is above settle_tol: the tracking given up",
    ),
}
"""Keys of each task j = 1..T of a run of several tasks (``tasks:``, or several robots):
columns after :data:`JSON_KEYS`, present when a report has a log with several tasks."""


def key_spec(key: str) -> tuple[Any, str, str, str] | None:
    """The (dtype, unit, section, meaning) of a report key, task keys included; None if unknown."""
    if key in JSON_KEYS:
        return JSON_KEYS[key]
    head, sep, rest = key.partition("_")
    if sep and head.startswith("task") and head[4:].isdigit():
        return TASK_KEYS.get(f"task<j>_{rest}")
    return None


def task_columns(n: int) -> dict[str, Any]:
    """The per-task columns of ``n`` tasks and their dtypes, task after task."""
    return {
        key.replace("<j>", str(j)): spec[0]
        for j in range(1, n + 1)
        for key, spec in TASK_KEYS.items()
    }


def json_keys_markdown() -> str:
    """Return the JSON report keys as a markdown table (key, type, unit, meaning) for docs."""
    lines = ["| key | type | unit | meaning |", "|---|---|---|---|"]
    for key, (dtype, unit, _section, text) in {**JSON_KEYS, **TASK_KEYS}.items():
        kinds = {pl.String: "string", pl.Int64: "integer", pl.Float64: "number"}
        kind = kinds.get(dtype, "boolean" if dtype == pl.Boolean else "?")
        lines.append(f"| `{key}` | {kind} | {unit} | {text} |")
    return "\n".join(lines) + "\n"
