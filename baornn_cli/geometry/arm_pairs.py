"""Arm–arm pairs: which link pairs of a composed robot are checked, and their culled minimum.

Arm–arm pairs are every collision link of one arm against every collision link of another
(:attr:`Robot.arm_of`), less the pairs of which neither link moves (two bases: checked once,
at the start) and, for arms of one URDF (links below the branch, ``arm_of`` >= 0), the pairs
self-collision leaves out too: links adjacent in the kinematic tree
(:func:`~baornn_cli.geometry.self_pairs.adjacent_links`), the pairs its SRDF disables
(:attr:`Robot.disabled_pairs`) and, in the engines, links touching at home.
They enter the objective as any link–obstacle pair: ``d > d_min`` and the penalty's
minimum (docs/method.md, "Two arms").

Their culled minimum is the arms engine's (:mod:`baornn_cli.geometry.arms_engine`).
"""

from __future__ import annotations

from baornn_cli.geometry.self_pairs import adjacent_links, disabled_links
from baornn_cli.robot.model import Robot

__all__ = ["arm_pairs"]


def arm_pairs(robot: Robot) -> list[tuple[int, int]]:
    """The arm–arm pairs ``(a, b)``, ``a < b``, of collision-link indices (see module doc)."""
    if not robot.arm_of:
        return []
    # Robots of their own: adjacency across robots means only "both on the world body".
    # An SRDF disables pairs of its own URDF only (within a robot, never across two).
    adjacent = set() if robot.parts else adjacent_links(robot) | disabled_links(robot)
    moving = robot.chain.ancestors[robot.collision_frames].any(axis=1).tolist()
    arm = robot.arm_of
    n = len(arm)
    return [
        (a, b)
        for a in range(n)
        for b in range(a + 1, n)
        if arm[a] != arm[b]
        and min(arm[a], arm[b]) >= 0
        and (a, b) not in adjacent
        and (moving[a] or moving[b])
    ]
