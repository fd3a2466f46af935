"""The default geometry engine: pinocchio kinematics and coal distances (pinocchio stays in here).

The pinocchio model is built from the chain the yourdfpy loader compiled
(:meth:`KinematicChain.links`), never from pinocchio's own URDF parser, so ``package://``,
scale, fixed, held and prismatic joints mean exactly what they mean everywhere else:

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
does FK, geometry placements and every pair in C++. With many pairs (at least
:data:`CULL_MIN_PAIRS` that are not static: several obstacles or convex parts),
``evaluate`` queries only a *near set* (a third ``GeometryData``): the pairs within
:data:`CULL_MARGIN` of the closest one at a reference configuration ``q_ref``, plus every
pair of a moving obstacle. A pair left out (of a static obstacle) is at least
``D_far - A_max @ |q - q_ref|`` away, ``D_far`` being the smallest distance left out at
``q_ref`` and ``A_max`` the links' largest displacement rates
(:func:`~baornn_cli.geometry.self_pairs.displacement_bounds`); when that bound does not
exceed the near set's minimum, all pairs are computed and ``q`` becomes the reference (after
:data:`CULL_MISSES` such in a row, all pairs are queried for :data:`CULL_PAUSE`
evaluations). The minimum is the minimum over all pairs either way (along a control run, the
arch's 3 parts: ~10 → ~6 µs per evaluation).

Self pairs (``self_collision``) live in a second ``GeometryData`` over the same model, so
each call returns the closest pair of its kind. Their minimum skips pairs that cannot be the
closest: from a reference configuration whose pair distances ``D`` are known, pair p is at
least ``D_p - B_p @ |q - q_ref|`` away (:func:`~baornn_cli.geometry.self_pairs.pair_bounds`).
The reference's closest pair is computed (one ``computeDistance``, ~1.5 µs); if the
second-closest reference distance minus ``max_p B_p @ |q - q_ref|`` exceeds it, that is the
minimum; else the pairs whose own bound is below it are computed too. After
:data:`SELF_STALE` evaluations where the first test failed, all pairs are computed once and
``q`` becomes the reference. The result is the exact minimum over all pairs (to GJK's
tolerance).

GJK runs to an absolute tolerance of 1e-12 m (no slower than 1e-9 here; its distances then
match a brute-force reference to ~1e-14 m). ``computeDistances`` returns the index of the
closest pair, so the minimum costs one result read; all link distances (for the log) cost
one read per pair (~0.1 µs each).
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from baornn_cli.geometry.engine import Engine
from baornn_cli.geometry.self_pairs import displacement_bounds, pair_bounds
from baornn_cli.inputs.scene import Obstacle, Scene
from baornn_cli.robot.model import Robot

#: GJK stopping tolerance, absolute [m].
GJK_TOLERANCE = 1e-12

#: Evaluations whose one-bound test fails before a full self query resets the reference.
SELF_STALE = 16

#: Margin on the self-pair bounds for GJK tolerance and rounding [m].
SELF_MARGIN = 1e-9

#: Link-obstacle pairs (not counting static ones) from which ``evaluate`` uses a near set.
CULL_MIN_PAIRS = 12

#: Pairs within this much of the closest one form the near set [m].
CULL_MARGIN = 0.05

#: Margin on the culled pairs' bound for GJK tolerance and rounding [m].
CULL_EPS = 1e-9

#: Consecutive re-selections after which ``evaluate`` queries all pairs for
#: :data:`CULL_PAUSE` evaluations (queries far apart, as in sampling, gain nothing).
CULL_MISSES = 3
CULL_PAUSE = 64


def _se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(np.array(T[:3, :3]), np.array(T[:3, 3]))


def _convex(points: np.ndarray) -> coal.ConvexBase:
    """A coal convex polytope: the hull of ``points`` [m], shape (N, 3), by coal's qhull."""
    vertices = coal.StdVec_Vec3s()
    for p in np.asarray(points, float):
        vertices.append(p)
    return coal.Convex.convexHull(vertices, True, "Qt")  # keep triangles: faces for GJK


def _part_shape(o: Obstacle, part: int) -> coal.CollisionGeometry:
    """The exact coal shape of one obstacle part, in the obstacle frame."""
    if o.kind == "box":
        return coal.Box(*o.dims)
    if o.kind == "sphere":
        return coal.Sphere(o.dims[0])
    if o.kind == "capsule":
        return coal.Capsule(*o.dims)
    if o.kind == "cylinder":
        return coal.Cylinder(*o.dims)
    return _convex(o.parts[part])  # a hull, in the obstacle frame


def build_model(robot: Robot) -> tuple[pin.Model, list[int], list[pin.SE3]]:
    """The pinocchio model of a robot's compiled chain.

    Returns:
        ``(model, joint, placement)``: for each frame of ``robot.frame_names``, the pinocchio
        joint it moves with and its placement on that joint, so that its world pose is
        ``data.oMi[joint[f]] * placement[f]``.
    """
    chain = robot.chain
    model = pin.Model()
    model.name = robot.name
    n = len(robot.frame_names)
    joint, placement = [0] * n, [pin.SE3.Identity()] * n
    for f, p, j, T in chain.links():
        if j < 0:
            joint[f], placement[f] = joint[p], placement[p] * _se3(T)
            continue
        axis = np.array(chain.axes[j], float)
        jm = (
            pin.JointModelPrismaticUnaligned(axis)
            if chain.prismatic[j]
            else pin.JointModelRevoluteUnaligned(axis)
        )
        joint[f] = model.addJoint(joint[p], jm, placement[p] * _se3(T), robot.joints[j].name)
    return model, joint, placement


class CoalEngine(Engine):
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
                pin.GeometryObject(f"link:{g.name}", joint[f], placement[f], _convex(g.hull))
            )
            for g, f in zip(robot.collision_links, robot.collision_frames.tolist(), strict=True)
        ]
        parts = [
            geometry.addGeometryObject(
                pin.GeometryObject(f"obstacle:{label}", 0, _se3(o.pose), _part_shape(o, k))
            )
            for label, (o, k) in zip(
                self.obstacle_hull_names(),
                [(o, k) for o in scene.obstacles for k in range(len(o.parts))],
                strict=True,
            )
        ]
        self._part_geom = parts
        pair_link = []
        for li, a in enumerate(links):
            for b in parts:
                geometry.addCollisionPair(pin.CollisionPair(a, b))
                pair_link.append(li)
        n_obstacle_pairs = len(pair_link)
        candidates = self._candidate_self_pairs() if self_collision else []
        for a, b in candidates:
            geometry.addCollisionPair(pin.CollisionPair(links[a], links[b]))
        self.model, self.geometry = model, geometry
        self._data = model.createData()
        self._frames_oMf = [self._data.oMf[f] for f in frames]  # live proxies, as below
        # Two geometry data: link-obstacle pairs in one, self pairs in the other, so each
        # ``computeDistances`` returns the closest pair of its own kind.
        self._gdata = pin.GeometryData(geometry)
        self._sdata = pin.GeometryData(geometry)
        for gd in (self._gdata, self._sdata):
            for req in gd.distanceRequests:
                req.gjk_tolerance = GJK_TOLERANCE
                req.gjk_convergence_criterion_type = coal.GJKConvergenceCriterionType.Absolute
        for k in range(n_obstacle_pairs, n_obstacle_pairs + len(candidates)):
            self._gdata.deactivateCollisionPair(k)
        for k in range(n_obstacle_pairs):
            self._sdata.deactivateCollisionPair(k)
        # Proxies of each pair's result, held in a list: they stay live (each query updates
        # them in place), and reading them costs a tenth of indexing the bound vector.
        self._results = list(self._gdata.distanceResults)[:n_obstacle_pairs]
        self._self_results = list(self._sdata.distanceResults)[n_obstacle_pairs:]
        self._pair_link = pair_link
        self._n_parts = len(parts)
        self._starts = np.arange(self.n_links) * self._n_parts  # first pair of each link
        # Self pairs: the candidates apart at home (touching ones are left out for good).
        self._self_slot: dict[int, int] = {}  # pair index -> position in self_pairs
        if candidates:
            pin.computeDistances(self.model, self._data, geometry, self._sdata, robot.home)
            kept: list[int] = []
            for n, r in enumerate(self._self_results):
                if r.min_distance > 0:
                    self._self_slot[n_obstacle_pairs + n] = len(kept)
                    kept.append(n)
                else:
                    self._sdata.deactivateCollisionPair(n_obstacle_pairs + n)
            self.self_pairs = [candidates[n] for n in kept]
            self._self_results = [self._self_results[n] for n in kept]
        self._self_on = bool(self.self_pairs)
        self._self_index = [k for k, _ in sorted(self._self_slot.items(), key=lambda kv: kv[1])]
        self._self_B = pair_bounds(robot, self.self_pairs)
        self._self_Bmax = self._self_B.max(axis=0, initial=0.0)
        if self._self_on:
            self._set_reference(robot.home)
        # A link on the base (pinocchio's universe) and a static obstacle never move: their
        # distance is computed once, here, and the pair is left out of every query (its
        # result keeps that value). ``_static`` is the smallest such (distance, link).
        self._static = (math.inf, -1)
        if pair_link:
            self._query(robot.home)
            base_links = {i for i, f in enumerate(robot.collision_frames.tolist()) if not joint[f]}
            moving_parts = {
                j for j, i in enumerate(self.part_obstacle.tolist()) if scene.obstacles[i].moving
            }
            for i, li in enumerate(pair_link):
                if li in base_links and i % self._n_parts not in moving_parts:
                    self._gdata.deactivateCollisionPair(i)
                    self._static = min(self._static, (self._results[i].min_distance, li))
        # Many pairs (several obstacles or parts): ``evaluate`` queries a near set in a third
        # GeometryData and proves the rest farther (see module doc).
        live = [i for i in range(n_obstacle_pairs) if self._gdata.activeCollisionPairs[i]]
        self._cullable = [i for i in live if i % max(self._n_parts, 1) not in moving_parts]
        self._cull = len(live) >= CULL_MIN_PAIRS and bool(self._cullable)
        if self._cull:
            self._ndata = pin.GeometryData(geometry)
            for req in self._ndata.distanceRequests:
                req.gjk_tolerance = GJK_TOLERANCE
                req.gjk_convergence_criterion_type = coal.GJKConvergenceCriterionType.Absolute
            for k in range(len(geometry.collisionPairs)):
                if k not in live:
                    self._ndata.deactivateCollisionPair(k)
            self._nresults = list(self._ndata.distanceResults)[:n_obstacle_pairs]
            self._near = dict.fromkeys(self._cullable, True)  # pair -> active in _ndata
            A = displacement_bounds(robot)
            self._cull_A = A[sorted({pair_link[i] for i in self._cullable})].max(axis=0)
            self._near_q = np.array(robot.home, dtype=float)
            self._far = -math.inf  # the first evaluation selects the near set
        # Consecutive near-set re-selections, and evaluations left that query all pairs.
        self._misses = self._rest = 0

    def _place(self, poses: list[tuple[int, np.ndarray]]) -> None:
        objects = self.geometry.geometryObjects
        starts = self._part_starts.tolist()
        for i, T in poses:
            M = _se3(T)
            for k in range(len(self.scene.obstacles[i].parts)):
                objects[self._part_geom[starts[i] + k]].placement = M

    def _query(self, q: np.ndarray) -> int:
        """FK, placements and every link-obstacle pair's distance at ``q``; the closest pair."""
        return pin.computeDistances(self.model, self._data, self.geometry, self._gdata, q)

    def _self_query(self) -> int:
        """Every self pair's distance at the FK of the last query; the closest pair's index."""
        pin.updateGeometryPlacements(self.model, self._data, self.geometry, self._sdata)
        return pin.computeDistances(self.geometry, self._sdata)

    def _self_min(self, q: np.ndarray) -> float:
        """Exact minimum self-pair distance at the FK of the last query (see module doc)."""
        geometry, sdata, index = self.geometry, self._sdata, self._self_index
        pin.updateGeometryPlacements(self.model, self._data, geometry, sdata)
        dq = np.abs(q - self._ref_q)
        k = self._ref_k
        best = pin.computeDistance(geometry, sdata, index[k]).min_distance
        if self._ref_second - self._self_Bmax @ dq > best + SELF_MARGIN:
            return best  # no other pair can be closer (one bound for all of them)
        self._misses += 1
        if self._misses >= SELF_STALE:  # the reference is far: all pairs, new reference
            pin.computeDistances(geometry, sdata)
            self._set_reference(q)
            return float(self._ref_d[self._ref_k])
        bound = self._ref_d - self._self_B @ dq
        bound[k] = math.inf
        if bound.min() > best + SELF_MARGIN:
            return best  # each pair's own bound
        for j in np.flatnonzero(bound <= best + SELF_MARGIN).tolist():
            best = min(best, pin.computeDistance(geometry, sdata, index[j]).min_distance)
        return best

    def _set_reference(self, q: np.ndarray) -> None:
        """Make ``q``, whose self-pair results are current, the bounds' reference."""
        self._ref_q = np.array(q, dtype=float)
        self._ref_d = np.array([r.min_distance for r in self._self_results])
        order = np.argsort(self._ref_d)
        self._ref_k = int(order[0])
        self._ref_second = float(self._ref_d[order[1]]) if len(order) > 1 else math.inf
        self._misses = 0

    def ee_position(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        pin.forwardKinematics(self.model, self._data, q)
        return pin.updateFramePlacement(self.model, self._data, self._ee).translation

    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, float, int, float]:  # noqa: D102
        # The hot path (three calls a control step): one C++ call and two reads.
        if self._cull and not self._rest:
            k, d = self._near_query(q)
        else:
            self._rest = max(self._rest - 1, 0)
            k = pin.computeDistances(self.model, self._data, self.geometry, self._gdata, q)
            d = self._results[k].min_distance if k < len(self._pair_link) else math.inf
        x_ee = pin.updateFramePlacement(self.model, self._data, self._ee).translation
        d_self = self._self_min(q) if self._self_on else math.inf
        if k < len(self._pair_link) and d <= self._static[0]:  # else every pair is static
            return x_ee, d, self._pair_link[k], d_self
        return x_ee, *self._static, d_self

    def _near_query(self, q: np.ndarray) -> tuple[int, float]:
        """The closest link-obstacle pair and its distance at ``q``, by the near set."""
        n = len(self._pair_link)
        k = pin.computeDistances(self.model, self._data, self.geometry, self._ndata, q)
        d = self._nresults[k].min_distance if k < n else math.inf
        if self._far - self._cull_A @ np.abs(q - self._near_q) > d + CULL_EPS:
            self._misses = 0
            return k, d  # every culled pair is provably farther
        self._misses += 1
        if self._misses >= CULL_MISSES:  # far-apart queries (sampling): all pairs for a while
            self._misses, self._rest = 0, CULL_PAUSE
        # Re-select: all pairs at q; the near set is those within CULL_MARGIN of the closest.
        k = self._query(q)
        d = self._results[k].min_distance if k < n else math.inf
        far = math.inf
        for i in self._cullable:
            di = self._results[i].min_distance
            near = di <= d + CULL_MARGIN
            if not near:
                far = min(far, di)
            if near != self._near[i]:
                self._near[i] = near
                if near:
                    self._ndata.activateCollisionPair(i)
                else:
                    self._ndata.deactivateCollisionPair(i)
        self._far, self._near_q = far, np.array(q, dtype=float)
        return k, d

    def distance_table(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        if not self._pair_link:
            return np.full((self.n_links, self.n_obstacles), math.inf)
        self._query(q)
        d = np.array([r.min_distance for r in self._results]).reshape(self.n_links, -1)
        if self._n_parts == self.n_obstacles:
            return d
        return np.minimum.reduceat(d, self._part_starts, axis=1)

    def link_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        if not self._pair_link:
            return np.full(self.n_links, math.inf)
        self._query(q)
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
        self._query(q)
        first = link * self._n_parts
        pairs = self._results[first : first + self._n_parts]
        best = min(pairs, key=lambda r: r.min_distance)
        return best.getNearestPoint1(), best.getNearestPoint2(), best.min_distance

    def poses(self, q: np.ndarray) -> np.ndarray:
        """World pose of every robot frame from pinocchio's FK, shape (F, 4, 4).

        The same poses as our compiled FK (:meth:`Engine.poses`) to rounding; tested.
        """
        pin.framesForwardKinematics(self.model, self._data, q)
        return np.array([M.homogeneous for M in self._frames_oMf])
