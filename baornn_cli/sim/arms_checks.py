"""Runs of several robots or tasks: the start check (the arms apart) and their run metadata."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from baornn_cli.errors import InfeasibleError

if TYPE_CHECKING:
    from baornn_cli.sim.loop import Experiment

__all__ = ["arm_pair_names", "arms_metadata", "check_arms_start"]


def arm_pair_names(exp: Experiment) -> list[tuple[str, str]]:
    """Link names of the engine's arm–arm pairs (``engine.arm_distances`` order)."""
    links = exp.robot.collision_links
    return [(links[a].name, links[b].name) for a, b in exp.engine.arm_pairs]


def check_arms_start(exp: Experiment) -> None:
    """Raise if two arms touch at the start pose, or (with the constraint) are within d_min.

    Raises:
        InfeasibleError: Naming the pair, its distance and what to change.
    """
    if not exp.engine.arm_pairs:
        return
    d = np.asarray(exp.engine.arm_distances(exp.q0), dtype=float)
    i = int(np.argmin(d))
    a, b = arm_pair_names(exp)[i]
    where = exp.config.origin("robots")
    if d[i] <= 0.0:
        raise InfeasibleError(
            f"{where}: the arms collide at the start: links '{a}' and '{b}' overlap "
            f"(distance {d[i]:.4f} m; move the bases apart or set their q0)"
        )
    p = exp.config.params
    if p.dmin_constraint and d[i] <= p.dmin:
        raise InfeasibleError(
            f"{exp.config.origin('dmin')}: {p.dmin:g} m is more than the start's arm–arm "
            f"clearance: links '{a}' and '{b}' are {d[i]:.4f} m apart (allowed: dmin < "
            f"{d[i]:.4f} m; or move the bases apart, or set their q0)"
        )


def arms_metadata(exp: Experiment) -> dict[str, object]:
    """The ``baornn.run`` metadata of several robots and tasks; empty for one robot and task.

    ``robots``: each robot's name, URDF, base pose (4 × 4, row-major) and its slices of
    ``joint_names``, ``frame_names`` and ``link_names``; ``arm_pairs``: the arm–arm pairs'
    link names; ``tasks``: each task's ``ee_link`` and path name.
    """
    out: dict[str, object] = {}
    r = exp.robot
    if r.parts:
        out["robots"] = [
            {
                "name": p.name,
                "urdf": str(p.robot.urdf_path),
                "base": p.base.tolist(),
                "joints": [p.joints.start, p.joints.stop],
                "frames": [p.frames.start, p.frames.stop],
                "links": [p.links.start, p.links.stop],
            }
            for p in r.parts
        ]
        out["arm_pairs"] = [list(pair) for pair in arm_pair_names(exp)]
    if exp.task_set:
        out["tasks"] = [
            {"ee_link": t.ee_link, "trajectory": t.trajectory.name} for t in exp.task_set
        ]
    return out
