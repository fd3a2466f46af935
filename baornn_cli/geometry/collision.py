"""Exact link–obstacle and link–link distances between convex hulls (python-fcl stays in here).

Every link is the convex hull of its collision points (link frame); every
obstacle part is the convex hull of its core points grown by a radius (see
:mod:`baornn_cli.inputs.scene`); a link's distance to an obstacle is the minimum over its
parts. Moving obstacles are placed by :meth:`CollisionWorld.set_pose`.
Only fcl ``Convex``–``Convex`` queries are used — fcl
gets ``Convex`` against its primitives wrong (a unit cube as ``Convex`` 3 m from
a unit ``Box``: 2.449 instead of 2.0), so spheres and capsules are a 1- or
2-vertex ``Convex`` plus a radius, boxes their 8 corners.

fcl's GJK also stops early on ties (parallel faces, aligned edges: e.g. a point
2 m from a unit cube's face centre gives 1.658 instead of 1.5). So every fcl
answer is *certified*: its witness points give an upper bound, the slab between
the two support planes normal to their difference a lower bound; the answer is
accepted when the bounds agree to :data:`EXACT_TOL`, and otherwise recomputed by
a slow but robust GJK in numpy. Distances are therefore exact to that tolerance
whenever they are positive.

**Penetration convention**: a distance ``<= 0`` means contact. Its negative
value is minus the penetration depth as estimated by fcl's EPA (approximate,
not certified); touching gives ``0``; where EPA gives no depth, ``0`` (minus the
radius for spheres and capsules). Never positive for intersecting hulls.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import fcl
import numpy as np

from baornn_cli.geometry.convex import (
    EXACT_TOL,
    Hull,
    bounding_capsule,
    convex_hull,
    gjk_distance,
    segment_segment_distance,
)
from baornn_cli.inputs.scene import Scene

#: Margin for floating-point rounding in bounds [m] (far above their ~1e-15 m error).
BOUND_EPS = 1e-9


def _fcl_convex(vertices: np.ndarray, faces: np.ndarray | None) -> fcl.CollisionObject:
    if faces is None or len(faces) == 0:
        shape = fcl.Convex(np.ascontiguousarray(vertices, float), 0, np.zeros(0, np.int32))
    else:
        flat = np.hstack([np.full((len(faces), 1), 3), faces]).astype(np.int32).ravel()
        shape = fcl.Convex(np.ascontiguousarray(vertices, float), len(faces), flat)
    return fcl.CollisionObject(shape)


def _inside(hull: Hull, x: np.ndarray, tol: float = 1e-9) -> bool:
    return bool((hull.normals @ x - hull.offsets <= tol).all())


def _segment_hits(hull: Hull, p: np.ndarray, q: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether segment p–q meets the polytope (clip against every face plane)."""
    sp, sq = hull.normals @ p - hull.offsets, hull.normals @ q - hull.offsets
    lo, hi = 0.0, 1.0
    for a, b in zip(sp, sq, strict=True):
        if a > tol and b > tol:
            return False
        if a > tol or b > tol:
            t = a / (a - b)
            lo, hi = (max(lo, t), hi) if a > tol else (lo, min(hi, t))
    return lo <= hi + 1e-12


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
        hulls = []
        for i, pts in enumerate(link_points):
            try:
                hulls.append(convex_hull(pts))
            except ValueError as exc:
                raise ValueError(f"collision link {i}: {exc}") from exc
        self._links = hulls
        self.n_links = len(hulls)
        self.link_hulls = [h.vertices for h in hulls]
        self._link_objs = [_fcl_convex(h.vertices, h.faces) for h in hulls]
        caps = [bounding_capsule(h.vertices) for h in hulls]
        self._cap = np.array([[p, q] for p, q, _ in caps]).reshape(-1, 2, 3)  # (L, 2, 3)
        self._cap_r = np.array([r for _, _, r in caps])
        # Hull vertices padded to a common count (repeating vertex 0) for batched maxima.
        vmax = max((len(v) for v in self.link_hulls), default=1)
        self._padded = np.array(
            [np.vstack([v, np.repeat(v[:1], vmax - len(v), axis=0)]) for v in self.link_hulls]
        ).reshape(-1, vmax, 3)

        # One entry per obstacle part (obstacle-major), world frame at t = 0 (see set_pose).
        self._obs_core: list[np.ndarray] = []
        self._obs_hull: list[Hull | None] = []
        self._obs_radius: list[float] = []
        self._obs_core_t: list[np.ndarray] = []  # (3, V) for batched supports
        self._obs_objs = []
        self.obstacle_hulls: list[np.ndarray] = []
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
                    self._obs_objs.append(_fcl_convex(core, None))
                    try:
                        self.obstacle_hulls.append(convex_hull(o.vertices).vertices)
                    except ValueError:  # no display mesh: show the core
                        self.obstacle_hulls.append(core)
                else:
                    hull = convex_hull(world)
                    core = hull.vertices
                    self._obs_objs.append(_fcl_convex(core, hull.faces))
                    self.obstacle_hulls.append(core)
                self._obs_core.append(core)
                self._obs_core_t.append(np.ascontiguousarray(core.T))
                self._obs_hull.append(hull)
                self._obs_radius.append(float(o.radius))
                part_obstacle.append(i)
        self.part_obstacle = np.array(part_obstacle, dtype=np.intp)
        self._parts_of = [
            [j for j, i in enumerate(part_obstacle) if i == k] for k in range(len(scene.obstacles))
        ]
        self._core0 = list(self._obs_core)
        self._hull0 = list(self._obs_hull)
        self._shown0 = list(self.obstacle_hulls)
        self._req = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)

    def set_pose(self, obstacle: int, pose: np.ndarray) -> None:
        """Move obstacle ``obstacle`` (scene index) to world pose ``pose``, shape (4, 4).

        Every part, its bounds and its fcl object follow; poses are absolute (not incremental).
        """
        D = np.asarray(pose, float) @ self._pose0[obstacle]
        R, t = D[:3, :3], D[:3, 3]
        for j in self._parts_of[obstacle]:
            core = self._core0[j] @ R.T + t
            self._obs_core[j] = core
            self._obs_core_t[j] = np.ascontiguousarray(core.T)
            self.obstacle_hulls[j] = self._shown0[j] @ R.T + t
            h0 = self._hull0[j]
            if h0 is not None:
                n = h0.normals @ R.T
                self._obs_hull[j] = Hull(core, h0.faces, n, h0.offsets + n @ t)
            self._obs_objs[j].setRotation(R)
            self._obs_objs[j].setTranslation(t)

    # ---------------------------------------------------------------- bounds
    def lower_bounds(self, T_links_batch: np.ndarray) -> np.ndarray:
        """Cheap lower bounds of every link's distance, for many configurations at once.

        Each link's bounding capsule is tested against each obstacle's face planes
        (``dist(x, P) >= a·x - b`` for every face plane) or, for spheres and
        capsules, against their core segment. Valid lower bounds where positive;
        a value ``<= 0`` means contact cannot be excluded.

        Args:
            T_links_batch: Link poses in the world, shape (N, L, 4, 4) or (L, 4, 4).

        Returns:
            Lower bounds [m], shape (N, L) (or (L,)); +inf for an empty scene.
        """
        T = np.asarray(T_links_batch, dtype=float)
        single = T.ndim == 3
        T = T[None] if single else T
        ends = self._cap @ np.swapaxes(T[..., :3, :3], -1, -2) + T[:, :, None, :3, 3]
        out = np.full(T.shape[:2], np.inf)
        for core, hull, r in zip(self._obs_core, self._obs_hull, self._obs_radius, strict=True):
            if hull is None:
                c0, c1 = core[0], core[-1]
                lb = segment_segment_distance(ends[:, :, 0], ends[:, :, 1], c0, c1) - r
            else:
                s = (ends.reshape(-1, 3) @ hull.normals.T).reshape(*ends.shape[:3], -1)
                lb = np.maximum((s - hull.offsets).min(axis=2).max(axis=2), 0.0)  # (N, L)
            np.minimum(out, lb - self._cap_r, out=out)
        return out[0] if single else out

    # ----------------------------------------------------------------- exact
    def _exact(
        self, T_links: np.ndarray, links: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact distance of each link in ``links`` to its nearest obstacle, with witnesses."""
        return self._exact_pairs(T_links[links, :3, :3], T_links[links, :3, 3], links)

    def _exact_pairs(
        self, R: np.ndarray, t: np.ndarray, links: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact distance of link ``links[i]`` at pose ``(R[i], t[i])`` to its nearest obstacle.

        Args:
            R: Link rotations, shape (k, 3, 3).
            t: Link translations [m], shape (k, 3).
            links: Link index of each pair, shape (k,); repeats allowed.

        Returns:
            ``(d (k,), p_link (k, 3), p_obstacle (k, 3))`` [m], world frame.
        """
        d, pa, pb = self._part_table(R, t, links)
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
        objs = [self._link_objs[li] for li in links]
        req, distance, result = self._req, fcl.distance, fcl.DistanceResult
        ds, pas, pbs = [], [], []
        for j, oobj in enumerate(self._obs_objs):
            dl: list[float] = []
            wl: list[np.ndarray] = []
            for obj, Ri, ti in zip(objs, R, t, strict=True):
                obj.setRotation(Ri)
                obj.setTranslation(ti)
                res = result()  # a reused result keeps the old minimum
                dl.append(distance(obj, oobj, req, res))
                wl.extend(res.nearest_points)
            w = np.array(wl).reshape(-1, 2, 3)
            d, pa, pb = self._certify(j, links, R, t, dl, w)
            r = self._obs_radius[j]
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
        if not self._obs_objs or not self.n_links:
            return np.full((self.n_links, len(self._obs_objs)), np.inf)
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
            oa, ob = self._link_objs[a], self._link_objs[b]
            for obj, li in ((oa, a), (ob, b)):
                obj.setRotation(T[li, :3, :3])
                obj.setTranslation(T[li, :3, 3])
            res = fcl.DistanceResult()
            d = fcl.distance(oa, ob, self._req, res)
            wa = self.link_hulls[a] @ T[a, :3, :3].T + T[a, :3, 3]
            wb = self.link_hulls[b] @ T[b, :3, :3].T + T[b, :3, 3]
            pa, pb = (np.asarray(p, float) for p in res.nearest_points)
            gap = float(np.linalg.norm(pb - pa))
            if d > 0 and gap > 0 and abs(gap - d) <= EXACT_TOL:
                u = (pb - pa) / gap
                lower = float((wb @ u).min() - (wa @ u).max())
                if d - lower <= EXACT_TOL:
                    out[n] = d
                    continue
            g = gjk_distance(wa, wb)[0]
            out[n] = g if g > 0 else min(d, 0.0)
        return out

    def self_lower_bounds(
        self, T_links: np.ndarray, pairs: Sequence[tuple[int, int]]
    ) -> np.ndarray:
        """Lower bounds of each pair's distance from the links' bounding capsules [m], (P,)."""
        T = np.asarray(T_links, float)
        ends = self._cap @ np.swapaxes(T[:, :3, :3], -1, -2) + T[:, None, :3, 3]  # (L, 2, 3)
        a = np.array([p for p, _ in pairs], dtype=np.intp)
        b = np.array([q for _, q in pairs], dtype=np.intp)
        d = segment_segment_distance(ends[a, 0], ends[a, 1], ends[b, 0], ends[b, 1])
        return np.asarray(d - self._cap_r[a] - self._cap_r[b])

    def self_min_distance(self, T_links: np.ndarray, pairs: Sequence[tuple[int, int]]) -> float:
        """Exact minimum of :meth:`self_distances`, skipping pairs whose bound cannot win.

        Returns:
            The minimum [m]; +inf without pairs.
        """
        if not len(pairs):
            return float("inf")
        lb = self.self_lower_bounds(T_links, pairs)
        order = np.argsort(lb).tolist()
        best = float("inf")
        for k in order:
            if lb[k] - (EXACT_TOL + BOUND_EPS) > best and lb[k] > 0:
                break
            best = min(best, float(self.self_distances(T_links, [pairs[k]])[0]))
        return best

    def _certify(
        self,
        j: int,
        links: np.ndarray,
        R: np.ndarray,
        t: np.ndarray,
        d_fcl: list[float],
        w: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Accept fcl's core distances that a separating slab proves; redo the others.

        For fcl's witnesses ``pa`` (link) and ``pb`` (obstacle core), ``u = (pb - pa)/|pb - pa|``:
        the slab between the link's and the obstacle's support planes normal to ``u`` has
        width ``lower <= true distance <= |pb - pa|``. fcl's ``d`` is accepted when
        ``d > 0``, ``| |pb - pa| - d | <= EXACT_TOL`` and ``d - lower <= EXACT_TOL``.

        Args:
            j: Obstacle index.
            links: Link of each pair, shape (k,).
            R: Link rotations, shape (k, 3, 3).
            t: Link translations [m], shape (k, 3).
            d_fcl: fcl's distances [m], k values.
            w: fcl's witnesses ``(pa, pb)`` [m], shape (k, 2, 3).

        Returns:
            ``(d (k,), pa (k, 3), pb (k, 3))``, certified (or recomputed) [m].
        """
        tol, sqrt = EXACT_TOL, math.sqrt
        n = (w[:, 1] - w[:, 0]).tolist()
        tl = t.tolist()
        Rl = R.reshape(-1, 9).tolist()
        dn, u, m, tu = [], [], [], []
        for (x, y, z), (r0, r1, r2, r3, r4, r5, r6, r7, r8), (t0, t1, t2) in zip(
            n, Rl, tl, strict=True
        ):
            norm = sqrt(x * x + y * y + z * z)
            s = 1.0 / norm if norm > 0 else 0.0
            ux, uy, uz = x * s, y * s, z * s
            dn.append(norm)
            u.append((ux, uy, uz))
            m.append(
                (
                    r0 * ux + r3 * uy + r6 * uz,
                    r1 * ux + r4 * uy + r7 * uz,
                    r2 * ux + r5 * uy + r8 * uz,
                )
            )  # R^T u: the normal in the link frame
            tu.append(t0 * ux + t1 * uy + t2 * uz)
        # Supports, stacked per pair: (k, V, 3) @ (k, 3, 1) and (k, 1, 3) @ (3, V_obstacle).
        ua = np.array(u)
        link_max = (self._padded[links] @ np.array(m)[:, :, None]).max(axis=1)[:, 0].tolist()
        om_a = (ua[:, None, :] @ self._obs_core_t[j]).min(axis=2)[:, 0]
        obs_min = om_a.tolist()
        bad = [
            i
            for i, (di, ni, lm, om, ti) in enumerate(
                zip(d_fcl, dn, link_max, obs_min, tu, strict=True)
            )
            if not (di > 0 and abs(ni - di) <= tol and di - (om - (lm + ti)) <= tol)
        ]
        d = np.array(d_fcl)
        pa, pb = w[:, 0].copy(), w[:, 1].copy()
        for i in bad:
            li = links[i]
            if d[i] > 0 or not self._verified_contact(j, li, R[i], t[i], pa[i], pb[i]):
                world = self.link_hulls[li] @ R[i].T + t[i]
                g, a, b = gjk_distance(
                    world, self._obs_core[j], direction=np.array(u[i]) if dn[i] > 0 else None
                )
                if g > 0:
                    d[i], pa[i], pb[i] = g, a, b
                    continue
                if d[i] > 0:  # fcl missed the contact: depth unknown
                    d[i], pa[i], pb[i] = 0.0, a, b
                    continue
            d[i] = min(d[i], 0.0)
        return d, pa, pb

    def _verified_contact(
        self, j: int, li: int, R: np.ndarray, t: np.ndarray, pa: np.ndarray, pb: np.ndarray
    ) -> bool:
        """Whether fcl's contact claim is proven by a common point of both hulls."""
        link = self._links[li]
        hull = self._obs_hull[j]
        if hull is not None:
            return _inside(hull, pa) or _inside(link, R.T @ (pb - t))
        core = (self._obs_core[j] - t) @ R  # core in the link frame
        if len(core) == 1:
            return _inside(link, core[0])
        return _segment_hits(link, core[0], core[-1])

    def link_distances(self, T_links: np.ndarray) -> np.ndarray:
        """Exact distance of every link to its nearest obstacle.

        Args:
            T_links: World poses of the links, shape (L, 4, 4).

        Returns:
            Distances [m], shape (L,); ``<= 0`` in contact (see module doc); +inf if no obstacles.
        """
        if not self._obs_objs or not self.n_links:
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
        if not self._obs_objs or not self.n_links:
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
        if not self._obs_objs:
            return np.full(3, np.nan), np.full(3, np.nan), float("inf")
        d, pa, pb = self._exact(np.asarray(T_links, float), np.array([link]))
        return pa[0], pb[0], float(d[0])
