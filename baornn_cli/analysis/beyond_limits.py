"""Claim 5 of ``make beyond``: the default circle as motion a real arm can execute.

Three runs of the paper's circle on the default scene (:data:`LIMIT_RUNS`): with the URDF's
joint velocity limits (``default-circle``: the default), without them (``limits-off``: the
paper's setting) and with an acceleration limit as well (``limits-accel``). The claim, judged
from the run table (:func:`~baornn_cli.analysis.beyond_data.beyond_table`) by
:func:`limits_claim`:

- with velocity limits: executable (no joint ever above its URDF limit), the path tracked
  (the paper pack's criterion) and ``d_min`` kept;
- without them: some joint runs above its limit (so the limits are what makes the other two
  executable);
- with the acceleration limit: executable, every 1-step second difference within the
  limit, ``d_min`` kept; its tracking is reported with the numbers (and judged as tracked).

:func:`limits_figure` draws each run's joint speeds against the limits.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.beyond_claims import DEFAULT_RUN, RUNS, mm, row_of
from baornn_cli.analysis.paper import CONVERGE_WITHIN_S, STEADY_RMS_MAX_M, Claim, verdict
from baornn_cli.sim.motion_stats import OVER_TOL

__all__ = ["ACCEL_RUN", "FIGURE", "OFF_RUN", "accel_limit_of", "limits_claim", "limits_figure"]

OFF_RUN, ACCEL_RUN = "limits-off", "limits-accel"
"""The runs of claim 5 besides ``default-circle`` (the run with the default velocity limits)."""
FIGURE = "beyond-limits.png"
"""The claim's figure, next to REPORT.md."""
SHOWN_S = 8.0
"""The figure shows the first seconds: the approach, where the limits bind."""


def _numbers(r: dict[str, Any]) -> str:
    tc, ratio = r["t_converge_s"], r["qdot_max_ratio"]
    track = "does not converge" if tc is None else (
        f"converged at t = {tc:.2f} s, RMS after {mm(r['settled_error_rms_m'])}"
    )  # fmt: skip
    peak = "—" if ratio is None else f"{ratio:.2f}× its limit ({r['qdot_ratio_joint']})"
    acc = r["qddot_max_rad_s2"]
    return (
        f"{track}; min distance {mm(r['min_distance_m'])}; peak joint speed {peak}, "
        f"{r['time_over_velocity_limit_s'] or 0:.3f} s above a limit; peak acceleration "
        f"{acc:.0f} rad/s² (1-step), {r['qddot_10ms_max_rad_s2']:.0f} rad/s² (10 ms)"
    )


def _tracked(r: dict[str, Any]) -> bool:
    tc, rms = r["t_converge_s"], r["settled_error_rms_m"]
    return (
        tc is not None and tc <= CONVERGE_WITHIN_S and rms is not None and rms <= STEADY_RMS_MAX_M
    )


def _executable(r: dict[str, Any]) -> bool:
    ratio = r["qdot_max_ratio"]
    return ratio is not None and ratio <= 1 + OVER_TOL and r["status"] == "complete"


def limits_claim(table: pl.DataFrame, accel_limit: float | None) -> Claim:
    """Judge claim 5 from the run table; ``accel_limit``: the A of ``limits-accel`` [rad/s²]."""
    on, off, acc = (row_of(table, n) for n in (DEFAULT_RUN, OFF_RUN, ACCEL_RUN))
    ok: list[bool] = []
    ev: list[str] = []
    if on is not None:
        good = _executable(on) and _tracked(on) and (on["steps_below_dmin"] or 0) == 0
        ok.append(good)
        ev.append(f"default-circle (velocity limits): {'yes' if good else 'no'}: {_numbers(on)}")
    if off is not None:
        over = off["qdot_max_ratio"] is not None and off["qdot_max_ratio"] > 1 + OVER_TOL
        ok.append(over)
        ev.append(f"limits-off: {'above' if over else 'within'} the limits: {_numbers(off)}")
    if acc is not None:
        bound = accel_limit is not None and acc["qddot_max_rad_s2"] <= accel_limit * (1 + 1e-9)
        good = _executable(acc) and bound and _tracked(acc) and (acc["steps_below_dmin"] or 0) == 0
        ok.append(good)
        limit = "—" if accel_limit is None else f"{accel_limit:g} rad/s²"
        ev.append(f"limits-accel (A = {limit}): {'yes' if good else 'no'}: {_numbers(acc)}")
    if on is None or off is None:
        ok = []
    return Claim(
        "The default circle as motion the arm can execute: with the URDF's velocity limits "
        "(and with an acceleration limit too) no joint exceeds them, the path is tracked and "
        "d_min kept; without them the approach runs above the limits",
        verdict(ok),
        tuple(ev),
    )


def accel_limit_of(log: Any | None) -> float | None:
    """The acceleration limit [rad/s²] a run's config sets (the largest, if per joint)."""
    from baornn_cli.runlog.runparams import run_config

    values = None if log is None else run_config(log.meta).get("accel_limits")
    return None if not values else float(max(values))


def limits_figure(logs: Mapping[str, Any], out_dir: Path) -> Path | None:
    """Each run's peak joint speed over its URDF limit, first :data:`SHOWN_S` s; None: no runs."""
    from matplotlib.figure import Figure

    from baornn_cli.analysis.motion import velocity_limits
    from baornn_cli.analysis.plots.style import _shades
    from baornn_cli.analysis.plots.velocity import joint_speeds, peak_envelope

    runs = [(n, logs[n]) for n in (OFF_RUN, DEFAULT_RUN, ACCEL_RUN) if n in logs]
    if not runs:
        return None
    fig = Figure(figsize=(8.0, 2.2 * len(runs)), dpi=110, layout="constrained")
    first = None
    for i, (name, log) in enumerate(runs):
        ax = fig.add_subplot(len(runs), 1, i + 1, sharey=first)  # one scale: runs compare
        first = first or ax
        t, speed = joint_speeds(log)
        keep = t <= SHOWN_S
        t, speed = peak_envelope(t[keep], speed[keep], bins=400)
        limit = velocity_limits(log.meta)
        if limit is None:
            continue
        shades = _shades(speed.shape[1])
        for j in range(speed.shape[1]):
            if np.isfinite(limit[j]):
                ax.plot(t, speed[:, j] / limit[j], lw=0.9, color=shades[j], label=f"joint {j + 1}")
        ax.axhline(1.0, color="0.4", ls="--", lw=1, label="velocity limit")
        ax.set(ylabel="peak |q̇| [× limit]", title=f"{name}: {RUNS.get(name, '')}")
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(loc="upper right", fontsize=7, ncols=4)
    fig.axes[-1].set_xlabel("t [s]")
    fig.suptitle("Claim 5: joint speeds against the URDF's velocity limits", fontsize=10)
    path = Path(out_dir) / FIGURE
    fig.savefig(path)
    return path
