"""Whether the arm can reach a reference path: an error beyond its reach, else a warning.

:func:`check_reach` rejects a path point farther from the shoulder than ``Robot.reach``
(an upper bound on the reach); :func:`check_workspace` warns about points inside that bound
that no sampled configuration reached (:mod:`baornn_cli.robot.workspace`). Both sample the
path at 20001 evenly spaced times plus every corner or waypoint time.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from baornn_cli.errors import TrajectoryError
from baornn_cli.inputs.trajectory import Trajectory

if TYPE_CHECKING:
    from baornn_cli.robot.workspace import Workspace

__all__ = ["check_reach", "check_workspace"]


def check_reach(
    traj: Trajectory, shoulder: np.ndarray, reach: float, source: object | None = None
) -> None:
    """Check that every point of the path is within ``reach`` of the shoulder.

    Samples 20001 evenly spaced times plus every corner/waypoint time. For a
    rectangle and linear waypoints this is exact (distance to a point is convex
    along a segment); for a circle or spline the gap between samples is tiny.

    Args:
        traj: The trajectory.
        shoulder: World position of the first actuated joint [m], shape (3,).
        reach: Upper bound on the end effector's distance from ``shoulder`` [m].
        source: Label for the message; default the trajectory's file or name.

    Raises:
        TrajectoryError: Naming the first offending point of the path and its time (not a
            field of the file: a circle's offending point is not its ``center``).

    """
    t = np.union1d(np.linspace(0.0, traj.duration, 20001), traj.knots)
    x = traj.sample(t)
    d = np.linalg.norm(x - np.asarray(shoulder, dtype=float), axis=1)
    bad = np.flatnonzero(d > reach)
    if len(bad) == 0:
        return
    i = int(bad[0])
    label = source if source is not None else traj.label
    sh = ", ".join(f"{v:.3f}" for v in shoulder)
    pt = ", ".join(f"{v:.3f}" for v in x[i])
    raise TrajectoryError(
        f"{label}: path point [{pt}] at t = {t[i]:.3f} s is {d[i]:.3f} m from the "
        f"shoulder [{sh}] (allowed: ≤ {reach:.3f} m, the arm's reach)"
    )


def check_workspace(
    traj: Trajectory, workspace: Workspace, until: float | None = None, source: object | None = None
) -> str | None:
    """Return a warning when the path leaves the arm's sampled workspace, else None.

    :func:`check_reach` rejects points beyond an upper bound on the reach; this looks for
    points inside that bound that no sampled configuration reached
    (:mod:`baornn_cli.robot.workspace`): farther from the shoulder than the sampled envelope in
    their direction (plus :data:`~baornn_cli.robot.workspace.MARGIN_M` and
    :data:`~baornn_cli.robot.workspace.MARGIN_REL` of the reach), or in an unvisited region.
    Samples the path as :func:`check_reach` does, up to ``until``.

    Args:
        traj: The trajectory.
        workspace: The arm's sampled workspace.
        until: Last time of the run [s]; default the whole path.
        source: Label for the message; default the trajectory's file or name.

    Returns:
        One line naming the first offending time and point and the sampled reach, or None.
    """
    from baornn_cli.robot.workspace import MARGIN_M, MARGIN_REL

    end = traj.duration if until is None else min(until, traj.duration)
    t = np.union1d(np.linspace(0.0, end, 20001), traj.knots[traj.knots <= end])
    x = traj.sample(t)
    d = np.linalg.norm(x - workspace.shoulder, axis=1)
    allowed = workspace.allowed(x)
    far = d > allowed + MARGIN_M + MARGIN_REL * workspace.reach
    bad = np.flatnonzero(far | ~workspace.visited(x))
    if len(bad) == 0:
        return None
    i = int(bad[0])
    label = source if source is not None else traj.label
    sh = ", ".join(f"{v:.3f}" for v in workspace.shoulder)
    pt = ", ".join(f"{v:.3f}" for v in x[i])
    sampled = (
        f"{workspace.samples:,} random configurations within the joint limits; "
        f"the farthest reaches {workspace.reach:.3f} m"
    )
    if far[i]:
        where = (
            f"is {d[i]:.3f} m from the shoulder [{sh}], beyond the arm's sampled reach of "
            f"{allowed[i]:.3f} m in that direction ({sampled})"
        )
    else:
        where = (
            f"lies where no sampled end-effector position came within about "
            f"{2 * workspace.voxel:.2f} m ({sampled})"
        )
    return (
        f"{label}: path point [{pt}] at t = {t[i]:.3f} s {where}: the arm probably "
        "cannot reach it and the error will grow there"
    )
