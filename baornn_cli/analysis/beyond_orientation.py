"""The oriented claim of ``make beyond``: the tool held down along the circle, and its contrast.

Three runs from home on the default scene:

- ``down-circle``: the paper's circle with a constant orientation (tool z down). Tracked in
  position and orientation: converged (3 mm and 1° bands) within :data:`ORIENTED_WITHIN_S`
  (the pack's 10 s plus 5 s: from home the hand first turns 180°, which BAORNN does at about
  15-20°/s), then RMS <= :data:`~baornn_cli.analysis.beyond_claims.TRACKED_RMS_MAX_M` and <=
  :data:`ORIENTED_RMS_MAX_DEG`; never below ``d_min``;
- ``down-circle-lambda0``: the same with Lambda = 0 and the constraint off: it collides;
- ``default-circle``: the same circle position-only (the pack's reference run): the hand's
  orientation range (the largest angle between two of its orientations after the oriented
  run's warm-up, :func:`hand_range_deg`) is larger than the oriented run's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import polars as pl
from scipy.spatial.transform import Rotation

from baornn_cli.analysis.beyond_claims import DEFAULT_RUN, TRACKED_RMS_MAX_M, _tracked, mm, row_of
from baornn_cli.analysis.paper import Claim, verdict

__all__ = [
    "ORIENTED_RMS_MAX_DEG",
    "RANGE_STRIDE",
    "hand_range_deg",
    "oriented_claim",
]

ORIENTED_WITHIN_S = 15.0
"""The tool-down circle counts as tracked if it converges within this sim time [s]."""
ORIENTED_RMS_MAX_DEG = 1.0
"""The orientation is "tracked" if its RMS error after convergence is at most this [°]."""
RANGE_STRIDE = 100
"""Steps between the samples of the hand's orientation range (the last step is included)."""


def hand_range_deg(
    log: Any, after_s: float = ORIENTED_WITHIN_S, stride: int = RANGE_STRIDE
) -> float | None:
    """Largest angle between two orientations of the end-effector frame after ``after_s`` [°].

    The frames come from the run's robot (its config: URDF, end effector, ``ee_offset``) at
    the logged ``q`` of every ``stride``-th step from ``after_s`` on and the last; the angle
    between two unit quaternions is ``2 arccos |q_a . q_b|``. None for a run without steps,
    and for a run of several robots or tasks (several hands: no one frame to measure).
    """
    from baornn_cli.robot.loader import load_robot_of
    from baornn_cli.runlog.runparams import run_config

    n = log.steps.height
    cfg = run_config(log.meta)
    if not n or cfg.get("robots") or cfg.get("tasks"):
        return None
    start = int(np.searchsorted(log.steps["t"].to_numpy(), after_s - 1e-9))
    robot = load_robot_of(cfg)
    idx = np.unique(np.r_[np.arange(min(start, n - 1), n, max(1, stride)), n - 1])
    q = np.asarray(log.steps["q"].to_list(), dtype=float)[idx]
    R = robot.chain.fk_batch(q)[:, robot.ee_frame, :3, :3]
    quats = Rotation.from_matrix(R).as_quat()
    dots = np.clip(np.abs(quats @ quats.T), 0.0, 1.0)
    return float(np.degrees(2.0 * np.arccos(dots.min())))


def _range(r: dict[str, Any]) -> str:
    v = r.get("hand_range_deg")
    return "—" if v is None else f"{v:.1f}°"


def oriented_claim(table: pl.DataFrame) -> Claim:
    """The verdict on the tool-down circle from the run table (``beyond_table``).

    Args:
        table: Needs ``run``, ``status``, ``t_converge_s``, ``settled_error_rms_m``,
            ``settled_error_p99_m``, ``settled_orientation_error_rms_deg``,
            ``steps_below_dmin``, ``min_distance_m``, ``d_min``, ``hand_range_deg``.
    """
    ev: list[str] = []
    ok: list[bool] = []
    down = row_of(table, "down-circle")
    off = row_of(table, "down-circle-lambda0")
    free = row_of(table, DEFAULT_RUN)
    if down is not None:
        tc, prms = down["t_converge_s"], down["settled_error_rms_m"]
        tracked = tc is not None and tc <= ORIENTED_WITHIN_S
        tracked = tracked and prms is not None and prms <= TRACKED_RMS_MAX_M
        text = "does not converge" if tc is None else _tracked(down)[1]
        rms = down["settled_orientation_error_rms_deg"]
        held = rms is not None and rms <= ORIENTED_RMS_MAX_DEG
        kept = (down["steps_below_dmin"] or 0) == 0
        ok.append(down["status"] == "complete" and tracked and held and kept)
        ev.append(
            f"down-circle: {text} (within {ORIENTED_WITHIN_S:g} s? {'yes' if tracked else 'no'}; "
            "convergence needs the orientation within 1° too); "
            f"orientation RMS after it {'—' if rms is None else f'{rms:.3f}°'}; min distance "
            f"{mm(down['min_distance_m'])} ({down['steps_below_dmin']} steps below d_min = "
            f"{mm(down['d_min'])}); hand orientation range {_range(down)}"
        )
    if off is not None:
        d = off["min_distance_m"]
        hit = d is not None and d <= 0.0
        ok.append(hit)
        ev.append(f"down-circle-lambda0: min distance {mm(d)} ({'collides' if hit else 'clear'})")
    if free is not None and down is not None:
        a, b = free.get("hand_range_deg"), down.get("hand_range_deg")
        drifts = a is not None and b is not None and a > b
        ok.append(drifts)
        ev.append(
            f"{DEFAULT_RUN} (position-only): hand orientation range after "
            f"t = {ORIENTED_WITHIN_S:g} s {_range(free)} (tool down: {_range(down)})"
        )
    if down is None or off is None or free is None:  # needs all three runs
        ok = []
    return Claim(
        "The circle with the tool held down: tracked in position and orientation while the rock "
        "is avoided; Lambda = 0 collides; position-only, the hand's orientation drifts",
        verdict(ok),
        tuple(ev),
    )
