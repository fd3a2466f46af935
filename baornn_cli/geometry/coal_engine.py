"""The default geometry engine: pinocchio kinematics and coal distances (pinocchio stays in here).

The pinocchio model is built from the chain the yourdfpy loader compiled
(:meth:`KinematicChain.links`, by :func:`~baornn_cli.geometry.coal_model.build_model`), never
from pinocchio's own URDF parser, so ``package://``, scale, fixed, held and prismatic joints
mean exactly what they mean everywhere else:

- an actuated joint is a pinocchio joint placed at its parent frame's placement times its
  origin ``T_o``, with its unit axis (``RevoluteUnaligned`` or ``PrismaticUnaligned``; a
  continuous joint is a revolute joint without limits, one coordinate);
- a fixed or held frame is a placement on its nearest actuated ancestor joint;
- each collision link is a ``coal.Convex`` of the hull of its points on its frame's joint;
- each obstacle part is a geometry object on the universe at its obstacle's pose: a mesh's,
  point cloud's or decomposition part's hull as a ``coal.Convex``, primitives exactly
  (``Box``, ``Sphere``, ``Capsule``, ``Cylinder``); :meth:`CoalEngine.set_time` moves the
  placements of moving obstacles' parts (once per control step).

One collision pair per link × obstacle part, link-major, so one ``computeDistances`` call
does FK, geometry placements and every pair in C++. With many pairs, ``evaluate`` queries
only a near set of them, and the self-pair minimum skips pairs that cannot be the closest
(both in :mod:`baornn_cli.geometry.coal_culling`); the minimum is the exact minimum over all
pairs either way. Self pairs (``self_collision``) live in a second ``GeometryData`` over the
same model, so each call returns the closest pair of its kind.

GJK runs to an absolute tolerance of 1e-12 m
(:data:`~baornn_cli.geometry.coal_model.GJK_TOLERANCE`; no slower than 1e-9 here; its
distances then match a brute-force reference to ~1e-14 m). ``computeDistances`` returns the
index of the closest pair, so the minimum costs one result read; all link distances (for the
log) cost one read per pair (~0.1 µs each). A query of all pairs leaves every pair's result in
place: ``distance_table``, ``link_distances`` and ``closest_points`` at the configuration of
the last such query (equal values; an accepted candidate's, in the run loop) read those
results instead of querying again, and so does ``evaluate`` (without self pairs, whose
minimum needs the FK of ``q``); ``closest_points`` elsewhere computes only its link's pairs.
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from baornn_cli.geometry.coal_culling import CullingMixin
from baornn_cli.geometry.coal_model import build_model, convex, geometry_data, part_shape, se3
from baornn_cli.geometry.engine import Engine
from baornn_cli.inputs.scene import Scene
from baornn_cli.robot.model import Robot

__all__ = ["CoalEngine", "build_model"]


class CoalEngine(CullingMixin, Engine):
    """Distances by pinocchio + coal, one ``computeDistances`` per query (see module doc)."""

    name = "coal"

    def __init__(self, robot: Robot, scene: Scene, self_collision: bool = False) -> None:
        super().__init__(robot, scene, self_collision)
        model, joint, placement = build_model(robot)
        # One pinocchio frame per robot frame (poses for the log), and the end effector.
        frames = [
            model.addFrame(pin.Frame(f"frame:{name}", j, M, pin.FrameType.OP_FRAME))
            for name, j, M in zip(robot.frame_names, joint, placement, strict=True)
        ]
        self._ee = frames[robot.ee_frame]
        geometry = pin.GeometryModel()
        links = [
            geometry.addGeometryObject(
                pin.GeometryObject(f"link:{g.name}", joint[f], placement[f], convex(g.hull))
            )
            for g, f in zip(robot.collision_links, robot.collision_frames.tolist(), strict=True)
        ]
        parts = [
            geometry.addGeometryObject(
                pin.GeometryObject(f"obstacle:{label}", 0, se3(o.pose), part_shape(o, k))
            )
            for label, (o, k) in zip(
                self.obstacle_hull_names(),
                [(o, k) for o in scene.obstacles for k in range(len(o.parts))],
                strict=True,
            )
        ]
        # The end effector as a point in no pair: every ``computeDistances`` places it with
        # the rest, so ``evaluate`` reads its position with no frame update of its own.
        # (Several, one per task, for a composed robot: ``_ee_frames``.)
        self._ee_geoms = [
            geometry.addGeometryObject(
                pin.GeometryObject(f"ee:{k}" if k else "ee", joint[f], placement[f], coal.Sphere(0))
            )
            for k, f in enumerate(self._ee_frames(robot))
        ]
        self._ee_geom = self._ee_geoms[0]
        pair_link = []
        for li, a in enumerate(links):
            for b in parts:
                geometry.addCollisionPair(pin.CollisionPair(a, b))
                pair_link.append(li)
        n_obstacle_pairs = len(pair_link)
        candidates = self._candidate_self_pairs() if self_collision else []
        extra = self._extra = self._extra_pairs(robot)  # after the self pairs, from _arm_start
        for a, b in candidates + extra:
            geometry.addCollisionPair(pin.CollisionPair(links[a], links[b]))
        self._arm_start = n_obstacle_pairs + len(candidates)
        self.model, self.geometry = model, geometry
        self._frame_ids = frames
        # Each obstacle's parts (obstacle-major) as geometry-object proxies, for set_time: they
        # are live (setting one's placement sets the model's).
        self._obstacle_parts = [
            [geometry.geometryObjects[g] for g in parts[s : s + len(o.parts)]]
            for s, o in zip(self._part_starts.tolist(), scene.obstacles, strict=True)
        ]
        self._data = model.createData()
        self._frames_oMf = [self._data.oMf[f] for f in frames]  # live proxies, as below
        # Two geometry data: link-obstacle pairs in one, self pairs in the other, so each
        # ``computeDistances`` returns the closest pair of its own kind.
        self._gdata = geometry_data(geometry)
        self._sdata = geometry_data(geometry)
        n_all = self._arm_start + len(extra)
        for k in range(n_obstacle_pairs, n_all):
            self._gdata.deactivateCollisionPair(k)
        for k in [*range(n_obstacle_pairs), *range(self._arm_start, n_all)]:
            self._sdata.deactivateCollisionPair(k)
        # Proxies of each pair's result, held in a list: they stay live (each query updates
        # them in place), and reading them costs a tenth of indexing the bound vector.
        self._results = list(self._gdata.distanceResults)[:n_obstacle_pairs]
        # The end effector's position, a live view (each query updates it in place, as the
        # results); read as floats at once.
        self._ee_xyz = self._gdata.oMg[self._ee_geom].translation
        self._ee_rot = self._gdata.oMg[self._ee_geom].rotation  # live too (oriented tasks)
        self._self_results = list(self._sdata.distanceResults)[n_obstacle_pairs : self._arm_start]
        self._pair_link = pair_link
        self._n_pairs = n_obstacle_pairs
        self._n_parts = len(parts)
        self._starts = np.arange(self.n_links) * self._n_parts  # first pair of each link
        # Self pairs: the candidates apart at home (touching ones are left out for good).
        self._init_self_pairs(robot, candidates, n_obstacle_pairs)
        # A link on the base (pinocchio's universe) and a static obstacle never move: their
        # distance is computed once, here, and the pair is left out of every query (its
        # result keeps that value). ``_static`` is the smallest such (distance, link).
        self._static = (math.inf, -1)
        self._queried = None  # the q (bytes) of the last query of all link-obstacle pairs
        self._k = 0  # and the index of its closest pair
        moving_parts = {
            j for j, i in enumerate(self.part_obstacle.tolist()) if scene.obstacles[i].moving
        }
        if pair_link:
            self._query(robot.home)
            base_links = {i for i, f in enumerate(robot.collision_frames.tolist()) if not joint[f]}
            for i, li in enumerate(pair_link):
                if li in base_links and i % self._n_parts not in moving_parts:
                    self._gdata.deactivateCollisionPair(i)
                    self._static = min(self._static, (self._results[i].min_distance, li))
        # Many pairs (several obstacles or parts): ``evaluate`` queries a near set in a third
        # GeometryData and proves the rest farther (see coal_culling).
        self._init_near_set(robot, n_obstacle_pairs, moving_parts)

    def _ee_frames(self, robot: Robot) -> list[int]:
        """Frames placed as end-effector points in every query (the robot's end effector)."""
        return [robot.ee_frame]

    def _extra_pairs(self, robot: Robot) -> list[tuple[int, int]]:
        """Link pairs added after the self pairs, inactive in every query (none here)."""
        return []

    def _place(self, placed: list[tuple[int, np.ndarray, np.ndarray]]) -> None:
        self._queried = None  # the obstacles moved: no pair's result is current
        for i, R, p in placed:
            M = pin.SE3(R, p)
            for part in self._obstacle_parts[i]:
                part.placement = M

    def forget(self) -> None:  # noqa: D102
        self._queried = None

    def _self_query(self) -> int:
        """Every self pair's distance at the FK of the last query; the closest pair's index."""
        pin.updateGeometryPlacements(self.model, self._data, self.geometry, self._sdata)
        return pin.computeDistances(self.geometry, self._sdata)

    def ee_position(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        pin.forwardKinematics(self.model, self._data, q)
        return pin.updateFramePlacement(self.model, self._data, self._ee).translation

    def ee_pose(self, q: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:  # noqa: D102
        pin.forwardKinematics(self.model, self._data, q)
        M = pin.updateFramePlacement(self.model, self._data, self._ee)
        return tuple(M.translation.tolist()), tuple(M.rotation.ravel().tolist())

    def evaluate_pose(  # noqa: D102
        self, q: np.ndarray
    ) -> tuple[tuple[float, ...], tuple[float, ...], float, int, float]:
        # The rotation of the query's own placement of the end effector (near set or all),
        # flattened from its rows: a third of the time of ravel() on the column-major view.
        R = self._ee_rot_near if self._cull and not self._rest else self._ee_rot
        x_ee, d, link, d_self = self.evaluate(q)
        r0, r1, r2 = R.tolist()
        return x_ee, (*r0, *r1, *r2), d, link, d_self

    def evaluate(self, q: np.ndarray) -> tuple[tuple[float, ...], float, int, float]:  # noqa: D102
        # The hot path (three calls a control step): one C++ call and three reads.
        n = self._n_pairs
        if self._cull and not self._rest:
            k, d = self._near_query(q)
            x_ee = tuple(self._ee_xyz_near.tolist())
        else:
            if self._rest:
                self._rest -= 1
            qb = q.tobytes()
            if qb != self._queried or self._self_on:  # else q's results are current: reused
                self._queried = qb  # _query(q) inlined: 0.16 µs an evaluation less here
                self._k = pin.computeDistances(
                    self.model, self._data, self.geometry, self._gdata, q
                )
            k = self._k
            d = self._results[k].min_distance if k < n else math.inf
            x_ee = tuple(self._ee_xyz.tolist())
        d_self = self._self_min(q) if self._self_on else math.inf
        if k < n and d <= self._static[0]:  # else every pair is static
            return x_ee, d, self._pair_link[k], d_self
        return x_ee, *self._static, d_self

    def _results_at(self, q: np.ndarray) -> None:
        """Make every link-obstacle pair's result ``q``'s: kept if the last query was at ``q``."""
        if q.tobytes() != self._queried:
            self._query(q)

    def distance_table(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        if not self._pair_link:
            return np.full((self.n_links, self.n_obstacles), math.inf)
        self._results_at(q)
        d = np.array([r.min_distance for r in self._results]).reshape(self.n_links, -1)
        if self._n_parts == self.n_obstacles:
            return d
        return np.minimum.reduceat(d, self._part_starts, axis=1)

    def link_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        if not self._pair_link:
            return np.full(self.n_links, math.inf)
        self._results_at(q)
        d = np.array([r.min_distance for r in self._results])
        return d if self._n_parts == 1 else np.minimum.reduceat(d, self._starts)

    def self_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        if not self._self_on:
            return np.zeros(0)
        pin.forwardKinematics(self.model, self._data, q)
        self._self_query()
        return np.array([r.min_distance for r in self._self_results])

    def closest_points(  # noqa: D102
        self, q: np.ndarray, link: int
    ) -> tuple[np.ndarray, np.ndarray, float]:
        if not 0 <= link < self.n_links:
            raise IndexError(f"link index {link} out of range (0..{self.n_links - 1})")
        if not self._pair_link:
            return np.full(3, np.nan), np.full(3, np.nan), math.inf
        pairs = range(link * self._n_parts, (link + 1) * self._n_parts)
        if q.tobytes() == self._queried:
            results = [self._results[i] for i in pairs]
        else:  # this link's pairs alone, at q (the other pairs' results then stop being q's)
            self._queried = None
            pin.updateGeometryPlacements(self.model, self._data, self.geometry, self._gdata, q)
            results = [pin.computeDistance(self.geometry, self._gdata, i) for i in pairs]
        best = min(results, key=lambda r: r.min_distance)
        return best.getNearestPoint1(), best.getNearestPoint2(), best.min_distance

    def poses(self, q: np.ndarray) -> np.ndarray:
        """World pose of every robot frame from pinocchio's FK, shape (F, 4, 4).

        The same poses as our compiled FK (:meth:`Engine.poses`) to rounding; tested.
        """
        pin.framesForwardKinematics(self.model, self._data, q)
        return np.array([M.homogeneous for M in self._frames_oMf])

    def transforms(self, q: np.ndarray) -> np.ndarray:
        """:meth:`poses` as translation and quaternion, shape (F, 7), from pinocchio (in C++).

        The rotations of :func:`~baornn_cli.geometry.engine.pose_transforms` (maybe of the
        opposite sign, the same rotation); tested.
        """
        pin.framesForwardKinematics(self.model, self._data, q)
        return np.array([pin.SE3ToXYZQUAT(M) for M in self._frames_oMf])
