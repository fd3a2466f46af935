"""Tasks: what the objective's tracking term sums (an end effector, its path, how it is held).

A :class:`Task` is an end-effector frame, the trajectory it follows and, when the trajectory
has one, its orientation reference with the weight ``w_o`` [m/rad] that turns the rotation
angle into metres. Position-only is the task without orientation. The tracking term of ``g``
is the sum over the run's tasks of::

    ||x_ref - f(q)|| + w_o * theta(R_ref, R(q))

``theta`` is the angle of the rotation between the reference and the actual frame, or for an
``axis`` target the angle between the frame's axis and the target direction
(:func:`rotation_angle`, :func:`axis_angle`). Both are computed from chords, which keeps them
accurate near 0 (``arccos`` of a trace loses half the digits there):
``||R_a - R_b||_F = 2 sqrt(2) sin(theta / 2)`` and ``||a - b|| = 2 sin(theta / 2)``.

Rotations travel as nine floats, row-major (``R[0][0], R[0][1], ..., R[2][2]``), so an angle
is one ``math.dist``; this module and :mod:`baornn_cli.inputs.orientation` are the only ones
that know about SO(3).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from baornn_cli.errors import ConfigError
from baornn_cli.inputs.orientation import DEFAULT_ORIENTATION_WEIGHT, OrientationPath
from baornn_cli.inputs.trajectory import Trajectory

__all__ = [
    "DEFAULT_ORIENTATION_WEIGHT",
    "Task",
    "axis_angle",
    "flat_quaternions",
    "reference_frames",
    "rotation_angle",
]

_CHORD_R = 1.0 / (2.0 * math.sqrt(2.0))


@dataclass(frozen=True, slots=True)
class Task:
    """One end effector's task.

    Attributes:
        trajectory: The path of the end-effector point (and its orientation reference,
            ``trajectory.orientation``; None: position-only).
        ee_link: The end-effector link ("" for the robot's end effector).
        orientation_weight: ``w_o`` [m/rad], finite > 0 (unused without orientation).
        ee_offset: Tool point and frame in the end-effector link: ``x, y, z`` [m] and
            ``roll, pitch, yaw`` [rad] (URDF convention); all zero: the link frame itself.
    """

    trajectory: Trajectory
    ee_link: str = ""
    orientation_weight: float = DEFAULT_ORIENTATION_WEIGHT
    ee_offset: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        w = self.orientation_weight
        if not (math.isfinite(w) and w > 0):
            raise ConfigError(f"orientation_weight: {w} is out of range (allowed: finite > 0)")
        if len(self.ee_offset) != 6 or not all(math.isfinite(v) for v in self.ee_offset):
            raise ConfigError(
                f"ee_offset: {list(self.ee_offset)} "
                "(allowed: six finite numbers x y z roll pitch yaw)"
            )

    @property
    def orientation(self) -> OrientationPath | None:
        """The orientation reference, or None for a position-only task."""
        return self.trajectory.orientation

    @property
    def oriented(self) -> bool:
        """Whether the task tracks an orientation too."""
        return self.trajectory.orientation is not None

    def orientation_references(self, t: np.ndarray) -> list[tuple[float, ...]]:
        """The objective's orientation reference at each time ``t`` [s], shape (N,).

        Nine floats, row-major, per time (a rotation); for an ``axis`` target the three
        floats of the world direction ``toward``. Empty for a position-only task.
        """
        o = self.orientation
        if o is None:
            return []
        if o.kind == "axis":
            assert o.toward is not None
            return [tuple(o.toward.tolist())] * len(t)
        return [tuple(r) for r in o.matrices(t).reshape(-1, 9).tolist()]


def rotation_angle(R_a: Sequence[float], R_b: Sequence[float]) -> float:
    """Angle of the rotation between two frames [rad], in [0, pi].

    Args:
        R_a: A rotation, nine floats, row-major.
        R_b: Another, the same way.
    """
    return 2.0 * math.asin(min(1.0, math.dist(R_a, R_b) * _CHORD_R))


def axis_angle(R: Sequence[float], axis: Sequence[float], toward: Sequence[float]) -> float:
    """Angle between the frame's ``axis`` (in the frame) and the world ``toward`` [rad].

    Args:
        R: The frame's rotation, nine floats, row-major.
        axis: Unit axis in the frame, three floats.
        toward: Unit world direction, three floats.
    """
    ax, ay, az = axis
    a = (
        R[0] * ax + R[1] * ay + R[2] * az,
        R[3] * ax + R[4] * ay + R[5] * az,
        R[6] * ax + R[7] * ay + R[8] * az,
    )
    return 2.0 * math.asin(min(1.0, 0.5 * math.dist(a, toward)))


def flat_quaternions(R: np.ndarray) -> np.ndarray:
    """Unit quaternions ``[x, y, z, w]``, shape (N, 4), of rotations ``R``, (N, 9) or (N, 3, 3)."""
    from scipy.spatial.transform import Rotation  # here: a position-only start needs no scipy

    return Rotation.from_matrix(np.asarray(R, float).reshape(-1, 3, 3)).as_quat()


def reference_frames(R_ee: np.ndarray, axis: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """The ``axis`` target's reference frames: each ``R_ee`` turned the least to meet it.

    ``R_align R_ee`` where ``R_align`` is the shortest rotation taking the frame's axis
    (``R_ee axis``) to ``toward``: the frame the spin-free target is closest to.

    Args:
        R_ee: End-effector rotations, shape (N, 3, 3).
        axis: Unit axis in the end-effector frame, shape (3,).
        toward: Unit world direction, shape (3,).

    Returns:
        Rotations, shape (N, 3, 3).
    """
    from scipy.spatial.transform import Rotation

    a = np.asarray(R_ee, float) @ np.asarray(axis, float)
    c = np.cross(a, toward)
    s = np.linalg.norm(c, axis=1)
    angle = np.arctan2(s, a @ toward)
    with np.errstate(invalid="ignore", divide="ignore"):
        v = np.where(s[:, None] > 1e-12, c / s[:, None] * angle[:, None], 0.0)
    return (Rotation.from_rotvec(v) * Rotation.from_matrix(R_ee)).as_matrix()
