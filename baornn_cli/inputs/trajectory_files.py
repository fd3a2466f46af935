"""Trajectory files: YAML (rectangle, circle, waypoints) and CSV (``t,x,y,z``).

Formats (units: metres and seconds; every key below is checked, unknown keys
are errors)::

    type: rectangle            # constant speed along the perimeter, from corners[0]
    corners: [[0.2, 0.6, 0.8], [-0.1, 0.6, 0.8], [-0.1, 0.6, 0.2], [0.2, 0.6, 0.2]]
    duration: 50.0
    name: rectangle            # optional, default: file stem

    type: circle               # x = center + radius (cos(phi) axis_a + sin(phi) axis_b)
    center: [0.0, 0.6, 0.5]    # phi = phase + 2 pi t / duration
    axis_a: [1, 0, 0]
    axis_b: [0, 0, 1]          # perpendicular to axis_a; both normalised
    radius: 0.2
    duration: 50.0
    phase: 0.0                 # optional [rad]

    type: waypoints
    times: [0, 5, 10]          # or  file: path.csv  (relative to this YAML file)
    points: [[...], [...], [...]]
    interpolation: linear      # optional: linear (default) | cubic (scipy CubicSpline)
    boundary: natural          # optional, cubic only: natural (default) | clamped | periodic
    duration: 12.0             # optional, ≥ last time; holds the last point after it

A bare CSV file with the header ``t,x,y,z`` is a linear waypoints trajectory. Every form
also takes an optional ``orientation`` (and waypoints ``orientations``, one per point, or
CSV columns ``qx,qy,qz,qw`` or ``roll,pitch,yaw``): :mod:`baornn_cli.inputs.orientation_files`.
This module only parses and checks types; geometry is checked by the builders
in :mod:`baornn_cli.inputs.trajectory`, which is where trajectories are made.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.errors import InputError, TrajectoryError
from baornn_cli.inputs.orientation_files import (
    CSV_ORIENTATION,
    QUAT_TOL,
    orientation_spec,
    rpy_quaternion,
    waypoint_orientations,
)
from baornn_cli.inputs.userfiles import (
    as_mapping,
    as_number,
    as_numbers,
    as_str,
    as_vector3,
    as_vectors,
    check_keys,
    read_yaml,
)

TRAJECTORY_SUFFIXES = (".yaml", ".yml", ".csv")
"""File suffixes read as trajectory files."""

BOUNDARIES = ("natural", "clamped", "periodic")
"""End conditions of a cubic waypoint spline."""

CSV_HEADER = ("t", "x", "y", "z")

_E = TrajectoryError
FILE_KEYS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "rectangle": (("type", "corners", "duration"), ("name",)),
    "circle": (("type", "center", "axis_a", "axis_b", "radius", "duration"), ("name", "phase")),
    "waypoints": (
        ("type",),
        ("name", "times", "points", "file", "interpolation", "boundary", "duration"),
    ),
}
"""Required and optional keys of each trajectory ``type`` (and of an obstacle's motion)."""

#: Optional keys every trajectory file adds to :data:`FILE_KEYS` (not motions): the
#: orientation of the end-effector frame (``orientations``: waypoints only).
ORIENTATION_KEYS = ("orientation", "orientations")


def read_trajectory_file(path: Path) -> tuple[str, dict[str, Any]]:
    """Parse a trajectory file into its kind and the builder's keyword arguments.

    Args:
        path: A ``.yaml``/``.yml`` or ``.csv`` file.

    Returns:
        ``(kind, kwargs)``: kind is ``"rectangle"``, ``"circle"`` or ``"waypoints"``;
        kwargs are the arguments of the builder of that name, without ``source``.

    Raises:
        TrajectoryError: One line naming the file and the field.

    """
    if path.suffix.lower() not in TRAJECTORY_SUFFIXES:
        raise _E(f"{path}: unknown file type (allowed: {', '.join(TRAJECTORY_SUFFIXES)})")
    if not path.is_file():
        raise _E(f"{path}: file not found")
    if path.suffix.lower() == ".csv":
        times, points, quats = read_pose_csv(path)
        out = {"times": times, "points": points, "name": path.stem}
        return "waypoints", out if quats is None else {**out, "orientation": ("path", quats)}
    data = read_yaml(path, _E)
    if data is None:
        raise _E(f"{path}: empty file (required: type, one of {', '.join(FILE_KEYS)})")
    data = as_mapping(data, str(path), _E)
    if "type" not in data:
        raise _E(f"{path}: type: missing (allowed: {', '.join(FILE_KEYS)})")
    kind = data["type"]
    if kind not in FILE_KEYS:
        raise _E(f"{path}: type: unknown value {kind!r} (allowed: {', '.join(FILE_KEYS)})")
    required, optional = FILE_KEYS[kind]
    extra = ORIENTATION_KEYS if kind == "waypoints" else ORIENTATION_KEYS[:1]
    check_keys(data, str(path), _E, required, optional + extra)

    def at(key: str) -> str:
        return f"{path}: {key}"

    kwargs: dict[str, Any] = {"name": as_str(data.get("name", path.stem), at("name"), _E)}
    if kind in ("rectangle", "circle"):
        kwargs.update(shape_args(kind, data, at, _E))
    else:
        kwargs.update(_waypoint_args(path, data))
    if "orientation" in data:
        if "orientation" in kwargs:
            raise _E(f"{path}: orientation: not allowed together with per-point orientations")
        kwargs["orientation"] = orientation_spec(data["orientation"], at("orientation"), _E)
    return kind, kwargs


def shape_args(
    kind: str, data: dict[str, Any], at: Callable[[str], str], error: type[InputError]
) -> dict[str, Any]:
    """Keyword arguments of the ``rectangle`` or ``circle`` builder from a checked mapping.

    Args:
        kind: ``"rectangle"`` or ``"circle"``.
        data: The mapping, its keys already checked for ``kind``.
        at: The field of a key as messages name it.
        error: Exception class raised for a bad value.
    """
    kwargs: dict[str, Any] = {}
    if kind == "rectangle":
        kwargs["corners"] = as_vectors(data["corners"], at("corners"), error)
        kwargs["duration"] = as_number(data["duration"], at("duration"), error)
    else:
        for key in ("center", "axis_a", "axis_b"):
            kwargs[key] = as_vector3(data[key], at(key), error)
        for key in ("radius", "duration"):
            kwargs[key] = as_number(data[key], at(key), error)
        kwargs["phase"] = as_number(data.get("phase", 0.0), at("phase"), error)
    return kwargs


def waypoint_choices(
    data: dict[str, Any], at: Callable[[str], str], error: type[InputError]
) -> dict[str, str]:
    """The ``interpolation`` and ``boundary`` values a waypoint mapping gives, checked."""
    out: dict[str, str] = {}
    for key, allowed in (("interpolation", ("linear", "cubic")), ("boundary", BOUNDARIES)):
        if key in data:
            value = data[key]
            if value not in allowed:
                raise error(f"{at(key)}: unknown value {value!r} (allowed: {', '.join(allowed)})")
            out[key] = value
    return out


def _waypoint_args(path: Path, data: dict[str, Any]) -> dict[str, Any]:
    """Keyword arguments of ``waypoints`` from a ``type: waypoints`` mapping."""
    out: dict[str, Any] = {}
    if "file" in data:
        for key in ("times", "points"):
            if key in data:
                raise _E(f"{path}: {key}: not allowed together with file (allowed: one of them)")
        csv = Path(as_str(data["file"], f"{path}: file", _E)).expanduser()
        csv = csv if csv.is_absolute() else path.parent / csv
        if not csv.is_file():
            raise _E(f"{path}: file: {csv} not found")
        out["times"], out["points"], quats = read_pose_csv(csv)
        if "orientations" in data:
            raise _E(f"{path}: orientations: not allowed together with file (allowed: CSV columns)")
        if quats is not None:
            out["orientation"] = ("path", quats)
    else:
        for key in ("times", "points"):
            if key not in data:
                raise _E(f"{path}: {key}: missing (required: times and points, or file)")
        out["times"] = as_numbers(data["times"], f"{path}: times", _E)
        out["points"] = as_vectors(data["points"], f"{path}: points", _E)
        if "orientations" in data:
            where = f"{path}: orientations"
            quats = waypoint_orientations(data["orientations"], len(out["points"]), where, _E)
            out["orientation"] = ("path", quats)
    out.update(waypoint_choices(data, lambda key: f"{path}: {key}", _E))
    if "boundary" in data and data.get("interpolation", "linear") != "cubic":
        raise _E(f"{path}: boundary: only used with interpolation: cubic")
    if "duration" in data:
        out["duration"] = as_number(data["duration"], f"{path}: duration", _E)
    return out


def read_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a ``t,x,y,z`` CSV file: times [s], shape (K,), and points [m], shape (K, 3).

    See :func:`read_pose_csv`; orientation columns are not allowed here.
    """
    times, points, _ = read_pose_csv(path, orientation=False)
    return times, points


def read_pose_csv(
    path: Path, orientation: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Read a ``t,x,y,z`` CSV file, optionally with orientation columns.

    The first line must be the header ``t,x,y,z``; each further line one sample
    of finite numbers, times strictly increasing. Blank lines at the very end
    are ignored; anywhere else they are errors.

    With ``orientation``, the header may go on with ``qx,qy,qz,qw`` (a unit quaternion)
    or ``roll,pitch,yaw`` [rad] (:data:`CSV_ORIENTATION`), on every line.

    Args:
        path: The CSV file.
        orientation: Whether orientation columns are allowed.

    Returns:
        Times [s], shape (K,), points [m], shape (K,3), and unit quaternions
        ``[x, y, z, w]``, shape (K, 4), or None without orientation columns.

    Raises:
        TrajectoryError: Naming the file, line number and column.

    """
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise _E(f"{path}: cannot read file: {exc}") from exc
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise _E(f"{path}: line 1: empty file (required: header t,x,y,z)")
    header = tuple(c.strip().lower() for c in lines[0].split(","))
    allowed = [CSV_HEADER] + [CSV_HEADER + o for o in CSV_ORIENTATION if orientation]
    if header not in allowed:
        more = " or ".join(",".join(o) for o in CSV_ORIENTATION)
        tail = f", optionally followed by {more}" if orientation else ""
        raise _E(f"{path}: line 1: header {lines[0].strip()!r} (allowed: t,x,y,z){tail}")
    width = len(header)
    rows = np.empty((len(lines) - 1, width))
    for n, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        if not line.strip():
            raise _E(f"{path}: line {n}: blank line (allowed: {','.join(header)} numbers)")
        if len(cells) != width:
            raise _E(
                f"{path}: line {n}: {len(cells)} cells (allowed: {width} cells {','.join(header)})"
            )
        if width > 4 and any(not c.strip() for c in cells[4:]):
            raise _E(
                f"{path}: line {n}: {header[4]}: orientation on only some waypoints "
                "(allowed: on every line, or none)"
            )
        for j, (col, cell) in enumerate(zip(header, cells, strict=True)):
            rows[n - 2, j] = _cell(path, n, col, cell)
        if n > 2 and rows[n - 2, 0] <= rows[n - 3, 0]:
            raise _E(
                f"{path}: line {n}: t: {rows[n - 2, 0]:g} after {rows[n - 3, 0]:g} "
                "(allowed: strictly increasing times)"
            )
    if len(rows) == 0:
        raise _E(f"{path}: line 2: no samples after the header (required: at least 1)")
    times, points = rows[:, 0].copy(), rows[:, 1:4].copy()
    if width == 4:
        return times, points, None
    if width == 7:
        return times, points, rpy_quaternion(rows[:, 4:])
    quats = rows[:, 4:]
    norms = np.linalg.norm(quats, axis=1)
    bad = np.flatnonzero(np.abs(norms - 1.0) > QUAT_TOL)
    if len(bad):
        raise _E(
            f"{path}: line {int(bad[0]) + 2}: qx,qy,qz,qw: norm {norms[bad[0]]:.6g} is not 1 "
            f"(allowed: a unit quaternion, norm within {QUAT_TOL:g} of 1)"
        )
    return times, points, quats / norms[:, None]


def _cell(path: Path, line: int, col: str, cell: str) -> float:
    """Parse one CSV cell as a finite float."""
    text = cell.strip()
    if not text:
        raise _E(f"{path}: line {line}: {col}: blank cell (allowed: a finite number)")
    try:
        value = float(text)
    except ValueError:
        raise _E(
            f"{path}: line {line}: {col}: not a number {text!r} (allowed: a finite number)"
        ) from None
    if not math.isfinite(value):
        raise _E(f"{path}: line {line}: {col}: non-finite value {text} (allowed: a finite number)")
    return value
