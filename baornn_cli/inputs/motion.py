"""Moving obstacles: the ``motion:`` and ``spin:`` keys of a scene file.

An obstacle's origin follows a path in any trajectory form (:mod:`baornn_cli.inputs.trajectory`)::

    motion: {type: circle, center: [...], axis_a: [...], axis_b: [...], radius: r, duration: T}
    motion: {type: rectangle, corners: [[...] x4], duration: T}
    motion: {type: waypoints, times: [...], points: [...]}   # or file: path.csv, interpolation, ...
    motion: path.csv                                        # a t,x,y,z file, or a trajectory YAML
    spin: [wx, wy, wz]                                      # [rad/s], world axes, about the origin

Circles and rectangles repeat with their ``duration`` as period; waypoint motions hold their
end points outside their time span. The obstacle frame rotates about its own origin at the
constant angular velocity ``spin`` (world axes): ``R(t) = exp([spin]x t) R0``, with ``R0``
from ``rpy``/``quaternion``. Paths are relative to the scene file.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.errors import SceneError, TrajectoryError, where
from baornn_cli.inputs.curves import Circle, Polyline
from baornn_cli.inputs.trajectory import Trajectory, build_trajectory
from baornn_cli.inputs.trajectory_files import (
    FILE_KEYS,
    TRAJECTORY_SUFFIXES,
    read_csv,
    read_trajectory_file,
    shape_args,
    waypoint_choices,
)
from baornn_cli.inputs.userfiles import as_number, as_numbers, as_str, as_vector3, as_vectors

MOTION_TYPES = ("circle", "rectangle", "waypoints")
"""The ``type`` values a ``motion:`` mapping may name."""

# The keys of a trajectory file's types, but no ``name`` (the obstacle names the motion).
_KEYS = {
    kind: (required, tuple(k for k in optional if k != "name"))
    for kind, (required, optional) in FILE_KEYS.items()
}


def axis_angle_matrix(w: np.ndarray) -> np.ndarray:
    """Rotation matrix ``exp([w]x)`` of a rotation vector ``w`` [rad], shape (3,) (Rodrigues)."""
    w = np.asarray(w, dtype=float)
    angle = float(np.linalg.norm(w))
    if angle == 0.0:
        return np.eye(3)
    k = w / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


@dataclass(frozen=True, slots=True)
class Motion:
    """The pose of a moving obstacle's frame over time.

    Attributes:
        path: Position of the obstacle origin over time, world frame [m]; None when the
            origin stays at ``position`` (a spin only).
        periodic: Whether ``path`` repeats with period ``path.duration`` (circles and
            rectangles); else it holds its end points outside ``[0, duration]``.
        position: The fixed origin [m], shape (3,), used when ``path`` is None.
        rotation: Obstacle frame orientation at t = 0, shape (3, 3).
        spin: Angular velocity of the frame about its origin, world axes [rad/s], shape (3,).
        files: The trajectory files read (they validate the scene's load-cache entry).
    """

    path: Trajectory | None
    periodic: bool
    position: np.ndarray
    rotation: np.ndarray
    spin: np.ndarray
    files: tuple[Path, ...] = ()
    _fast: tuple[Any, ...] | None = field(default=None, repr=False, compare=False)
    _spinning: bool = field(default=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # Plain-float copies of a polyline's or circle's data: a pose per control step then
        # costs a few µs instead of numpy's per-call overhead on scalars (~20 µs).
        curve = None if self.path is None else self.path.curve
        fast: tuple[Any, ...] | None = None
        if isinstance(curve, Polyline):
            fast = ("polyline", curve.knots.tolist(), curve.points.tolist(), float(curve.rate))
        elif isinstance(curve, Circle):
            c, a, b = curve.center.tolist(), curve.a.tolist(), curve.b.tolist()
            fast = ("circle", c, a, b, curve.radius, curve.omega, curve.phase)
        object.__setattr__(self, "_fast", fast)
        object.__setattr__(self, "_spinning", bool(np.any(self.spin)))

    def origin(self, t: float) -> np.ndarray:
        """World position of the obstacle origin at time ``t`` [s], shape (3,) [m]."""
        if self.path is None:
            return np.array(self.position, dtype=float)
        tt = float(t) % self.path.duration if self.periodic else float(t)
        tt = min(max(tt, 0.0), self.path.duration)  # Trajectory.sample clips the same way
        fast = self._fast
        if fast is None:  # a cubic spline
            return np.asarray(self.path.sample(tt), dtype=float)
        if fast[0] == "circle":
            _, c, a, b, r, omega, phase = fast
            phi = phase + omega * tt
            ca, sb = r * math.cos(phi), r * math.sin(phi)
            return np.array((c[0] + ca * a[0] + sb * b[0], c[1] + ca * a[1] + sb * b[1],
                             c[2] + ca * a[2] + sb * b[2]))  # fmt: skip
        _, knots, points, rate = fast
        if len(knots) == 1:
            return np.array(points[0], dtype=float)
        s = min(max(tt * rate, knots[0]), knots[-1])
        i = min(max(bisect.bisect_right(knots, s) - 1, 0), len(knots) - 2)
        f = (s - knots[i]) / (knots[i + 1] - knots[i])
        p, q = points[i], points[i + 1]
        return np.array(
            (p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]), p[2] + f * (q[2] - p[2]))
        )

    def placement(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Rotation (3, 3) and origin (3,) [m] of the obstacle frame at time ``t`` [s].

        Without a spin the rotation is the one array :attr:`rotation` (do not modify it).
        """
        if self._spinning:
            return axis_angle_matrix(self.spin * float(t)) @ self.rotation, self.origin(t)
        return self.rotation, self.origin(t)

    def pose(self, t: float) -> np.ndarray:
        """World pose of the obstacle frame at time ``t`` [s], shape (4, 4)."""
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self.placement(t)
        return T


def parse_motion(
    src: Path,
    at: str,
    item: dict[str, Any],
    position: np.ndarray,
    rotation: np.ndarray,
) -> Motion | None:
    """The motion of one obstacle mapping, or None when it has neither ``motion`` nor ``spin``.

    Args:
        src: The scene file (paths are relative to it; messages name it).
        at: The obstacle's field prefix (``obstacles[i]``).
        item: The obstacle mapping.
        position: Its ``position`` [m], shape (3,) (the origin when only spinning).
        rotation: Its orientation at t = 0, shape (3, 3).

    Raises:
        SceneError: One line naming the file and field (``position`` with ``motion``, an
            unknown form, a bad trajectory value, a bad ``spin``).
    """
    if "motion" not in item and "spin" not in item:
        return None
    spin = np.zeros(3)
    if "spin" in item:
        spin = as_vector3(item["spin"], where(src, f"{at}.spin"), SceneError)
    path: Trajectory | None = None
    files: list[Path] = []
    if "motion" in item:
        if "position" in item:
            raise SceneError(
                f"{where(src, f'{at}.position')}: not allowed together with motion "
                "(allowed: one of them; motion gives the origin at every time)"
            )
        path = _path(src, f"{at}.motion", item["motion"], files)
    periodic = path is not None and path.kind in ("circle", "rectangle")
    start = np.array(position if path is None else path.sample(0.0), dtype=float)
    return Motion(path, periodic, start, np.array(rotation), spin, tuple(files))


def _path(src: Path, at: str, spec: Any, files: list[Path]) -> Trajectory:
    """The trajectory of a ``motion:`` value (a file path or an inline mapping).

    Appends the files it reads to ``files``.
    """
    prefix = where(src, at)
    try:
        if isinstance(spec, str):
            file = Path(spec).expanduser()
            file = file if file.is_absolute() else src.parent / file
            if file.suffix.lower() not in TRAJECTORY_SUFFIXES:
                raise SceneError(
                    f"{prefix}: unknown file type {file.suffix!r} "
                    f"(allowed: {', '.join(TRAJECTORY_SUFFIXES)}, or a mapping with type: "
                    f"{', '.join(MOTION_TYPES)})"
                )
            if not file.is_file():
                raise SceneError(f"{prefix}: file not found: {file}")
            files.append(file.resolve())
            kind, kwargs = read_trajectory_file(file)
            kwargs["source"] = file
        elif isinstance(spec, dict):
            kind, kwargs = _inline(src, prefix, spec, files)
            kwargs["name"] = prefix  # builder messages start with it
        else:
            raise SceneError(
                f"{prefix}: expected a mapping with type: {', '.join(MOTION_TYPES)} or a "
                f"trajectory file path, got {spec!r}"
            )
        return build_trajectory(kind, **kwargs)
    except TrajectoryError as exc:
        text = str(exc)
        if not text.startswith(prefix):  # a message about the file only
            text = f"{prefix}: {text}"
        raise SceneError(text) from exc


def _inline(
    src: Path, prefix: str, spec: dict[str, Any], files: list[Path]
) -> tuple[str, dict[str, Any]]:
    """Parse an inline motion mapping into a builder kind and keyword arguments."""
    kind = spec.get("type")
    if kind not in _KEYS:
        raise SceneError(
            f"{prefix}.type: unknown value {kind!r} (allowed: {', '.join(MOTION_TYPES)})"
        )
    required, optional = _KEYS[kind]
    for key in spec:
        if key not in required + optional:
            raise SceneError(
                f"{prefix}.{key}: unknown key for type {kind} "
                f"(allowed: {', '.join(required + optional)})"
            )
    for key in required:
        if key not in spec:
            raise SceneError(f"{prefix}.{key}: missing (required for type {kind})")

    def at(key: str) -> str:
        return f"{prefix}.{key}"

    E = SceneError
    if kind in ("rectangle", "circle"):
        return kind, shape_args(kind, spec, at, E)
    kw: dict[str, Any] = {}
    if "file" in spec:
        for key in ("times", "points"):
            if key in spec:
                raise E(f"{at(key)}: not allowed together with file (allowed: one of them)")
        csv = Path(as_str(spec["file"], at("file"), E)).expanduser()
        csv = csv if csv.is_absolute() else src.parent / csv
        if not csv.is_file():
            raise E(f"{at('file')}: file not found: {csv}")
        files.append(csv.resolve())
        kw["times"], kw["points"] = read_csv(csv)
    else:
        for key in ("times", "points"):
            if key not in spec:
                raise E(f"{at(key)}: missing (required: times and points, or file)")
        kw["times"] = as_numbers(spec["times"], at("times"), E)
        kw["points"] = as_vectors(spec["points"], at("points"), E)
    kw.update(waypoint_choices(spec, at, E))
    if "duration" in spec:
        kw["duration"] = as_number(spec["duration"], at("duration"), E)
    return kind, kw
