"""Obstacles from a scene YAML file: meshes or primitives, posed and scaled.

A scene file is a YAML list of obstacles, or a mapping with the key
``obstacles:`` holding that list. Each obstacle has::

    name: rock                   # optional, default obstacle_N (N = index)
    mesh: obstacle.stl           # STL/OBJ, relative to the scene file, or one primitive:
    # box: {size: [x, y, z]}  sphere: {radius: r}  cylinder: {radius: r, length: l}
    # capsule: {radius: r, length: l}     (length = of the straight part, along z)
    position: [x, y, z]          # [m], default [0, 0, 0]
    rpy: [roll, pitch, yaw]      # [rad], fixed axes XYZ as in URDF: R = Rz(y) Ry(p) Rx(r)
    quaternion: [x, y, z, w]     # alternative to rpy (not both); must have unit norm
    scale: 1.0                   # scalar or [sx, sy, sz], applied in the obstacle frame
    convex_decomposition: false  # true is rejected: split the mesh into convex files

World point = R (scale * v) + position. The collision geometry of an obstacle is
the convex hull of its vertices (a non-convex mesh is replaced by its hull, the
paper's choice) or an exact primitive. The coal engine (the default) uses the
primitives exactly (``Obstacle.dims``). The fcl engine uses ``core`` grown by
``radius``: spheres and capsules are exactly a point or a segment plus a radius; a
box is its 8 corners; a cylinder is the prism of a regular 32-gon *circumscribing*
its circle (conservative: distances are at most ``radius * (1/cos(pi/32) - 1)``
≈ 0.5 % of the radius too small).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.cache import cached
from baornn_cli.errors import SceneError, where
from baornn_cli.geometry.convex import convex_hull
from baornn_cli.inputs.resources import default_scene
from baornn_cli.inputs.userfiles import read_yaml

CYLINDER_SIDES = 32
_KEYS = (
    "name",
    "mesh",
    "box",
    "sphere",
    "cylinder",
    "capsule",
    "position",
    "rpy",
    "quaternion",
    "scale",
    "convex_decomposition",
)
_SHAPES = {
    "mesh": (),
    "box": ("size",),
    "sphere": ("radius",),
    "cylinder": ("radius", "length"),
    "capsule": ("radius", "length"),
}


@dataclass(frozen=True, slots=True)
class Obstacle:
    """One static obstacle in the world frame.

    Attributes:
        name: Obstacle name (unique within the scene).
        kind: "mesh", "box", "sphere", "cylinder" or "capsule".
        pose: World pose of the obstacle frame, shape (4, 4).
        vertices: Display mesh vertices, world frame [m], shape (V, 3).
        faces: Display mesh triangles, shape (F, 3).
        core: Collision core points, world frame [m], shape (C, 3): the collision
            geometry is conv(core) grown by ``radius`` (C = 1 sphere, 2 capsule).
        radius: Growth radius of the core [m] (0 for polytopes).
        source: The mesh file for kind "mesh", else None.
        dims: Exact primitive dimensions, scaled [m]: box ``(x, y, z)`` (full sizes),
            sphere ``(r,)``, cylinder and capsule ``(r, length)``; ``()`` for meshes.
    """

    name: str
    kind: str
    pose: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    core: np.ndarray
    radius: float
    source: Path | None = None
    dims: tuple[float, ...] = ()


@dataclass(frozen=True, slots=True)
class Scene:
    """The static obstacles of a run (possibly none).

    Attributes:
        obstacles: The obstacles, file order.
        path: The scene file they came from (None if built in code).
    """

    obstacles: tuple[Obstacle, ...]
    path: Path | None = None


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


def load_scene(path: Path | None = None) -> Scene:
    """Load and validate a scene file.

    Args:
        path: Scene YAML; None loads the shipped default scene.

    The loaded scene is kept in the load cache (:mod:`baornn_cli.cache`), validated by the
    scene's and meshes' sizes and modification times.

    Raises:
        SceneError: One line naming the file and field of the first problem.
    """
    path = default_scene() if path is None else Path(path)
    if not path.is_file():
        raise SceneError(f"{path.resolve()}: scene file not found")

    def build() -> tuple[Scene, list[Path]]:
        scene = _read_scene(path)
        return scene, [path, *(o.source for o in scene.obstacles if o.source is not None)]

    return dataclasses.replace(cached("scene", (str(path.resolve()),), build), path=path)


def _read_scene(path: Path) -> Scene:
    """Parse and validate a scene file (see :func:`load_scene`)."""
    data = read_yaml(path, SceneError)  # the same reader (and 1e-3 floats) as run files
    if isinstance(data, dict):
        extra = sorted(set(data) - {"obstacles"})
        if extra:
            raise SceneError(f"{where(path, str(extra[0]))}: unknown key (allowed: obstacles)")
        data = data.get("obstacles")
    if data is None:
        data = []
    if not isinstance(data, list):
        raise SceneError(f"{where(path, 'obstacles')}: expected a list of obstacles")
    obstacles = tuple(_obstacle(path, i, item) for i, item in enumerate(data))
    names = [o.name for o in obstacles]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise SceneError(f"{where(path, f'obstacles[{i}].name')}: duplicate name '{n}'")
    return Scene(obstacles, path)


def _vector(src: Path, field: str, value: Any, n: int) -> np.ndarray:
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


def _positive(src: Path, field: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SceneError(f"{where(src, field)}: expected a number, got {value!r}")
    if not math.isfinite(value) or value <= 0:
        raise SceneError(f"{where(src, field)}: must be finite and > 0, got {value!r}")
    return float(value)


def _obstacle(src: Path, i: int, item: Any) -> Obstacle:
    at = f"obstacles[{i}]"
    if not isinstance(item, dict):
        raise SceneError(f"{where(src, at)}: expected a mapping with a shape and a pose")
    for key in item:
        if key not in _KEYS:
            raise SceneError(
                f"{where(src, f'{at}.{key}')}: unknown key (allowed: {', '.join(_KEYS)})"
            )
    shapes = [k for k in _SHAPES if k in item]
    if len(shapes) != 1:
        raise SceneError(
            f"{where(src, at)}: needs exactly one of {', '.join(_SHAPES)}, got {shapes or 'none'}"
        )
    kind = shapes[0]
    name = item.get("name", f"obstacle_{i}")
    if not isinstance(name, str) or not name:
        raise SceneError(f"{where(src, f'{at}.name')}: expected a non-empty string")
    if item.get("convex_decomposition", False) not in (False, True):
        raise SceneError(f"{where(src, f'{at}.convex_decomposition')}: expected true or false")
    if item.get("convex_decomposition", False):
        raise SceneError(
            f"{where(src, f'{at}.convex_decomposition')}: not supported (allowed: "
            "false; non-convex meshes use their convex hull — split the mesh into "
            "convex files for a tighter fit)"
        )
    position = _vector(src, f"{at}.position", item.get("position", [0, 0, 0]), 3)
    if "rpy" in item and "quaternion" in item:
        raise SceneError(f"{where(src, at)}: give rpy or quaternion, not both")
    if "quaternion" in item:
        q = _vector(src, f"{at}.quaternion", item["quaternion"], 4)
        norm = float(np.linalg.norm(q))
        if abs(norm - 1) > 1e-3:
            raise SceneError(
                f"{where(src, f'{at}.quaternion')}: norm {norm:.6g} is not 1 (order x, y, z, w)"
            )
        rot = quaternion_matrix(q / norm)
    else:
        rot = rpy_matrix(_vector(src, f"{at}.rpy", item.get("rpy", [0, 0, 0]), 3))
    raw_scale = item.get("scale", 1.0)
    if isinstance(raw_scale, list):
        scale = _vector(src, f"{at}.scale", raw_scale, 3)
        if (scale <= 0).any():
            raise SceneError(f"{where(src, f'{at}.scale')}: must be > 0, got {raw_scale!r}")
    else:
        scale = np.full(3, _positive(src, f"{at}.scale", raw_scale))
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rot, position
    shape = _shape(src, f"{at}.{kind}", kind, item[kind], scale)
    verts, faces, core, radius, mesh_path, dims = shape
    if kind == "mesh":
        try:
            convex_hull(core * scale)
        except ValueError as exc:
            raise SceneError(
                f"{where(src, f'{at}.mesh')}: mesh {mesh_path} has no volume ({exc})"
            ) from exc
    to_world = rot @ np.diag(scale) if kind == "mesh" else rot
    return Obstacle(
        name,
        kind,
        pose,
        verts @ to_world.T + position,
        faces,
        core @ to_world.T + position,
        radius,
        mesh_path,
        dims,
    )


def _shape(
    src: Path, at: str, kind: str, spec: Any, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, Path | None, tuple[float, ...]]:
    """Return display (vertices, faces), core, radius, mesh file and exact dimensions.

    Everything in the (scaled) obstacle frame.
    """
    import trimesh  # deferred: a cached scene needs no mesh library

    if kind == "mesh":
        return (*_mesh(src, at, spec), ())
    if not isinstance(spec, dict):
        raise SceneError(f"{where(src, at)}: expected a mapping with {', '.join(_SHAPES[kind])}")
    for key in spec:
        if key not in _SHAPES[kind]:
            raise SceneError(
                f"{where(src, f'{at}.{key}')}: unknown key (allowed: {', '.join(_SHAPES[kind])})"
            )
    for key in _SHAPES[kind]:
        if key not in spec:
            raise SceneError(f"{where(src, f'{at}.{key}')}: missing")
    if kind == "box":
        size = _vector(src, f"{at}.size", spec["size"], 3)
        if (size <= 0).any():
            raise SceneError(f"{where(src, f'{at}.size')}: must be > 0, got {spec['size']!r}")
        box = trimesh.creation.box(extents=size * scale)
        dims = tuple(float(v) for v in size * scale)
        return box.vertices, box.faces, box.vertices.copy(), 0.0, None, dims
    radius = _positive(src, f"{at}.radius", spec["radius"])
    if kind == "sphere":
        if np.ptp(scale) > 0:
            raise SceneError(
                f"{where(src, at)}: a sphere needs a uniform scale, got {scale.tolist()}"
            )
        r = radius * scale[0]
        ball = trimesh.creation.icosphere(subdivisions=3, radius=r)
        return ball.vertices, ball.faces, np.zeros((1, 3)), r, None, (float(r),)
    if scale[0] != scale[1]:
        raise SceneError(f"{where(src, at)}: a {kind} needs scale x == y, got {scale.tolist()}")
    r, length = radius * scale[0], _positive(src, f"{at}.length", spec["length"]) * scale[2]
    if kind == "capsule":
        cap = trimesh.creation.capsule(height=length, radius=r, count=[32, 32])
        core = np.array([[0.0, 0.0, -length / 2], [0.0, 0.0, length / 2]])
        return cap.vertices, cap.faces, core, r, None, (float(r), float(length))
    cyl = trimesh.creation.cylinder(radius=r, height=length, sections=64)
    t = (np.arange(CYLINDER_SIDES) + 0.5) * 2 * np.pi / CYLINDER_SIDES
    ring = np.c_[np.cos(t), np.sin(t)] * (r / math.cos(math.pi / CYLINDER_SIDES))
    core = np.vstack(
        [np.c_[ring, np.full(len(t), -length / 2)], np.c_[ring, np.full(len(t), length / 2)]]
    )
    return cyl.vertices, cyl.faces, core, 0.0, None, (float(r), float(length))


def _mesh(
    src: Path, at: str, spec: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, Path | None]:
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
