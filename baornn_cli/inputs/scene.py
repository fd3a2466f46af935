"""Obstacles from a scene YAML file: meshes, point clouds or primitives, posed, scaled, moving.

A scene file is a YAML list of obstacles, or a mapping with the key
``obstacles:`` holding that list. Each obstacle has::

    name: rock                   # optional, default obstacle_N (N = index)
    mesh: obstacle.stl           # STL/OBJ, relative to the scene file, or one of:
    # points: scan.ply           (a point cloud: .ply, .xyz, .csv or .npy (N, 3); its hull)
    # box: {size: [x, y, z]}  sphere: {radius: r}  cylinder: {radius: r, length: l}
    # capsule: {radius: r, length: l}     (length = of the straight part, along z)
    position: [x, y, z]          # [m], default [0, 0, 0]
    rpy: [roll, pitch, yaw]      # [rad], fixed axes XYZ as in URDF: R = Rz(y) Ry(p) Rx(r)
    quaternion: [x, y, z, w]     # alternative to rpy (not both); must have unit norm
    scale: 1.0                   # scalar or [sx, sy, sz], applied in the obstacle frame
    decompose: false             # meshes only: true or {threshold: 0.05, max_hulls: -1}
    motion: ...                  # instead of position: the origin over time (any trajectory
                                 # form, see baornn_cli.inputs.motion)
    spin: [wx, wy, wz]           # [rad/s] about the origin, world axes; default none

World point at time t = R(t) (scale * v) + p(t) (:meth:`Obstacle.pose_at`); without ``motion``
and ``spin``, R and p are constant. The collision geometry of an obstacle is a list of convex
parts (:attr:`Obstacle.parts`): one, the convex hull of its vertices (a non-convex mesh is
replaced by its hull, the paper's choice; a point cloud by the hull of its points), or with
``decompose`` the CoACD parts of a mesh (:mod:`baornn_cli.geometry.decompose`), or an exact
primitive. The coal engine (the default) uses the primitives exactly (``Obstacle.dims``). The
fcl engine uses ``core`` grown by ``radius``: spheres and capsules are exactly a point or a
segment plus a radius; a box is its 8 corners; a cylinder is the prism of a regular 32-gon
*circumscribing* its circle (conservative: distances are at most
``radius * (1/cos(pi/32) - 1)`` ≈ 0.5 % of the radius too small).
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.cache import cached
from baornn_cli.errors import SceneError, where
from baornn_cli.geometry.convex import convex_hull
from baornn_cli.inputs.motion import Motion, parse_motion
from baornn_cli.inputs.pointcloud import read_points
from baornn_cli.inputs.resources import default_scene
from baornn_cli.inputs.shapes import (
    CYLINDER_SIDES,
    SHAPES,
    decompose_params,
    positive,
    quaternion_matrix,
    rpy_matrix,
    shape,
    vector,
)
from baornn_cli.inputs.userfiles import read_yaml

__all__ = [
    "CYLINDER_SIDES",
    "Obstacle",
    "Scene",
    "load_scene",
    "quaternion_matrix",
    "rpy_matrix",
]

_KEYS = (
    "name",
    *SHAPES,
    "position",
    "rpy",
    "quaternion",
    "scale",
    "decompose",
    "motion",
    "spin",
)


@dataclass(frozen=True, slots=True)
class Obstacle:
    """One obstacle; every world-frame array is at t = 0.

    Attributes:
        name: Obstacle name (unique within the scene).
        kind: "mesh", "points", "box", "sphere", "cylinder" or "capsule".
        pose: World pose of the obstacle frame at t = 0, shape (4, 4).
        vertices: Display mesh vertices, world frame at t = 0 [m], shape (V, 3).
        faces: Display mesh triangles, shape (F, 3).
        core: Collision core points, world frame at t = 0 [m], shape (C, 3): the collision
            geometry (of a single-part obstacle) is conv(core) grown by ``radius``
            (C = 1 sphere, 2 capsule).
        radius: Growth radius of the core [m] (0 for polytopes).
        source: The mesh or point-cloud file, else None.
        dims: Exact primitive dimensions, scaled [m]: box ``(x, y, z)`` (full sizes),
            sphere ``(r,)``, cylinder and capsule ``(r, length)``; ``()`` for meshes and points.
        parts: The convex parts of the collision geometry, each the points whose hull it is,
            in the obstacle frame (scaled; world = ``pose_at(t)`` applied) [m], each (P, 3);
            each part is grown by ``radius``. One part (the core) unless decomposed. Filled
            from ``core`` when not given.
        motion: How the obstacle frame moves; None when static.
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
    parts: tuple[np.ndarray, ...] = ()
    motion: Motion | None = None

    def __post_init__(self) -> None:
        if not self.parts:
            R, t = self.pose[:3, :3], self.pose[:3, 3]
            local = (np.asarray(self.core, dtype=float) - t) @ R
            object.__setattr__(self, "parts", (local,))

    @property
    def moving(self) -> bool:
        """Whether the obstacle moves (has a ``motion`` or ``spin``)."""
        return self.motion is not None

    def pose_at(self, t: float) -> np.ndarray:
        """World pose of the obstacle frame at time ``t`` [s], shape (4, 4)."""
        return self.pose.copy() if self.motion is None else self.motion.pose(t)


@dataclass(frozen=True, slots=True)
class Scene:
    """The obstacles of a run (possibly none).

    Attributes:
        obstacles: The obstacles, file order.
        path: The scene file they came from (None if built in code).
    """

    obstacles: tuple[Obstacle, ...]
    path: Path | None = None

    @property
    def moving(self) -> bool:
        """Whether any obstacle moves."""
        return any(o.moving for o in self.obstacles)


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def load_scene(path: Path | None = None, progress: Callable[[str], None] | None = _stderr) -> Scene:
    """Load and validate a scene file.

    Args:
        path: Scene YAML; None loads the shipped default scene.
        progress: Receives a one-line message while a mesh is decomposed (a slow CoACD run,
            not a cached one); default: printed to stderr; None: silent.

    The loaded scene is kept in the load cache (:mod:`baornn_cli.cache`), validated by the
    sizes and modification times of the scene and the mesh, point-cloud and motion files it
    names; decompositions are cached separately (:mod:`baornn_cli.geometry.decompose`).

    Raises:
        SceneError: One line naming the file and field of the first problem.
    """
    path = default_scene() if path is None else Path(path)
    if not path.is_file():
        raise SceneError(f"{path.resolve()}: scene file not found")

    def build() -> tuple[Scene, list[Path]]:
        scene = _read_scene(path, progress)
        files = [path]
        for o in scene.obstacles:
            files += [o.source] if o.source is not None else []
            files += list(o.motion.files) if o.motion is not None else []
        return scene, files

    return dataclasses.replace(cached("scene", (str(path.resolve()),), build), path=path)


def _read_scene(path: Path, progress: Callable[[str], None] | None = None) -> Scene:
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
    obstacles = tuple(_obstacle(path, i, item, progress) for i, item in enumerate(data))
    names = [o.name for o in obstacles]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise SceneError(f"{where(path, f'obstacles[{i}].name')}: duplicate name '{n}'")
    return Scene(obstacles, path)


def _rotation(src: Path, at: str, item: dict[str, Any]) -> np.ndarray:
    if "rpy" in item and "quaternion" in item:
        raise SceneError(f"{where(src, at)}: give rpy or quaternion, not both")
    if "quaternion" in item:
        q = vector(src, f"{at}.quaternion", item["quaternion"], 4)
        norm = float(np.linalg.norm(q))
        if abs(norm - 1) > 1e-3:
            raise SceneError(
                f"{where(src, f'{at}.quaternion')}: norm {norm:.6g} is not 1 (order x, y, z, w)"
            )
        return quaternion_matrix(q / norm)
    return rpy_matrix(vector(src, f"{at}.rpy", item.get("rpy", [0, 0, 0]), 3))


def _obstacle(
    src: Path, i: int, item: Any, progress: Callable[[str], None] | None = None
) -> Obstacle:
    at = f"obstacles[{i}]"
    if not isinstance(item, dict):
        raise SceneError(f"{where(src, at)}: expected a mapping with a shape and a pose")
    for key in item:
        if key == "convex_decomposition":
            raise SceneError(
                f"{where(src, f'{at}.convex_decomposition')}: renamed (allowed: decompose: "
                "true or {threshold: 0.05} on a mesh)"
            )
        if key not in _KEYS:
            raise SceneError(
                f"{where(src, f'{at}.{key}')}: unknown key (allowed: {', '.join(_KEYS)})"
            )
    shapes = [k for k in SHAPES if k in item]
    if len(shapes) != 1:
        raise SceneError(
            f"{where(src, at)}: needs exactly one of {', '.join(SHAPES)}, got {shapes or 'none'}"
        )
    kind = shapes[0]
    name = item.get("name", f"obstacle_{i}")
    if not isinstance(name, str) or not name:
        raise SceneError(f"{where(src, f'{at}.name')}: expected a non-empty string")
    params = decompose_params(src, at, kind, item.get("decompose", False))
    position = vector(src, f"{at}.position", item.get("position", [0, 0, 0]), 3)
    rot = _rotation(src, at, item)
    motion = parse_motion(src, at, item, position, rot)
    if motion is not None:
        position = motion.origin(0.0)
    raw_scale = item.get("scale", 1.0)
    if isinstance(raw_scale, list):
        scale = vector(src, f"{at}.scale", raw_scale, 3)
        if (scale <= 0).any():
            raise SceneError(f"{where(src, f'{at}.scale')}: must be > 0, got {raw_scale!r}")
    else:
        scale = np.full(3, positive(src, f"{at}.scale", raw_scale))
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rot, position
    parts: tuple[np.ndarray, ...] = ()
    source: Path | None
    dims: tuple[float, ...]
    if kind == "points":
        points, source = read_points(src, f"{at}.points", item["points"])
        try:
            hull = convex_hull(points * scale)
        except ValueError as exc:
            raise SceneError(
                f"{where(src, f'{at}.points')}: point cloud {source} has no volume ({exc}; "
                "allowed: points spanning 3-D)"
            ) from exc
        verts, faces, core = hull.vertices, hull.faces, hull.vertices
        radius, dims = 0.0, ()
    else:
        verts, faces, core, radius, source, dims = shape(
            src, f"{at}.{kind}", kind, item[kind], scale
        )
    if kind == "mesh":
        try:
            convex_hull(core * scale)
        except ValueError as exc:
            raise SceneError(
                f"{where(src, f'{at}.mesh')}: mesh {source} has no volume ({exc})"
            ) from exc
        if params is not None:
            assert source is not None
            from baornn_cli.geometry.decompose import decompose_mesh

            try:
                raw = decompose_mesh(source, verts, faces, params, progress)
            except (RuntimeError, ValueError) as exc:
                raise SceneError(
                    f"{where(src, f'{at}.decompose')}: CoACD failed on {source} ({exc})"
                ) from exc
            parts = tuple(p * scale for p in raw)
    to_world = rot @ np.diag(scale) if kind == "mesh" else rot
    return Obstacle(
        name,
        kind,
        pose,
        verts @ to_world.T + position,
        faces,
        core @ to_world.T + position,
        radius,
        source,
        dims,
        parts,
        motion,
    )
