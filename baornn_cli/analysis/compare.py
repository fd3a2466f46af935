"""Controller comparison: BAORNN against the baselines on the same robot, scene and path.

One row per (trajectory, controller), mean ± std over the runs given (BAORNN: several seeds;
the baselines are deterministic). Reads only the run logs, like :mod:`baornn_cli.analysis.metrics`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import polars as pl

from baornn_cli.analysis.metrics import DEFAULT_SETTLE_TOL, group_runs, report_table
from baornn_cli.analysis.report_text import markdown_table
from baornn_cli.runlog.reader import read_run

# (report column, heading, scale to display units, digits)
COLUMNS: tuple[tuple[str, str, float, int], ...] = (
    ("t_converge_s", "converged at [s]", 1.0, 2),
    ("settled_error_rms_m", "RMS error after convergence [mm]", 1e3, 3),
    ("settled_orientation_error_rms_deg", "RMS orientation error after convergence [°]", 1.0, 3),
    ("late_error_rms_m", "RMS error, 2nd half [mm]", 1e3, 3),
    ("late_error_max_m", "max error, 2nd half [mm]", 1e3, 3),
    ("min_distance_m", "min distance [mm]", 1e3, 1),
    ("collision_steps", "collision steps", 1.0, 0),
    ("qdot_max_ratio", "peak speed / URDF limit", 1.0, 2),
    ("qddot_10ms_max_rad_s2", "peak accel. (10 ms) [rad/s²]", 1.0, 0),
    ("compute_us_median", "step time median [µs]", 1.0, 0),
    ("compute_us_p99", "step time p99 [µs]", 1.0, 0),
)


def comparison_table(paths: Sequence[Path]) -> pl.DataFrame:
    """Per (trajectory, controller): number of runs, and mean and std of each column.

    Args:
        paths: Run logs.
    """
    logs = [read_run(p) for p in paths]
    table = report_table(logs, [p.stem for p in paths], DEFAULT_SETTLE_TOL)
    return (
        group_runs(table, ["trajectory", "controller"])
        .rename({"n_runs": "runs"})
        .sort("trajectory", "controller")
    )


def _cell(mean: float | None, std: float | None, scale: float, digits: int) -> str:
    if mean is None:
        return "—"
    text = f"{mean * scale:.{digits}f}"
    if std is not None and std > 0:
        text += f" ± {std * scale:.{digits}f}"
    return text


def comparison_markdown(table: pl.DataFrame) -> str:
    """The comparison as a Markdown table (mean ± std where several runs differ)."""
    head = ["path", "controller", "runs", *(h for _, h, _, _ in COLUMNS)]
    rows = [
        [row["trajectory"], row["controller"], str(row["runs"])]
        + [
            _cell(row[f"{c}_mean"], row[f"{c}_std"], scale, digits)
            for c, _, scale, digits in COLUMNS
        ]
        for row in table.iter_rows(named=True)
    ]
    return markdown_table(head, rows) + "\n"


def write_comparison(paths: Sequence[Path], out_md: Path) -> None:
    """Write the comparison Markdown (with a short legend) to ``out_md``."""
    text = (
        "# Controller comparison\n\n"
        "Default iiwa14 and scene, Ts = 1 ms, d_min = 0.02 m, start at home, full paths; "
        "BAORNN with the paper's Lambda (circle 0.005, rectangle 0.002). 'Converged' = the "
        f"first time after which the error stays within {DEFAULT_SETTLE_TOL * 1e3:g} mm (so the "
        "max after it is about that band; the 2nd-half columns are over t >= T/2); "
        "collision steps = steps with min distance <= 0; peak speed / URDF limit = the largest "
        "joint speed |q_k - q_k-1| / Ts over the URDF's velocity limit (<= 1: executable; "
        "every controller runs with the default velocity limits on), peak accel. = from 10-ms "
        "differences of q. On `circle-down` (the tool held down) every controller tracks the 6-D "
        "task and convergence also needs the orientation within 1°. Step time = wall time of the "
        "control step on this machine (runs made one after another by `make compare`).\n\n"
        + comparison_markdown(comparison_table(paths))
    )
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text(text)
