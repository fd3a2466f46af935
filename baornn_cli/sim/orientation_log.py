"""What the run loop logs of an orientation task: the reference and actual frames, the error.

Used only in a run whose trajectory has an orientation (a position-only loop never calls it).
Per chunk of control steps the references are sampled at once (:meth:`OrientationLog.chunk`);
per step :meth:`OrientationLog.step` gives the objective its reference before the controller
runs, and :meth:`OrientationLog.record` what the step message carries: both frames as unit
quaternions ``[x, y, z, w]`` and the angle between them [rad]. For an ``axis`` target the
reference frame is the end effector's turned the least onto the target (the spin is free).
"""

from __future__ import annotations

import math

import numpy as np

from baornn_cli.control.objective import State
from baornn_cli.control.oriented import OrientedObjective
from baornn_cli.control.tasks import Task, flat_quaternions
from baornn_cli.geometry.engine import rotation_quaternion

__all__ = ["OrientationLog"]


class OrientationLog:
    """The orientation part of a run loop (see the module docstring).

    Args:
        objective: The run's objective (with an orientation term).
        task: Its task.
    """

    def __init__(self, objective: OrientedObjective, task: Task) -> None:
        self.objective = objective
        self.task = task
        self._refs: list[tuple[float, ...]] = []
        self._omega: list[list[float]] = []
        self._quats: list[tuple[float, ...]] = []
        o = task.orientation
        assert o is not None
        self._axis = objective.axis
        self._toward = tuple(o.toward.tolist()) if o.toward is not None else None
        # A step that did not move keeps its state: its record is the last one when the
        # reference is fixed (constant, axis), its quaternion in any case.
        self._fixed = o.kind != "path"
        self._last: tuple[State | None, tuple[tuple[float, ...], tuple[float, ...], float]] = (
            None, ((), (), 0.0))  # fmt: skip

    def chunk(self, times: np.ndarray) -> None:
        """Sample the references of the control steps at ``times`` [s], shape (N,)."""
        self._refs = self.task.orientation_references(times)
        o = self.task.orientation
        assert o is not None
        self._omega = o.angular_velocity(times).tolist()
        if self._axis is None and o.kind == "constant":
            self._quats = [tuple(flat_quaternions(np.array(self._refs[:1]))[0].tolist())] * len(
                times
            )
        elif self._axis is None:
            self._quats = list(map(tuple, flat_quaternions(np.array(self._refs)).tolist()))

    def step(self, i: int) -> None:
        """Give the objective the reference of the chunk's step ``i`` (before the controller)."""
        self.objective.set_orientation(self._refs[i], self._omega[i])

    def record(self, i: int, state: State) -> tuple[tuple[float, ...], tuple[float, ...], float]:
        """``(ref_quat, ee_quat, theta)`` of the chunk's step ``i`` at ``state``."""
        last, out = self._last
        if state is last and self._fixed:
            return out
        assert state.R_ee is not None
        ee = out[1] if state is last else rotation_quaternion(state.R_ee)
        theta = self.objective.orientation_error(state)
        if self._axis is None:
            out = (self._quats[i], ee, theta)
        else:
            out = (_turned(state.R_ee, ee, self._axis, self._toward), ee, theta)  # type: ignore[arg-type]
        self._last = (state, out)
        return out


def _turned(
    R: tuple[float, ...], ee: tuple[float, ...], axis: tuple[float, ...], toward: tuple[float, ...]
) -> tuple[float, ...]:
    """Quaternion of ``R`` turned the least so that its ``axis`` points along ``toward``."""
    ax, ay, az = axis
    a = (R[0] * ax + R[1] * ay + R[2] * az, R[3] * ax + R[4] * ay + R[5] * az,
         R[6] * ax + R[7] * ay + R[8] * az)  # fmt: skip
    tx, ty, tz = toward
    c = (a[1] * tz - a[2] * ty, a[2] * tx - a[0] * tz, a[0] * ty - a[1] * tx)
    s = math.hypot(*c)
    if s < 1e-12:
        return ee
    half = 0.5 * math.atan2(s, a[0] * tx + a[1] * ty + a[2] * tz)
    k = math.sin(half) / s
    x1, y1, z1, w1 = c[0] * k, c[1] * k, c[2] * k, math.cos(half)
    x2, y2, z2, w2 = ee
    return (
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
    )
