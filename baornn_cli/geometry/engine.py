"""Geometry engines: the only way the objective, controllers, loop and ``inspect`` see the world.

For a configuration ``q`` an engine gives the end-effector position, every collision link's
distance to the obstacles (the minimum over obstacles and their convex parts; per obstacle in
:meth:`Engine.distance_table`), the distances of the self-collision pairs, the witness points
of a link's closest pair, frame poses (and as ``/tf`` carries them, :meth:`Engine.transforms`)
and point Jacobians. Obstacles are placed at the time
given to :meth:`Engine.set_time` (once per control step; nothing to do for a static scene).
Two engines implement it:

- ``coal`` (the default, :mod:`baornn_cli.geometry.coal_engine`): a pinocchio model of the compiled
  chain and coal shapes; one ``computeDistances`` call does FK and every link–obstacle pair
  in C++. Primitives are exact (cylinders too).
- ``fcl`` (:mod:`baornn_cli.geometry.fcl_engine`): our numpy FK and python-fcl, every answer
  certified (:mod:`baornn_cli.geometry.collision`). The original engine and the cross-check of the
  default; cylinders are a circumscribed 32-gon prism there (conservative).

Both build link hulls from the same points (:attr:`Robot.collision_links`), so their link
distances agree to rounding (tested). **Penetration**: a distance ``<= 0`` means contact
(minus the depth the engine's EPA estimates; never positive). An engine is built by name
with :func:`baornn_cli.geometry.engines.make_engine`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import ClassVar

import numpy as np

from baornn_cli.geometry.convex import convex_hull
from baornn_cli.geometry.self_pairs import adjacent_links, disabled_links
from baornn_cli.inputs.config import ENGINES
from baornn_cli.inputs.scene import Obstacle, Scene
from baornn_cli.robot.model import Robot

__all__ = [
    "ENGINES",
    "Engine",
    "adjacent_links",
    "obstacle_hull",
    "part_names",
    "pose_transforms",
    "rotation_quaternion",
]


def pose_transforms(poses: np.ndarray) -> np.ndarray:
    """Translation and unit quaternion of each pose, shape (N, 7): x, y, z, qx, qy, qz, qw.

    ``poses``: homogeneous transforms, shape (N, 4, 4). The quaternion by Shepperd's method
    (the largest of its four components first, so no division by a small number).
    """
    out = []
    for m in np.asarray(poses, dtype=float)[:, :3].tolist():  # rows 0-2 of each pose
        (m00, m01, m02, x), (m10, m11, m12, y), (m20, m21, m22, z) = m
        out.append((x, y, z, *rotation_quaternion((m00, m01, m02, m10, m11, m12, m20, m21, m22))))
    return np.array(out, dtype=float).reshape(-1, 7)


def rotation_quaternion(R: Sequence[float]) -> tuple[float, float, float, float]:
    """Unit quaternion ``(x, y, z, w)`` of a rotation given as nine floats, row-major.

    Shepperd's method (the largest of its four components first, so no division by a small
    number); plain floats, ~1 µs (scipy's ``Rotation`` costs ~20 µs for one).
    """
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = R
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return ((m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s)
    if m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        return (0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    if m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        return ((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
    return ((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)


def obstacle_hull(o: Obstacle, part: int = 0, pose: np.ndarray | None = None) -> np.ndarray:
    """World-frame vertices of one convex part of an obstacle as drawn by ``inspect`` [m], (V, 3).

    A polytope part's collision hull; for spheres and capsules the hull of their display mesh.

    Args:
        o: The obstacle.
        part: Index into ``o.parts``.
        pose: World pose of the obstacle frame, shape (4, 4); default ``o.pose`` (t = 0).
    """
    T = o.pose if pose is None else np.asarray(pose, float)
    if o.radius > 0:
        try:
            local = (np.asarray(o.vertices, float) - o.pose[:3, 3]) @ o.pose[:3, :3]
            pts = convex_hull(local).vertices
        except ValueError:  # no display mesh: show the core
            pts = np.asarray(o.parts[part], float)
    else:
        pts = convex_hull(o.parts[part]).vertices
    return pts @ T[:3, :3].T + T[:3, 3]


def part_names(scene: Scene) -> list[str]:
    """Name of every obstacle part: ``name`` for a one-part obstacle, else ``name#k``."""
    return [
        o.name if len(o.parts) == 1 else f"{o.name}#{k}"
        for o in scene.obstacles
        for k in range(len(o.parts))
    ]


class Engine(ABC):
    """Robot geometry against a scene (static or moving), queried by configuration.

    Kinematics (poses, Jacobians) come from the robot's compiled chain in both engines;
    subclasses answer the distance queries. Obstacles are at their poses at the time last
    given to :meth:`set_time` (t = 0 after construction).

    Attributes:
        robot: The robot (joints, limits, link names).
        scene: The obstacles.
        n_links: Number of collision links L (the order of every distance list).
        n_obstacles: Number of obstacles O.
        link_hulls: Hull vertices of each collision link, link frame [m], each (V, 3).
        part_obstacle: Obstacle index of each obstacle part, shape (J,) (parts obstacle-major).
        self_collision: Whether self pairs are evaluated.
        self_pairs: The self-collision pairs ``(a, b)`` of collision-link indices, ``a < b``:
            not adjacent (:func:`adjacent_links`) and apart (distance > 0) at
            ``robot.home``; empty when ``self_collision`` is off.
        time: The time of the obstacle poses [s].
        arm_pairs: The arm–arm pairs ``(a, b)`` of a composed robot
            (:mod:`baornn_cli.geometry.arm_pairs`); empty for one robot.
    """

    name: ClassVar[str]

    def __init__(self, robot: Robot, scene: Scene, self_collision: bool = False) -> None:
        self.robot = robot
        self.scene = scene
        self.n_links = len(robot.collision_links)
        self.n_obstacles = len(scene.obstacles)
        self.link_hulls = [link.hull for link in robot.collision_links]
        self._frames = np.asarray(robot.collision_frames, dtype=np.intp)
        self.part_obstacle = np.array(
            [i for i, o in enumerate(scene.obstacles) for _ in o.parts], dtype=np.intp
        )
        self._part_starts = np.searchsorted(self.part_obstacle, np.arange(self.n_obstacles))
        self.self_collision = bool(self_collision)
        self.self_pairs: list[tuple[int, int]] = []
        self.arm_pairs: list[tuple[int, int]] = []
        self.time = 0.0
        self._moving = [i for i, o in enumerate(scene.obstacles) if o.moving]
        # The obstacles' poses at t = 0, and the moving ones' placements at ``time``.
        self._poses0 = np.array([o.pose_at(0.0) for o in scene.obstacles], float).reshape(-1, 4, 4)
        self._placed: list[tuple[int, np.ndarray, np.ndarray]] = []

    def _candidate_self_pairs(self) -> list[tuple[int, int]]:
        """Non-adjacent collision-link pairs not disabled by an SRDF (before the home check)."""
        skip = adjacent_links(self.robot) | disabled_links(self.robot)
        n = self.n_links
        return [(a, b) for a in range(n) for b in range(a + 1, n) if (a, b) not in skip]

    @property
    def moving(self) -> bool:
        """Whether any obstacle moves (else :meth:`set_time` does nothing)."""
        return bool(self._moving)

    def set_time(self, t: float) -> None:
        """Place every moving obstacle at its pose at time ``t`` [s] (no-op for a static scene).

        Call once per control step, before its evaluations.
        """
        self.time = float(t)
        if self._moving:
            obstacles = self.scene.obstacles
            self._placed = [(i, *obstacles[i].motion.placement(t)) for i in self._moving]  # type: ignore[union-attr]
            self._place(self._placed)

    def _place(self, placed: list[tuple[int, np.ndarray, np.ndarray]]) -> None:  # noqa: B027
        """Move each obstacle ``i`` of ``(i, R, p)`` to rotation ``R`` and origin ``p`` [m].

        Subclasses update their geometry; ``R`` is (3, 3), ``p`` (3,).
        """

    def forget(self) -> None:  # noqa: B027
        """Forget the last query, so that the next one at any ``q`` is computed afresh.

        Results are the same either way; a benchmark of a loop without reuse calls this.
        """

    def obstacle_poses(self) -> np.ndarray:
        """World pose of every obstacle frame at :attr:`time`, shape (O, 4, 4)."""
        poses = self._poses0.copy()
        for i, R, p in self._placed:
            poses[i, :3, :3], poses[i, :3, 3] = R, p
        return poses

    @abstractmethod
    def ee_position(self, q: np.ndarray) -> np.ndarray:
        """End-effector position [m], shape (3,), for joint values ``q``, shape (m,)."""

    @abstractmethod
    def evaluate(self, q: np.ndarray) -> tuple[tuple[float, ...], float, int, float]:
        """End effector, minimum link–obstacle distance and minimum self distance in one query.

        Args:
            q: Joint values [rad or m], shape (m,).

        Returns:
            ``(x_ee, d_min, link, d_self)``: end-effector position [m] as three floats (what
            the objective's tracking term takes), the smallest
            distance between a collision link and an obstacle part [m], its link index
            (``(inf, -1)`` without obstacles or links), and the smallest distance over
            :attr:`self_pairs` [m] (``inf`` when self-collision is off or there are no pairs).
        """

    def arm_distance(self, q: np.ndarray) -> float:
        """Minimum distance over :attr:`arm_pairs` at ``q`` [m] (+inf without pairs)."""
        return math.inf

    def arm_distances(self, q: np.ndarray) -> np.ndarray:
        """Distance of each arm–arm pair (:attr:`arm_pairs` order) [m], shape (P,)."""
        return np.zeros(0)

    @abstractmethod
    def distance_table(self, q: np.ndarray) -> np.ndarray:
        """Distance of every collision link to every obstacle [m], shape (L, O).

        Entry ``[l, o]`` is the minimum over obstacle o's parts.
        """

    def link_distances(self, q: np.ndarray) -> np.ndarray:
        """Distance of every collision link to its nearest obstacle part [m], shape (L,).

        +inf everywhere for an empty scene.
        """
        if not self.n_obstacles:
            return np.full(self.n_links, np.inf)
        return self.distance_table(q).min(axis=1)

    def obstacle_distances(self, q: np.ndarray) -> np.ndarray:
        """Distance of every obstacle to its nearest collision link [m], shape (O,).

        +inf everywhere without collision links.
        """
        if not self.n_links:
            return np.full(self.n_obstacles, np.inf)
        return self.distance_table(q).min(axis=0)

    @abstractmethod
    def self_distances(self, q: np.ndarray) -> np.ndarray:
        """Distance of each self pair (:attr:`self_pairs` order) [m], shape (P,)."""

    @abstractmethod
    def closest_points(self, q: np.ndarray, link: int) -> tuple[np.ndarray, np.ndarray, float]:
        """Witness points of ``link``'s closest obstacle pair, world frame.

        Returns:
            ``(p_link (3,), p_obstacle (3,), d)`` [m]; NaN points and +inf without obstacles.
        """

    def poses(self, q: np.ndarray) -> np.ndarray:
        """World pose of every robot frame (``robot.frame_names``), shape (F, 4, 4)."""
        return self.robot.chain.fk(q)

    def transforms(self, q: np.ndarray) -> np.ndarray:
        """:meth:`poses` as ``/tf`` carries them, shape (F, 7): see :func:`pose_transforms`."""
        return pose_transforms(self.poses(q))

    def ee_jacobian(self, q: np.ndarray, poses: np.ndarray | None = None) -> np.ndarray:
        """Position Jacobian of the end effector, d x_ee / d q, shape (3, m).

        Args:
            q: Joint values, shape (m,).
            poses: :meth:`poses` of ``q`` if already known (saves an FK), shape (F, 4, 4).
        """
        r = self.robot
        P = self.poses(q) if poses is None else poses
        return r.point_jacobian(q, r.ee_frame, P[r.ee_frame, :3, 3], poses=P)

    def ee_angular_jacobian(self, q: np.ndarray, poses: np.ndarray | None = None) -> np.ndarray:
        """Angular Jacobian of the end-effector frame (world frame), shape (3, m).

        Args:
            q: Joint values, shape (m,).
            poses: :meth:`poses` of ``q`` if already known (saves an FK), shape (F, 4, 4).
        """
        P = self.poses(q) if poses is None else poses
        return self.robot.chain.angular_jacobian(P, self.robot.ee_frame)

    def ee_pose(self, q: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """End-effector position [m] (three floats) and rotation (nine floats, row-major)."""
        T = self.robot.chain.fk(q)[self.robot.ee_frame]
        return tuple(T[:3, 3].tolist()), tuple(T[:3, :3].ravel().tolist())

    def evaluate_pose(
        self, q: np.ndarray
    ) -> tuple[tuple[float, ...], tuple[float, ...], float, int, float]:
        """:meth:`evaluate` and the end-effector rotation: ``(x_ee, R_ee, d_min, link, d_self)``.

        ``R_ee``: the end-effector frame's world rotation, nine floats, row-major.
        """
        x_ee, d, link, d_self = self.evaluate(q)
        return x_ee, self.ee_pose(q)[1], d, link, d_self

    def link_point_jacobian(
        self, q: np.ndarray, link: int, p_world: np.ndarray, poses: np.ndarray | None = None
    ) -> np.ndarray:
        """Position Jacobian of a point moving with collision link ``link``, shape (3, m).

        Args:
            q: Joint values, shape (m,).
            link: Collision-link index.
            p_world: The point's world position at ``q`` [m], shape (3,).
            poses: :meth:`poses` of ``q`` if already known (saves an FK), shape (F, 4, 4).
        """
        return self.robot.point_jacobian(q, int(self._frames[link]), p_world, poses=poses)

    def obstacle_hulls(self) -> list[np.ndarray]:
        """World-frame hull vertices of each obstacle part at :attr:`time` [m], each (V, 3).

        One entry per convex part, obstacle-major (see :func:`obstacle_hull`); named by
        :meth:`obstacle_hull_names`.
        """
        poses = self.obstacle_poses()
        return [
            obstacle_hull(o, k, poses[i])
            for i, o in enumerate(self.scene.obstacles)
            for k in range(len(o.parts))
        ]

    def obstacle_hull_names(self) -> list[str]:
        """Name of each :meth:`obstacle_hulls` entry: ``name``, or ``name#k`` for part k."""
        return part_names(self.scene)
