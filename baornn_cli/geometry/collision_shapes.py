"""The convex shapes of the certified fcl world: link hulls and obstacle parts as fcl objects.

:class:`LinkShapes` holds each link's hull (link frame), its fcl ``Convex``, its bounding
capsule and its vertices padded for batched supports; :class:`ObstacleParts` each obstacle
part's core (world frame), hull, radius, fcl ``Convex`` and display hull, moved by
:meth:`ObstacleParts.set_pose`. Spheres and capsules are a 1- or 2-vertex ``Convex`` plus a
radius, every other part its hull (see :mod:`baornn_cli.geometry.collision` for why only
``Convex``–``Convex`` queries are used).
"""

from __future__ import annotations

from collections.abc import Sequence

import fcl
import numpy as np

from baornn_cli.geometry.convex import Hull, bounding_capsule, convex_hull
from baornn_cli.inputs.scene import Scene


def fcl_convex(vertices: np.ndarray, faces: np.ndarray | None) -> fcl.CollisionObject:
    """An fcl ``Convex`` object of ``vertices`` (V, 3) and triangles ``faces`` (or none)."""
    if faces is None or len(faces) == 0:
        shape = fcl.Convex(np.ascontiguousarray(vertices, float), 0, np.zeros(0, np.int32))
    else:
        flat = np.hstack([np.full((len(faces), 1), 3), faces]).astype(np.int32).ravel()
        shape = fcl.Convex(np.ascontiguousarray(vertices, float), len(faces), flat)
    return fcl.CollisionObject(shape)


class LinkShapes:
    """Convex hulls of the robot links, link frame, and what the queries need of them.

    Attributes:
        hulls: Each link's hull.
        vertices: Each link's hull vertices [m], each (V, 3).
        objs: Each link's fcl object (posed by every query).
        cap: Each link's bounding-capsule segment [m], shape (L, 2, 3).
        cap_r: Each link's bounding-capsule radius [m], shape (L,).
        padded: Hull vertices padded to a common count (repeating vertex 0) for batched
            maxima [m], shape (L, V_max, 3).
    """

    def __init__(self, link_points: Sequence[np.ndarray]) -> None:
        """Build the hulls.

        Raises:
            ValueError: If a link's points span no volume.
        """
        hulls = []
        for i, pts in enumerate(link_points):
            try:
                hulls.append(convex_hull(pts))
            except ValueError as exc:
                raise ValueError(f"collision link {i}: {exc}") from exc
        self.hulls = hulls
        self.vertices = [h.vertices for h in hulls]
        self.objs = [fcl_convex(h.vertices, h.faces) for h in hulls]
        caps = [bounding_capsule(h.vertices) for h in hulls]
        self.cap = np.array([[p, q] for p, q, _ in caps]).reshape(-1, 2, 3)  # (L, 2, 3)
        self.cap_r = np.array([r for _, _, r in caps])
        vmax = max((len(v) for v in self.vertices), default=1)
        self.padded = np.array(
            [np.vstack([v, np.repeat(v[:1], vmax - len(v), axis=0)]) for v in self.vertices]
        ).reshape(-1, vmax, 3)


class ObstacleParts:
    """The obstacle parts of a scene, one entry per part (obstacle-major), at the current poses.

    Attributes:
        core: Core points of each part, world frame [m], each (V, 3): the hull vertices of a
            polytope, the 1 or 2 core points of a sphere or capsule.
        core_t: ``core`` transposed and contiguous, each (3, V), for batched supports.
        hull: Each part's hull, world frame (``None`` for spheres and capsules).
        radius: Each part's radius [m] (0 for polytopes).
        objs: Each part's fcl object (its core).
        shown: Hull vertices of each part as drawn, world frame [m], each (V, 3) (for
            spheres and capsules: of their display mesh).
        part_obstacle: Obstacle index of each part, shape (J,).
    """

    def __init__(self, scene: Scene) -> None:
        """Place every part at its obstacle's pose at t = 0 (see :meth:`set_pose`)."""
        self.core: list[np.ndarray] = []
        self.hull: list[Hull | None] = []
        self.radius: list[float] = []
        self.core_t: list[np.ndarray] = []  # (3, V) for batched supports
        self.objs = []
        self.shown: list[np.ndarray] = []
        part_obstacle: list[int] = []
        self._pose0: list[np.ndarray] = []  # inverse world pose of each obstacle at t = 0
        for i, o in enumerate(scene.obstacles):
            R0, t0 = o.pose[:3, :3], o.pose[:3, 3]
            inv = np.eye(4)  # the inverse of the rigid pose at t = 0
            inv[:3, :3], inv[:3, 3] = R0.T, -R0.T @ t0
            self._pose0.append(inv)
            for part in o.parts:
                world = np.asarray(part, float) @ R0.T + t0
                if o.radius > 0:
                    hull = None
                    core = world
                    self.objs.append(fcl_convex(core, None))
                    try:
                        self.shown.append(convex_hull(o.vertices).vertices)
                    except ValueError:  # no display mesh: show the core
                        self.shown.append(core)
                else:
                    hull = convex_hull(world)
                    core = hull.vertices
                    self.objs.append(fcl_convex(core, hull.faces))
                    self.shown.append(core)
                self.core.append(core)
                self.core_t.append(np.ascontiguousarray(core.T))
                self.hull.append(hull)
                self.radius.append(float(o.radius))
                part_obstacle.append(i)
        self.part_obstacle = np.array(part_obstacle, dtype=np.intp)
        self._parts_of = [
            [j for j, i in enumerate(part_obstacle) if i == k] for k in range(len(scene.obstacles))
        ]
        self._core0 = list(self.core)
        self._hull0 = list(self.hull)
        self._shown0 = list(self.shown)

    def set_pose(self, obstacle: int, pose: np.ndarray) -> None:
        """Move obstacle ``obstacle`` (scene index) to world pose ``pose``, shape (4, 4).

        Every part, its hull and its fcl object follow, in place (the lists keep their
        identity); poses are absolute (not incremental).
        """
        D = np.asarray(pose, float) @ self._pose0[obstacle]
        R, t = D[:3, :3], D[:3, 3]
        for j in self._parts_of[obstacle]:
            core = self._core0[j] @ R.T + t
            self.core[j] = core
            self.core_t[j] = np.ascontiguousarray(core.T)
            self.shown[j] = self._shown0[j] @ R.T + t
            h0 = self._hull0[j]
            if h0 is not None:
                n = h0.normals @ R.T
                self.hull[j] = Hull(core, h0.faces, n, h0.offsets + n @ t)
            self.objs[j].setRotation(R)
            self.objs[j].setTranslation(t)
