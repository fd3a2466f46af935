"""The default geometry engine: pinocchio kinematics and coal distances (pinocchio stays in here).

The pinocchio model is built from the chain the yourdfpy loader compiled
(:meth:`KinematicChain.links`), never from pinocchio's own URDF parser, so ``package://``,
scale, fixed, held and prismatic joints mean exactly what they mean everywhere else:

- an actuated joint is a pinocchio joint placed at its parent frame's placement times its
  origin ``T_o``, with its unit axis (``RevoluteUnaligned`` or ``PrismaticUnaligned``; a
  continuous joint is a revolute joint without limits, one coordinate);
- a fixed or held frame is a placement on its nearest actuated ancestor joint;
- each collision link is a ``coal.Convex`` of the hull of its points on its frame's joint;
- each obstacle is a geometry object on the universe at its pose: a mesh's hull as a
  ``coal.Convex``, primitives exactly (``Box``, ``Sphere``, ``Capsule``, ``Cylinder``).

One collision pair per link × obstacle part, link-major, so one ``computeDistances`` call
does FK, geometry placements and every pair in C++. GJK runs to an absolute tolerance of
1e-12 m (no slower than 1e-9 here; its distances then match a brute-force reference to
~1e-14 m). ``computeDistances`` returns the index of the closest pair, so the minimum costs
one result read; all link distances (for the log) cost one read per pair (~0.1 µs each).
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from baornn_cli.geometry.engine import Engine
from baornn_cli.inputs.scene import Obstacle, Scene
from baornn_cli.robot.model import Robot

#: GJK stopping tolerance, absolute [m].
GJK_TOLERANCE = 1e-12


def _se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(np.array(T[:3, :3]), np.array(T[:3, 3]))


def _convex(points: np.ndarray) -> coal.ConvexBase:
    """A coal convex polytope: the hull of ``points`` [m], shape (N, 3), by coal's qhull."""
    vertices = coal.StdVec_Vec3s()
    for p in np.asarray(points, float):
        vertices.append(p)
    return coal.Convex.convexHull(vertices, True, "Qt")  # keep triangles: faces for GJK


def _obstacle_shape(o: Obstacle) -> coal.CollisionGeometry:
    """The exact coal shape of an obstacle, in its own frame."""
    if o.kind == "box":
        return coal.Box(*o.dims)
    if o.kind == "sphere":
        return coal.Sphere(o.dims[0])
    if o.kind == "capsule":
        return coal.Capsule(*o.dims)
    if o.kind == "cylinder":
        return coal.Cylinder(*o.dims)
    R, t = o.pose[:3, :3], o.pose[:3, 3]
    return _convex((np.asarray(o.core, float) - t) @ R)  # the hull, back in the obstacle frame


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

    def __init__(self, robot: Robot, scene: Scene) -> None:
        super().__init__(robot, scene)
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
                pin.GeometryObject(f"obstacle:{o.name}", 0, _se3(o.pose), _obstacle_shape(o))
            )
            for o in scene.obstacles
        ]
        pair_link = []
        for li, a in enumerate(links):
            for b in parts:
                geometry.addCollisionPair(pin.CollisionPair(a, b))
                pair_link.append(li)
        self.model, self.geometry = model, geometry
        self._data = model.createData()
        self._frames_oMf = [self._data.oMf[f] for f in frames]  # live proxies, as below
        self._gdata = pin.GeometryData(geometry)
        for req in self._gdata.distanceRequests:
            req.gjk_tolerance = GJK_TOLERANCE
            req.gjk_convergence_criterion_type = coal.GJKConvergenceCriterionType.Absolute
        # Proxies of each pair's result, held in a list: they stay live (each query updates
        # them in place), and reading them costs a tenth of indexing the bound vector.
        self._results = list(self._gdata.distanceResults)
        self._pair_link = pair_link
        self._n_parts = len(parts)
        self._starts = np.arange(self.n_links) * self._n_parts  # first pair of each link
        # A link on the base (pinocchio's universe) and a static obstacle never move: their
        # distance is computed once, here, and the pair is left out of every query (its
        # result keeps that value). ``_static`` is the smallest such (distance, link).
        self._static = (math.inf, -1)
        if pair_link:
            self._query(robot.home)
            base_links = {i for i, f in enumerate(robot.collision_frames.tolist()) if not joint[f]}
            for i, li in enumerate(pair_link):
                if li in base_links:
                    self._gdata.deactivateCollisionPair(i)
                    self._static = min(self._static, (self._results[i].min_distance, li))

    def _query(self, q: np.ndarray) -> int:
        """FK, placements and every pair's distance at ``q``; the closest pair's index."""
        return pin.computeDistances(self.model, self._data, self.geometry, self._gdata, q)

    def ee_position(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        pin.forwardKinematics(self.model, self._data, q)
        return pin.updateFramePlacement(self.model, self._data, self._ee).translation

    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, float, int]:  # noqa: D102
        # The hot path (three calls a control step): one C++ call and two reads.
        k = pin.computeDistances(self.model, self._data, self.geometry, self._gdata, q)
        x_ee = pin.updateFramePlacement(self.model, self._data, self._ee).translation
        if k < len(self._pair_link):  # else no moving pair: every pair is static
            d = self._results[k].min_distance
            if d <= self._static[0]:
                return x_ee, d, self._pair_link[k]
        return x_ee, *self._static

    def link_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        if not self._pair_link:
            return np.full(self.n_links, math.inf)
        self._query(q)
        d = np.array([r.min_distance for r in self._results])
        return d if self._n_parts == 1 else np.minimum.reduceat(d, self._starts)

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
