"""Obstacle shapes of a scene file: rotations, primitives and meshes (see :mod:`.scene`).

Everything here returns geometry in the (scaled) obstacle frame; :mod:`baornn_cli.inputs.scene`
places it in the world.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.errors import SceneError, where
from baornn_cli.geometry.decompose import DEFAULT_THRESHOLD, DecomposeParams

CYLINDER_SIDES = 32
SHAPES = {
    "mesh": (),
    "points": (),
    "box": ("size",),
    "sphere": ("radius",),
    "cylinder": ("radius", "length"),
    "capsule": ("radius", "length"),
}
"""Shape keys of an obstacle and the keys of each primitive's mapping."""

_DECOMPOSE_KEYS = ("threshold", "max_hulls")


def vector(src: Path, field: str, value: Any, n: int) -> np.ndarray:
    """``value`` as a finite (n,) array, or a SceneError naming ``src`` and ``field``."""
    ok = (
        isinstance(value, list)
        and len(value) == n
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    )
    if not ok:
        raise SceneError(f"{where(src, field)}: expected a list of {n} numbers, got {value!r}")
    arr = np.asarray(value, dtype=float)
    if not np.isfinite(arr).all():
        raise SceneError(f"{where(src, field)}: values must be finite, got {value!r}")
    return arr


def positive(src: Path, field: str, value: Any) -> float:
    """``value`` as a finite float > 0, or a SceneError naming ``src`` and ``field``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SceneError(f"{where(src, field)}: expected a number, got {value!r}")
    if not math.isfinite(value) or value <= 0:
        raise SceneError(f"{where(src, field)}: must be finite and > 0, got {value!r}")
    return float(value)


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """Rotation matrix of URDF fixed-axis roll-pitch-yaw: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion ``[x, y, z, w]``."""
    x, y, z, w = (float(v) for v in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _plain(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """A trimesh's vertices and faces as plain arrays.

    Its ``TrackedArray`` would make the scene cache's pickle import trimesh (~2-4 s) to
    load a scene of primitives.
    """
    return np.array(mesh.vertices, dtype=float), np.array(mesh.faces, dtype=np.int64)


def shape(
    src: Path, at: str, kind: str, spec: Any, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, Path | None, tuple[float, ...]]:
    """Return display (vertices, faces), core, radius, mesh file and exact dimensions.

    Everything in the (scaled) obstacle frame.
    """
    import trimesh  # deferred: a cached scene needs no mesh library

    if kind == "mesh":
        return (*read_mesh(src, at, spec), ())
    if not isinstance(spec, dict):
        raise SceneError(f"{where(src, at)}: expected a mapping with {', '.join(SHAPES[kind])}")
    for key in spec:
        if key not in SHAPES[kind]:
            raise SceneError(
                f"{where(src, f'{at}.{key}')}: unknown key (allowed: {', '.join(SHAPES[kind])})"
            )
    for key in SHAPES[kind]:
        if key not in spec:
            raise SceneError(f"{where(src, f'{at}.{key}')}: missing")
    if kind == "box":
        size = vector(src, f"{at}.size", spec["size"], 3)
        if (size <= 0).any():
            raise SceneError(f"{where(src, f'{at}.size')}: must be > 0, got {spec['size']!r}")
        box = trimesh.creation.box(extents=size * scale)
        dims = tuple(float(v) for v in size * scale)
        return *_plain(box), np.array(box.vertices), 0.0, None, dims
    radius = positive(src, f"{at}.radius", spec["radius"])
    if kind == "sphere":
        if np.ptp(scale) > 0:
            raise SceneError(
                f"{where(src, at)}: a sphere needs a uniform scale, got {scale.tolist()}"
            )
        r = radius * scale[0]
        ball = trimesh.creation.icosphere(subdivisions=3, radius=r)
        return *_plain(ball), np.zeros((1, 3)), r, None, (float(r),)
    if scale[0] != scale[1]:
        raise SceneError(f"{where(src, at)}: a {kind} needs scale x == y, got {scale.tolist()}")
    r, length = radius * scale[0], positive(src, f"{at}.length", spec["length"]) * scale[2]
    if kind == "capsule":
        cap = trimesh.creation.capsule(height=length, radius=r, count=[32, 32])
        core = np.array([[0.0, 0.0, -length / 2], [0.0, 0.0, length / 2]])
        return *_plain(cap), core, r, None, (float(r), float(length))
    cyl = trimesh.creation.cylinder(radius=r, height=length, sections=64)
    t = (np.arange(CYLINDER_SIDES) + 0.5) * 2 * np.pi / CYLINDER_SIDES
    ring = np.c_[np.cos(t), np.sin(t)] * (r / math.cos(math.pi / CYLINDER_SIDES))
    core = np.vstack(
        [np.c_[ring, np.full(len(t), -length / 2)], np.c_[ring, np.full(len(t), length / 2)]]
    )
    return *_plain(cyl), core, 0.0, None, (float(r), float(length))


def read_mesh(
    src: Path, at: str, spec: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, Path | None]:
    """Read an STL/OBJ mesh: (vertices, faces, core (its used vertices), 0.0, resolved file)."""
    if not isinstance(spec, str) or not spec:
        raise SceneError(f"{where(src, at)}: expected a file path (STL or OBJ)")
    mesh_path = (src.parent / spec).resolve()
    if mesh_path.suffix.lower() not in (".stl", ".obj"):
        raise SceneError(
            f"{where(src, at)}: unsupported mesh format '{mesh_path.suffix}' (allowed: .stl, .obj)"
        )
    if not mesh_path.is_file():
        raise SceneError(f"{where(src, at)}: mesh file not found: {mesh_path}")
    import trimesh

    try:
        mesh = trimesh.load(mesh_path, force="mesh")
    except Exception as exc:  # trimesh raises many kinds on bad files
        raise SceneError(
            f"{where(src, at)}: cannot read {mesh_path} "
            f"({' '.join(str(exc).split()) or type(exc).__name__})"
        ) from exc
    verts = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), dtype=float).reshape(-1, 3)
    faces = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), dtype=np.int64).reshape(-1, 3)
    if len(verts) == 0 or len(faces) == 0:
        raise SceneError(f"{where(src, at)}: mesh {mesh_path} is empty")
    if not np.isfinite(verts).all():
        raise SceneError(f"{where(src, at)}: mesh {mesh_path} has non-finite vertices")
    return verts, faces, verts[np.unique(faces)], 0.0, mesh_path


def decompose_params(src: Path, at: str, kind: str, value: Any) -> DecomposeParams | None:
    """The ``decompose`` value of an obstacle of ``kind``: parameters, or None for false/absent.

    Raises:
        SceneError: Naming ``src`` and ``<at>.decompose``: not a mesh, or a bad value.
    """
    field = where(src, f"{at}.decompose")
    if value is False or value is None:
        return None
    if kind != "mesh":
        raise SceneError(
            f"{field}: only for mesh obstacles, not {kind} (allowed: false here; "
            "primitives are exact and a point cloud is one hull)"
        )
    if value is True:
        return DecomposeParams()
    if not isinstance(value, dict):
        raise SceneError(
            f"{field}: expected true, false or a mapping {{threshold: t, max_hulls: n}}, "
            f"got {value!r}"
        )
    for key in value:
        if key not in _DECOMPOSE_KEYS:
            raise SceneError(f"{field}.{key}: unknown key (allowed: {', '.join(_DECOMPOSE_KEYS)})")
    threshold = value.get("threshold", DEFAULT_THRESHOLD)
    if (
        isinstance(threshold, bool)
        or not isinstance(threshold, int | float)
        or not 0.01 <= threshold <= 1
    ):
        raise SceneError(
            f"{field}.threshold: {threshold!r} (allowed: a number in [0.01, 1], "
            f"default {DEFAULT_THRESHOLD})"
        )
    max_hulls = value.get("max_hulls", -1)
    if (
        isinstance(max_hulls, bool)
        or not isinstance(max_hulls, int)
        or not (max_hulls == -1 or max_hulls >= 1)
    ):
        raise SceneError(
            f"{field}.max_hulls: {max_hulls!r} (allowed: an integer >= 1, or -1 for no limit)"
        )
    return DecomposeParams(float(threshold), int(max_hulls))
