"""Reference paths x_r(t): rectangle, circle and interpolated waypoints.

A :class:`Trajectory` maps time [s] to end-effector position [m] in the world
frame, vectorised over many times at once (the run loop samples every control
step in one call). Rectangles and circles are sampled exactly: the circle is
``x = c + r (cos(phi) a + sin(phi) b)`` with ``phi = phase + 2 pi t / T``
(eq. 26 of the paper; radius and duration are ours, docs/method.md), never a polyline.

Outside ``[0, duration]`` the reference holds its end points, so ``sample``
clips ``t`` and ``velocity`` is zero there. File formats are read by
:mod:`baornn_cli.inputs.trajectory_files`; :func:`load_trajectory` is the entry point;
whether the arm can reach the path is checked by :mod:`baornn_cli.inputs.reach`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.errors import TrajectoryError
from baornn_cli.inputs.curves import Circle, Curve, Polyline, Spline
from baornn_cli.inputs.orientation import OrientationPath
from baornn_cli.inputs.orientation_files import OrientationSpec, build_orientation
from baornn_cli.inputs.resources import builtin_trajectories
from baornn_cli.inputs.trajectory_files import BOUNDARIES, TRAJECTORY_SUFFIXES, read_trajectory_file

KINDS = ("rectangle", "circle", "waypoints")
"""Trajectory types a file's ``type`` key may name."""

_TOL = 1e-6  # geometric tolerance for right angles / perpendicular axes


@dataclass(frozen=True, slots=True)
class Trajectory:
    """A reference path for the end effector.

    Attributes:
        name: Display name (the file's ``name`` key, else its stem).
        kind: One of :data:`KINDS`.
        duration: Length of the path in time [s], > 0.
        source: File it was read from, or None if built in code.
        curve: The curve evaluated by :meth:`sample` (internal).
        knots: Times [s] where the path has corners or waypoints, shape (K,)
            (empty for a circle); :func:`~baornn_cli.inputs.reach.check_reach` samples them
            exactly.
        orientation: The end-effector frame's orientation reference, or None for a
            position-only path (:mod:`baornn_cli.inputs.orientation`).

    """

    name: str
    kind: str
    duration: float
    source: Path | None
    curve: Curve = field(repr=False)
    knots: np.ndarray = field(repr=False)
    orientation: OrientationPath | None = field(default=None, repr=False)

    def sample(self, t: np.ndarray | float) -> np.ndarray:
        """Return the reference positions x_r(t).

        Args:
            t: Times [s], any shape S (usually (N,)); clipped to [0, duration].

        Returns:
            Positions [m], shape S + (3,).

        """
        tt = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        return self.curve.position(tt)

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        """Return the reference velocities xdot_r(t), the time derivative of :meth:`sample`.

        Analytic for rectangles and circles, the spline derivative for cubic
        waypoints. At a corner or waypoint the derivative of the segment being
        entered is returned (at ``duration``: of the segment being left).

        Args:
            t: Times [s], any shape S; zero velocity outside [0, duration].

        Returns:
            Velocities [m/s], shape S + (3,).

        """
        tt = np.asarray(t, dtype=float)
        v = self.curve.velocity(np.clip(tt, 0.0, self.duration))
        return np.where(((tt < 0.0) | (tt > self.duration))[..., None], 0.0, v)

    @property
    def label(self) -> str:
        """The trajectory in messages: its file, else its name."""
        return _label(self.source, self.name)

    def x_ref(self, t: float) -> np.ndarray:
        """Return the reference position at one time ``t`` [s], shape (3,) [m]."""
        return self.sample(float(t))

    def xdot_ref(self, t: float) -> np.ndarray:
        """Return the reference velocity at one time ``t`` [s], shape (3,) [m/s]."""
        return self.velocity(float(t))


def _label(source: Path | None, name: str) -> str:
    return str(source) if source is not None else name


def rectangle(
    corners: np.ndarray,
    duration: float,
    name: str = "rectangle",
    source: Path | None = None,
    orientation: OrientationSpec | None = None,
) -> Trajectory:
    """Make a closed rectangle traversed once at constant speed from ``corners[0]``.

    Args:
        corners: The four corners in traversal order [m], shape (4,3); consecutive
            sides must meet at right angles (tolerance 1e-6).
        duration: Time for the full perimeter [s], > 0.
        name: Display name.
        source: File the values came from (for error messages).
        orientation: A constant or axis orientation (:mod:`~baornn_cli.inputs.orientation_files`).

    Raises:
        TrajectoryError: If the corners are not a rectangle or duration ≤ 0.

    """
    where = _label(source, name)
    c = np.asarray(corners, dtype=float)
    if c.shape != (4, 3):
        raise TrajectoryError(f"{where}: corners: expected 4 corners, got {len(c)} (allowed: 4)")
    _positive(duration, where, "duration")
    sides = np.roll(c, -1, axis=0) - c
    lengths = np.linalg.norm(sides, axis=1)
    if np.any(lengths < _TOL):
        raise TrajectoryError(f"{where}: corners: two consecutive corners coincide")
    unit = sides / lengths[:, None]
    cosines = np.abs(np.sum(unit * np.roll(unit, -1, axis=0), axis=1))
    if np.any(cosines > _TOL) or abs(lengths[0] - lengths[2]) > _TOL:
        raise TrajectoryError(
            f"{where}: corners: not a rectangle in traversal order "
            "(allowed: 4 corners whose consecutive sides meet at right angles)"
        )
    knots = np.concatenate([[0.0], np.cumsum(lengths)])
    curve = Polyline(knots, np.vstack([c, c[:1]]), rate=knots[-1] / duration)
    o = build_orientation(orientation, None, "linear", duration)
    return Trajectory(name, "rectangle", float(duration), source, curve, knots / curve.rate, o)


def circle(
    center: np.ndarray,
    axis_a: np.ndarray,
    axis_b: np.ndarray,
    radius: float,
    duration: float,
    phase: float = 0.0,
    name: str = "circle",
    source: Path | None = None,
    orientation: OrientationSpec | None = None,
) -> Trajectory:
    """Make a circle traversed once: ``x = c + r (cos(phi) a + sin(phi) b)``.

    ``phi = phase + 2 pi t / T``; sampled exactly, never as a polyline.

    Args:
        center: Centre ``c`` [m], shape (3,).
        axis_a: Direction of the start point from the centre (for phase 0), shape (3,);
            any length > 0, normalised here.
        axis_b: Direction of travel at the start, shape (3,); must be perpendicular
            to ``axis_a`` (|cos| ≤ 1e-6), normalised here.
        radius: ``r`` [m], > 0.
        duration: Time for one revolution ``T`` [s], > 0.
        phase: Start angle [rad].
        name: Display name.
        source: File the values came from (for error messages).
        orientation: A constant or axis orientation (:mod:`~baornn_cli.inputs.orientation_files`).

    Raises:
        TrajectoryError: For a radius or duration ≤ 0 or degenerate axes.

    """
    where = _label(source, name)
    _positive(radius, where, "radius")
    _positive(duration, where, "duration")
    a, b = np.asarray(axis_a, dtype=float), np.asarray(axis_b, dtype=float)
    for key, v in (("axis_a", a), ("axis_b", b)):
        if np.linalg.norm(v) < _TOL:
            raise TrajectoryError(f"{where}: {key}: zero-length axis (allowed: a nonzero vector)")
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    if abs(a @ b) > _TOL:
        raise TrajectoryError(
            f"{where}: axis_b: not perpendicular to axis_a (cos = {a @ b:.3g}; "
            "allowed: |cos| ≤ 1e-6)"
        )
    b = b - (a @ b) * a  # remove the tolerated residue so |x - c| == r exactly
    b /= np.linalg.norm(b)
    curve = Circle(
        np.asarray(center, dtype=float), a, b, float(radius), 2.0 * np.pi / duration, float(phase)
    )
    o = build_orientation(orientation, None, "linear", duration)
    return Trajectory(name, "circle", float(duration), source, curve, np.empty(0), o)


def waypoints(
    times: np.ndarray,
    points: np.ndarray,
    interpolation: str = "linear",
    boundary: str = "natural",
    duration: float | None = None,
    name: str = "waypoints",
    source: Path | None = None,
    orientation: OrientationSpec | None = None,
) -> Trajectory:
    """Make a path through ``points`` at ``times``, interpolated.

    Before ``times[0]`` the path holds ``points[0]``; after ``times[-1]`` (up to
    ``duration``) it holds ``points[-1]``.

    Args:
        times: Strictly increasing times [s], ≥ 0, shape (K,).
        points: Positions [m], shape (K,3). K ≥ 1 for linear, ≥ 2 for cubic.
        interpolation: ``"linear"`` or ``"cubic"`` (scipy ``CubicSpline``, C2).
        boundary: Cubic end condition: ``"natural"`` (zero acceleration at the
            ends), ``"clamped"`` (zero velocity at the ends) or ``"periodic"``
            (closed loop; first and last point must be equal).
        duration: Path length in time [s]; default ``times[-1]``; must be ≥ it and > 0.
        name: Display name.
        source: File the values came from (for error messages).
        orientation: A constant or axis orientation, or ``("path", quats)`` with one unit
            quaternion per point, shape (K, 4), interpolated as the points are (slerp for
            linear, a quaternion spline for cubic).

    Raises:
        TrajectoryError: For bad times, too few points or an unknown option.

    """
    where = _label(source, name)
    t = np.asarray(times, dtype=float).reshape(-1)
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(t) != len(p):
        raise TrajectoryError(
            f"{where}: points: {len(p)} points for {len(t)} times (allowed: one point per time)"
        )
    if interpolation not in ("linear", "cubic"):
        raise TrajectoryError(
            f"{where}: interpolation: unknown value {interpolation!r} (allowed: linear, cubic)"
        )
    needed = 2 if interpolation == "cubic" else 1
    if len(t) < needed:
        raise TrajectoryError(
            f"{where}: points: {len(t)} given (allowed: at least {needed} for {interpolation})"
        )
    if t[0] < 0:
        raise TrajectoryError(f"{where}: times: first time {t[0]:g} < 0 (allowed: times ≥ 0)")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if len(bad):
        i = int(bad[0]) + 1
        raise TrajectoryError(
            f"{where}: times[{i}]: {t[i]:g} after {t[i - 1]:g} (allowed: strictly increasing)"
        )
    T = float(t[-1]) if duration is None else float(duration)
    if t[-1] > T:
        raise TrajectoryError(
            f"{where}: duration: {T:g} s ends before the last time {t[-1]:g} s "
            "(allowed: ≥ the last waypoint time)"
        )
    _positive(T, where, "duration")
    curve: Curve
    if interpolation == "linear":
        curve = Polyline(t, p)
    else:
        if boundary not in BOUNDARIES:
            raise TrajectoryError(
                f"{where}: boundary: unknown value {boundary!r} (allowed: {', '.join(BOUNDARIES)})"
            )
        if boundary == "periodic" and not np.allclose(p[0], p[-1], rtol=0, atol=1e-12):
            raise TrajectoryError(
                f"{where}: points: periodic boundary needs the last point equal to the first"
            )
        curve = Spline.fit(t, p, boundary)
    o = build_orientation(orientation, t, interpolation, T)
    return Trajectory(name, "waypoints", T, source, curve, t, o)


def _positive(value: float, where: str, key: str) -> None:
    if not value > 0:
        raise TrajectoryError(f"{where}: {key}: {value:g} (allowed: > 0)")


def load_trajectory(spec: str | Path) -> Trajectory:
    """Load a trajectory by built-in name or from a YAML/CSV file.

    A string without a directory separator and without a ``.yaml``/``.yml``/
    ``.csv`` suffix is a built-in name (``"circle"``); anything else is a path.

    Args:
        spec: Built-in name or file path.

    Raises:
        TrajectoryError: Unknown built-in name (listing the names), or a bad file.

    """
    if isinstance(spec, str) and is_builtin_name(spec):
        builtins = builtin_trajectories()
        if spec not in builtins:
            raise TrajectoryError(
                f"{spec}: unknown built-in trajectory (allowed: {', '.join(builtins)}, "
                "or a path to a .yaml/.yml/.csv file)"
            )
        path = builtins[spec]
    else:
        path = Path(spec).expanduser()
    kind, kwargs = read_trajectory_file(path)
    return build_trajectory(kind, **kwargs, source=path)


def build_trajectory(kind: str, **kwargs: Any) -> Trajectory:
    """Make a trajectory of ``kind`` (:data:`KINDS`) with that builder's keyword arguments."""
    if kind == "rectangle":
        return rectangle(**kwargs)
    if kind == "circle":
        return circle(**kwargs)
    return waypoints(**kwargs)


def is_builtin_name(spec: str) -> bool:
    """Whether ``spec`` is read as a built-in trajectory name rather than a path."""
    return "/" not in spec and "\\" not in spec and Path(spec).suffix not in TRAJECTORY_SUFFIXES
