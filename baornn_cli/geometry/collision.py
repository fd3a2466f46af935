"""Exact link–obstacle and link–link distances between convex hulls (python-fcl stays in here).

Every link is the convex hull of its collision points (link frame); every
obstacle part is the convex hull of its core points grown by a radius (see
:mod:`baornn_cli.inputs.scene`); a link's distance to an obstacle is the minimum over its
parts. Moving obstacles are placed by :meth:`CollisionWorld.set_pose`.
Only fcl ``Convex``–``Convex`` queries are used — fcl
gets ``Convex`` against its primitives wrong (a unit cube as ``Convex`` 3 m from
a unit ``Box``: 2.449 instead of 2.0), so spheres and capsules are a 1- or
2-vertex ``Convex`` plus a radius, boxes their 8 corners
(:mod:`baornn_cli.geometry.collision_shapes`).

fcl's GJK also stops early on ties (parallel faces, aligned edges: e.g. a point
2 m from a unit cube's face centre gives 1.658 instead of 1.5). So every fcl
answer is *certified* (:mod:`baornn_cli.geometry.collision_certify`): its witness points
give an upper bound, the slab between the two support planes normal to their difference a
lower bound; the answer is accepted when the bounds agree to :data:`EXACT_TOL`, and
otherwise recomputed by a slow but robust GJK in numpy. Distances are therefore exact to
that tolerance whenever they are positive. Minima skip links and pairs whose
bounding-capsule lower bound cannot win (:mod:`baornn_cli.geometry.collision_bounds`).

**Penetration convention**: a distance ``<= 0`` means contact. Its negative
value is minus the penetration depth as estimated by fcl's EPA (approximate,
not certified); touching gives ``0``; where EPA gives no depth, ``0`` (minus the
radius for spheres and capsules). Never positive for intersecting hulls.
"""

from __future__ import annotations

from collections.abc import Sequence

import fcl
import numpy as np

from baornn_cli.geometry.collision_bounds import (
    BOUND_EPS,
    obstacle_lower_bounds,
    pair_lower_bounds,
)
from baornn_cli.geometry.collision_certify import certify_pair, certify_parts
from baornn_cli.geometry.collision_shapes import LinkShapes, ObstacleParts
from baornn_cli.geometry.convex import EXACT_TOL
from baornn_cli.inputs.scene import Scene

__all__ = ["BOUND_EPS", "EXACT_TOL", "CollisionWorld"]


class CollisionWorld:
    """Convex hulls of robot links and obstacles, and the exact distances between them.

    Attributes:
        n_links: Number of links L.
        link_hulls: Hull vertices of each link, link frame [m], each (V, 3).
        obstacle_hulls: Hull vertices of each obstacle part, world frame at the current
            poses [m], each (V, 3) (for spheres and capsules: of their display mesh).
        part_obstacle: Obstacle index of each part, shape (J,).
    """

    def __init__(self, link_points: Sequence[np.ndarray], scene: Scene) -> None:
        """Build the hulls.

        Args:
            link_points: Collision points of each link in its own frame [m], each (V, 3).
            scene: The obstacles.

        Raises:
            ValueError: If a link's points span no volume.
        """
        self._links = LinkShapes(link_points)
        self.n_links = len(self._links.hulls)
        self.link_hulls = self._links.vertices
        # One entry per obstacle part (obstacle-major), world frame at t = 0 (see set_pose).
        self._parts = ObstacleParts(scene)
        self.obstacle_hulls = self._parts.shown  # the same list, kept current by set_pose
        self.part_obstacle = self._parts.part_obstacle
        self._req = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)

    def set_pose(self, obstacle: int, pose: np.ndarray) -> None:
        """Move obstacle ``obstacle`` (scene index) to world pose ``pose``, shape (4, 4).

        Every part, its bounds and its fcl object follow; poses are absolute (not incremental).
        """
        self._parts.set_pose(obstacle, pose)

    # ---------------------------------------------------------------- bounds
    def lower_bounds(self, T_links_batch: np.ndarray) -> np.ndarray:
        """Cheap lower bounds of every link's distance, for many configurations at once.

        See :func:`~baornn_cli.geometry.collision_bounds.obstacle_lower_bounds`: valid lower
        bounds where positive; a value ``<= 0`` means contact cannot be excluded.

        Args:
            T_links_batch: Link poses in the world, shape (N, L, 4, 4) or (L, 4, 4).

        Returns:
            Lower bounds [m], shape (N, L) (or (L,)); +inf for an empty scene.
        """
        return obstacle_lower_bounds(self._links, self._parts, T_links_batch)

    # ----------------------------------------------------------------- exact
    def _exact(
        self, T_links: np.ndarray, links: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact distance of each link in ``links`` to its nearest obstacle, with witnesses.

        Args:
            T_links: World poses of the links, shape (L, 4, 4).
            links: Link indices, shape (k,).

        Returns:
            ``(d (k,), p_link (k, 3), p_obstacle (k, 3))`` [m], world frame.
        """
        d, pa, pb = self._part_table(T_links[links, :3, :3], T_links[links, :3, 3], links)
        if d.shape[1] == 1:
            return d[:, 0], pa[:, 0], pb[:, 0]
        j = np.argmin(d, axis=1)
        k = np.arange(len(j))
        return d[k, j], pa[k, j], pb[k, j]

    def _part_table(
        self, R: np.ndarray, t: np.ndarray, links: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact distance of link ``links[i]`` at pose ``(R[i], t[i])`` to every obstacle part.

        Returns:
            ``(d (k, J), p_link (k, J, 3), p_obstacle (k, J, 3))`` [m], world frame.
        """
        objs = [self._links.objs[li] for li in links]
        req, distance, result = self._req, fcl.distance, fcl.DistanceResult
        ds, pas, pbs = [], [], []
        for j, oobj in enumerate(self._parts.objs):
            dl: list[float] = []
            wl: list[np.ndarray] = []
            for obj, Ri, ti in zip(objs, R, t, strict=True):
                obj.setRotation(Ri)
                obj.setTranslation(ti)
                res = result()  # a reused result keeps the old minimum
                dl.append(distance(obj, oobj, req, res))
                wl.extend(res.nearest_points)
            w = np.array(wl).reshape(-1, 2, 3)
            d, pa, pb = certify_parts(self._links, self._parts, j, links, R, t, dl, w)
            r = self._parts.radius[j]
            if r > 0:  # move the obstacle witness from the core to the surface:
                gap = pa - pb  # towards the link, or away from it in contact
                norm = np.linalg.norm(gap, axis=1, keepdims=True)
                side = np.where(d[:, None] > 0, 1.0, -1.0)
                pb = pb + side * gap * (r / np.where(norm > 0, norm, 1.0))
                d = d - r
            ds.append(d)
            pas.append(pa)
            pbs.append(pb)
        return np.stack(ds, axis=1), np.stack(pas, axis=1), np.stack(pbs, axis=1)

    def part_distances(self, T_links: np.ndarray) -> np.ndarray:
        """Exact distance of every link to every obstacle part [m], shape (L, J).

        Args:
            T_links: World poses of the links, shape (L, 4, 4).
        """
        if not self._parts.objs or not self.n_links:
            return np.full((self.n_links, len(self._parts.objs)), np.inf)
        T = np.asarray(T_links, float)
        return self._part_table(T[:, :3, :3], T[:, :3, 3], np.arange(self.n_links))[0]

    # ------------------------------------------------------------------ self
    def self_distances(self, T_links: np.ndarray, pairs: Sequence[tuple[int, int]]) -> np.ndarray:
        """Exact distance between the link hulls of each pair ``(a, b)`` [m], shape (P,).

        fcl's answer is certified as for obstacles (a separating slab of the same width),
        else recomputed by the numpy GJK; ``<= 0`` in contact (fcl's EPA depth, or 0).

        Args:
            T_links: World poses of the links, shape (L, 4, 4).
            pairs: Link index pairs.
        """
        T = np.asarray(T_links, float)
        out = np.empty(len(pairs))
        for n, (a, b) in enumerate(pairs):
            oa, ob = self._links.objs[a], self._links.objs[b]
            for obj, li in ((oa, a), (ob, b)):
                obj.setRotation(T[li, :3, :3])
                obj.setTranslation(T[li, :3, 3])
            res = fcl.DistanceResult()
            d = fcl.distance(oa, ob, self._req, res)
            wa = self.link_hulls[a] @ T[a, :3, :3].T + T[a, :3, 3]
            wb = self.link_hulls[b] @ T[b, :3, :3].T + T[b, :3, 3]
            out[n] = certify_pair(d, res.nearest_points, wa, wb)
        return out

    def self_min_distance(self, T_links: np.ndarray, pairs: Sequence[tuple[int, int]]) -> float:
        """Exact minimum of :meth:`self_distances`, skipping pairs whose bound cannot win.

        Returns:
            The minimum [m]; +inf without pairs.
        """
        if not len(pairs):
            return float("inf")
        lb = pair_lower_bounds(self._links, T_links, pairs)
        order = np.argsort(lb).tolist()
        best = float("inf")
        for k in order:
            if lb[k] - (EXACT_TOL + BOUND_EPS) > best and lb[k] > 0:
                break
            best = min(best, float(self.self_distances(T_links, [pairs[k]])[0]))
        return best

    def link_distances(self, T_links: np.ndarray) -> np.ndarray:
        """Exact distance of every link to its nearest obstacle.

        Args:
            T_links: World poses of the links, shape (L, 4, 4).

        Returns:
            Distances [m], shape (L,); ``<= 0`` in contact (see module doc); +inf if no obstacles.
        """
        if not self._parts.objs or not self.n_links:
            return np.full(self.n_links, np.inf)
        return self._exact(np.asarray(T_links, float), np.arange(self.n_links))[0]

    def min_distance(self, T_links: np.ndarray) -> tuple[float, int]:
        """Exact minimum link–obstacle distance and its link, skipping links that cannot win.

        Links are bounded first (:meth:`lower_bounds`); only links whose bound is
        below the best exact distance so far (or ``<= 0``) are queried exactly.

        Args:
            T_links: World poses of the links, shape (L, 4, 4).

        Returns:
            ``(d, link)``: distance [m] and link index; ``(inf, -1)`` if no obstacles or links.
        """
        if not self._parts.objs or not self.n_links:
            return float("inf"), -1
        T = np.asarray(T_links, float)
        lb = self.lower_bounds(T)
        first = int(np.argmin(lb))
        d0 = float(self._exact(T, np.array([first]))[0][0])
        # A computed distance is within EXACT_TOL of the true one, so a link is skipped
        # only if its bound minus that tolerance (and rounding) still exceeds d0: the
        # result is then exactly min(link_distances(T)), bit for bit.
        rest = np.flatnonzero((lb - (EXACT_TOL + BOUND_EPS) <= d0) | (lb <= 0))
        rest = rest[rest != first]
        if not len(rest):
            return d0, first
        d = self._exact(T, rest)[0]
        k = int(np.argmin(d))
        return (float(d[k]), int(rest[k])) if d[k] < d0 else (d0, first)

    def closest_points(
        self, T_links: np.ndarray, link: int
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """Witness points between one link and its nearest obstacle, world frame.

        Args:
            T_links: World poses of the links, shape (L, 4, 4).
            link: Link index.

        Returns:
            ``(p_link (3,), p_obstacle (3,), d)`` [m]; ``|p_link - p_obstacle| = d`` when
            separated. NaN points and +inf if there are no obstacles.
        """
        if not 0 <= link < self.n_links:
            raise IndexError(f"link index {link} out of range (0..{self.n_links - 1})")
        if not self._parts.objs:
            return np.full(3, np.nan), np.full(3, np.nan), float("inf")
        d, pa, pb = self._exact(np.asarray(T_links, float), np.array([link]))
        return pa[0], pb[0], float(d[0])
