"""Orientation references R_r(t) of the end-effector frame: constant, per waypoint, or an axis.

The orientation is of the end-effector frame (the end-effector link's frame, or the tool
frame ``ee_offset`` places in it), in the world frame. Three kinds:

- ``constant``: one rotation for the whole path (``rpy`` or ``quaternion`` ``[x, y, z, w]``);
- ``path``: one rotation per waypoint, interpolated along the waypoint times by slerp
  (``interpolation: linear``) or by a C2 quaternion spline (``cubic``, scipy's
  ``RotationSpline``); before the first time the first is held, after the last the last;
- ``axis``: a 2-DOF target: the end-effector frame's ``axis`` (in that frame) points along
  the world direction ``toward``; the spin about it is free.

SO(3) stays in here and in :mod:`baornn_cli.control.tasks`: scipy's ``Rotation``, ``Slerp``
and ``RotationSpline`` do the interpolation. Parsing of the trajectory-file keys is in
:mod:`baornn_cli.inputs.orientation_files`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # scipy is imported where used: a position-only start does not load it
    from scipy.spatial.transform import Rotation

__all__ = [
    "DEFAULT_ORIENTATION_WEIGHT",
    "KINDS",
    "OrientationPath",
    "axis_path",
    "constant_path",
    "waypoint_path",
]

#: Default orientation weight ``w_o`` [m/rad]: 1 degree of orientation error weighs as 1 mm of
#: position error (docs/orientation.md, "The weight", gives the measurements behind it).
DEFAULT_ORIENTATION_WEIGHT = 0.001 / math.radians(1.0)

KINDS = ("constant", "path", "axis")
"""What an orientation reference fixes: one rotation, a rotation per waypoint, or an axis."""

_H = 1e-5  # half-step of the angular-velocity difference [s]


@dataclass(frozen=True, slots=True)
class OrientationPath:
    """The orientation reference of a trajectory.

    Attributes:
        kind: One of :data:`KINDS`.
        duration: The trajectory's duration [s] (times are clipped to [0, duration]).
        axis: ``axis`` kind: the end-effector frame's axis, unit, in that frame, shape (3,);
            else None.
        toward: ``axis`` kind: the world direction it should point along, unit, shape (3,).
        times: ``path`` kind: waypoint times [s], shape (K,); else empty.
        interp: The rotation at a time (internal; scipy Slerp / RotationSpline / constant).
    """

    kind: str
    duration: float
    axis: np.ndarray | None = None
    toward: np.ndarray | None = None
    times: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    interp: object = field(default=None, repr=False)

    def rotations(self, t: np.ndarray) -> Rotation:
        """Reference rotations at times ``t`` [s], shape (N,): a scipy ``Rotation`` of N.

        ``axis`` kind: one representative of the targets, the shortest rotation taking
        ``axis`` to ``toward``.
        """
        from scipy.spatial.transform import Rotation

        tt = np.clip(np.asarray(t, dtype=float).reshape(-1), 0.0, self.duration)
        if self.kind == "path":
            assert self.times is not None
            tt = np.clip(tt, self.times[0], self.times[-1])
            return self.interp(tt)  # type: ignore[operator]
        base = self.interp if self.kind == "constant" else _align(self.axis, self.toward)  # type: ignore[arg-type]
        assert isinstance(base, Rotation)
        return Rotation.from_quat(np.tile(base.as_quat(), (len(tt), 1)))

    def matrices(self, t: np.ndarray) -> np.ndarray:
        """:meth:`rotations` as matrices, shape (N, 3, 3)."""
        return self.rotations(t).as_matrix().reshape(-1, 3, 3)

    def angular_velocity(self, t: np.ndarray) -> np.ndarray:
        """Reference angular velocity in the world frame [rad/s], shape (N, 3).

        A central difference of :meth:`rotations` (``log(R(t+h) R(t-h)^T) / 2h``, h = 10 µs);
        zero for the constant and axis kinds.
        """
        tt = np.asarray(t, dtype=float).reshape(-1)
        if self.kind != "path":
            return np.zeros((len(tt), 3))
        a, b = self.rotations(tt + _H), self.rotations(tt - _H)
        w = (a * b.inv()).as_rotvec() / (2 * _H)
        outside = (tt + _H < 0.0) | (tt - _H > self.duration)
        w[outside] = 0.0
        return w


def _align(a: np.ndarray, b: np.ndarray) -> Rotation:
    """The shortest rotation taking unit vector ``a`` to unit vector ``b``."""
    from scipy.spatial.transform import Rotation

    c = np.cross(a, b)
    s, cos = float(np.linalg.norm(c)), float(a @ b)
    if s < 1e-12:
        if cos > 0:
            return Rotation.identity()
        perp = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return Rotation.from_rotvec(np.pi * perp / np.linalg.norm(perp))
    return Rotation.from_rotvec(c / s * np.arctan2(s, cos))


def constant_path(quat: np.ndarray, duration: float) -> OrientationPath:
    """A constant orientation: unit quaternion ``[x, y, z, w]`` (checked by the parser)."""
    from scipy.spatial.transform import Rotation

    return OrientationPath("constant", float(duration), interp=Rotation.from_quat(quat))


def axis_path(axis: np.ndarray, toward: np.ndarray, duration: float) -> OrientationPath:
    """The ``axis`` target: the frame's ``axis`` along world ``toward`` (both nonzero)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    b = np.asarray(toward, float) / np.linalg.norm(toward)
    return OrientationPath("axis", float(duration), axis=a, toward=b)


def waypoint_path(
    times: np.ndarray, quats: np.ndarray, interpolation: str, duration: float
) -> OrientationPath:
    """One orientation per waypoint, slerp (``linear``) or quaternion spline (``cubic``).

    Args:
        times: Strictly increasing waypoint times [s], shape (K,).
        quats: Unit quaternions ``[x, y, z, w]``, shape (K, 4).
        interpolation: ``"linear"`` or ``"cubic"``, as the positions.
        duration: The trajectory's duration [s].
    """
    from scipy.spatial.transform import Rotation, RotationSpline, Slerp

    t = np.asarray(times, float).reshape(-1)
    r = Rotation.from_quat(np.asarray(quats, float).reshape(-1, 4))
    if len(t) == 1:
        return constant_path(r[0].as_quat(), duration)
    interp = RotationSpline(t, r) if interpolation == "cubic" else Slerp(t, r)
    return OrientationPath("path", float(duration), times=t, interp=interp)
