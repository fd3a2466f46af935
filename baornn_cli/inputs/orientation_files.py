"""The orientation keys of trajectory files, parsed and checked (units rad, quaternions x y z w).

Every trajectory form takes an optional ``orientation`` mapping::

    orientation: {rpy: [3.14159, 0, 0]}            # constant (URDF roll-pitch-yaw, radians)
    orientation: {quaternion: [1, 0, 0, 0]}         # constant, [x, y, z, w], unit norm
    orientation: {axis: [0, 0, 1], toward: [0, 0, -1]}  # the frame's z axis points down

and ``waypoints`` one per point instead (inline ``orientations:``, a list of ``{rpy: ...}``
or ``{quaternion: ...}`` mappings, one per point; or CSV columns ``qx,qy,qz,qw`` or
``roll,pitch,yaw`` after ``t,x,y,z``). What the values mean is in
:mod:`baornn_cli.inputs.orientation`; this module returns an :data:`OrientationSpec` that the
trajectory builders turn into an :class:`~baornn_cli.inputs.orientation.OrientationPath`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from baornn_cli.errors import InputError
from baornn_cli.inputs.orientation import OrientationPath, axis_path, constant_path, waypoint_path
from baornn_cli.inputs.userfiles import as_mapping, as_number, check_keys

__all__ = [
    "CSV_ORIENTATION",
    "QUAT_TOL",
    "OrientationSpec",
    "as_quaternion",
    "build_orientation",
    "orientation_spec",
    "waypoint_orientations",
]

#: Allowed deviation of a quaternion's norm from 1 (as in scene files).
QUAT_TOL = 1e-3
#: The orientation columns a waypoint CSV may add after ``t,x,y,z``.
CSV_ORIENTATION = (("qx", "qy", "qz", "qw"), ("roll", "pitch", "yaw"))

#: ``("constant", quat)``, ``("axis", axis, toward)`` or ``("path", quats (K, 4))``.
OrientationSpec = tuple[Any, ...]


def _numbers(value: Any, n: int, where: str, error: type[InputError], what: str) -> np.ndarray:
    if not isinstance(value, list | tuple) or len(value) != n:
        raise error(f"{where}: expected a list of {n} numbers {what}, got {value!r}")
    return np.array([as_number(v, f"{where}[{i}]", error) for i, v in enumerate(value)])


def as_quaternion(value: Any, where: str, error: type[InputError]) -> np.ndarray:
    """A unit quaternion ``[x, y, z, w]`` (norm within :data:`QUAT_TOL` of 1), normalised."""
    q = _numbers(value, 4, where, error, "[x, y, z, w]")
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUAT_TOL:
        raise error(
            f"{where}: norm {norm:.6g} is not 1 (allowed: a unit quaternion [x, y, z, w], "
            f"norm within {QUAT_TOL:g} of 1)"
        )
    return q / norm


def _rotation(value: Any, where: str, error: type[InputError]) -> np.ndarray:
    """``{rpy: [r, p, y]}`` or ``{quaternion: [x, y, z, w]}`` as a unit quaternion."""
    item = as_mapping(value, where, error)
    check_keys(item, where, error, (), ("rpy", "quaternion"))
    if ("rpy" in item) == ("quaternion" in item):
        raise error(f"{where}: give rpy or quaternion (allowed: exactly one of them)")
    if "quaternion" in item:
        return as_quaternion(item["quaternion"], f"{where}.quaternion", error)
    rpy = _numbers(item["rpy"], 3, f"{where}.rpy", error, "[roll, pitch, yaw]")
    return rpy_quaternion(rpy)


def rpy_quaternion(rpy: np.ndarray) -> np.ndarray:
    """Quaternion ``[x, y, z, w]`` of URDF roll-pitch-yaw, shape (..., 4).

    URDF's fixed-axis convention ``Rz(yaw) Ry(pitch) Rx(roll)``: scipy's extrinsic ``"xyz"``.
    """
    from scipy.spatial.transform import Rotation  # here: a position-only start needs no scipy

    return Rotation.from_euler("xyz", np.asarray(rpy, float)).as_quat()


def orientation_spec(value: Any, where: str, error: type[InputError]) -> OrientationSpec:
    """Parse a trajectory file's ``orientation`` mapping (constant or axis form).

    Raises:
        InputError: (``error``) one line naming ``where`` and the field.
    """
    item = as_mapping(value, where, error)
    if "axis" in item or "toward" in item:
        check_keys(item, where, error, ("axis", "toward"))
        vectors = []
        for key in ("axis", "toward"):
            v = _numbers(item[key], 3, f"{where}.{key}", error, "[x, y, z]")
            if not np.linalg.norm(v) > 1e-9:
                raise error(f"{where}.{key}: zero-length axis (allowed: a nonzero vector)")
            vectors.append(v)
        return ("axis", *vectors)
    return ("constant", _rotation(item, where, error))


def waypoint_orientations(
    value: Any, n_points: int, where: str, error: type[InputError]
) -> np.ndarray:
    """Parse inline ``orientations``: one ``{rpy}`` / ``{quaternion}`` per point, shape (K, 4).

    Raises:
        InputError: Not a list, a count other than the points', or an entry missing or bad.
    """
    if not isinstance(value, list | tuple):
        raise error(
            f"{where}: expected a list of {{rpy}} or {{quaternion}} mappings, one per point"
        )
    missing = [i for i, v in enumerate(value) if v is None]
    if missing or len(value) != n_points:
        at = f"{where}[{missing[0]}]" if missing else where
        raise error(
            f"{at}: orientation on only some waypoints ({len(value) - len(missing)} of "
            f"{n_points}; allowed: one per point, or none)"
        )
    return np.array([_rotation(v, f"{where}[{i}]", error) for i, v in enumerate(value)])


def build_orientation(
    spec: OrientationSpec | None, times: np.ndarray | None, interpolation: str, duration: float
) -> OrientationPath | None:
    """The :class:`OrientationPath` of a parsed spec (None: a position-only trajectory).

    Args:
        spec: From :func:`orientation_spec`, or ``("path", quats)`` for waypoints.
        times: The waypoint times [s], shape (K,) (``path`` only).
        interpolation: The positions' interpolation (``path`` only).
        duration: The trajectory's duration [s].
    """
    if spec is None:
        return None
    if spec[0] == "constant":
        return constant_path(spec[1], duration)
    if spec[0] == "axis":
        return axis_path(spec[1], spec[2], duration)
    assert times is not None
    return waypoint_path(times, spec[1], interpolation, duration)
