"""Geometry engines: the only way the objective, controllers, loop and ``inspect`` see the world.

For a configuration ``q`` an engine gives the end-effector position, every collision link's
distance to the obstacles (the minimum over obstacles and their parts), the witness points of
a link's closest pair, frame poses and point Jacobians. Two engines implement it:

- ``coal`` (the default, :mod:`baornn_cli.geometry.coal_engine`): a pinocchio model of the compiled
  chain and coal shapes; one ``computeDistances`` call does FK and every link–obstacle pair
  in C++. Primitives are exact (cylinders too).
- ``fcl`` (:mod:`baornn_cli.geometry.fcl_engine`): our numpy FK and python-fcl, every answer
  certified (:mod:`baornn_cli.geometry.collision`). The original engine and the cross-check of the
  default; cylinders are a circumscribed 32-gon prism there (conservative).

Both build link hulls from the same points (:attr:`Robot.collision_links`), so their link
distances agree to rounding (tested). **Penetration**: a distance ``<= 0`` means contact
(minus the depth the engine's EPA estimates; never positive).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from baornn_cli.errors import ConfigError
from baornn_cli.geometry.convex import convex_hull
from baornn_cli.inputs.config import ENGINES
from baornn_cli.inputs.scene import Obstacle, Scene
from baornn_cli.robot.model import Robot

__all__ = ["ENGINES", "Engine", "make_engine", "obstacle_hull"]


def obstacle_hull(o: Obstacle) -> np.ndarray:
    """World-frame vertices of an obstacle's hull as drawn by ``inspect`` [m], shape (V, 3).

    A polytope's collision hull; for spheres and capsules the hull of their display mesh.
    """
    if o.radius > 0:
        try:
            return convex_hull(o.vertices).vertices
        except ValueError:  # no display mesh: show the core
            return np.asarray(o.core, float)
    return convex_hull(o.core).vertices


class Engine(ABC):
    """Robot geometry against a static scene, queried by configuration.

    Kinematics (poses, Jacobians) come from the robot's compiled chain in both engines;
    subclasses answer the distance queries.

    Attributes:
        robot: The robot (joints, limits, link names).
        scene: The obstacles.
        n_links: Number of collision links L (the order of every distance list).
        link_hulls: Hull vertices of each collision link, link frame [m], each (V, 3).
    """

    name: ClassVar[str]

    def __init__(self, robot: Robot, scene: Scene) -> None:
        self.robot = robot
        self.scene = scene
        self.n_links = len(robot.collision_links)
        self.link_hulls = [link.hull for link in robot.collision_links]
        self._frames = np.asarray(robot.collision_frames, dtype=np.intp)

    @abstractmethod
    def ee_position(self, q: np.ndarray) -> np.ndarray:
        """End-effector position [m], shape (3,), for joint values ``q``, shape (m,)."""

    @abstractmethod
    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, float, int]:
        """End effector and minimum link distance in one query.

        Args:
            q: Joint values [rad or m], shape (m,).

        Returns:
            ``(x_ee (3,), d_min, link)``: end-effector position [m], the smallest link
            distance [m] and its link index; ``(x_ee, inf, -1)`` without obstacles or links.
        """

    @abstractmethod
    def link_distances(self, q: np.ndarray) -> np.ndarray:
        """Distance of every collision link to its nearest obstacle part [m], shape (L,).

        +inf everywhere for an empty scene.
        """

    @abstractmethod
    def closest_points(self, q: np.ndarray, link: int) -> tuple[np.ndarray, np.ndarray, float]:
        """Witness points of ``link``'s closest obstacle pair, world frame.

        Returns:
            ``(p_link (3,), p_obstacle (3,), d)`` [m]; NaN points and +inf without obstacles.
        """

    def poses(self, q: np.ndarray) -> np.ndarray:
        """World pose of every robot frame (``robot.frame_names``), shape (F, 4, 4)."""
        return self.robot.chain.fk(q)

    def ee_jacobian(self, q: np.ndarray, poses: np.ndarray | None = None) -> np.ndarray:
        """Position Jacobian of the end effector, d x_ee / d q, shape (3, m).

        Args:
            q: Joint values, shape (m,).
            poses: :meth:`poses` of ``q`` if already known (saves an FK), shape (F, 4, 4).
        """
        r = self.robot
        P = self.poses(q) if poses is None else poses
        return r.point_jacobian(q, r.ee_frame, P[r.ee_frame, :3, 3], poses=P)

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
        """World-frame hull vertices of each obstacle [m] (see :func:`obstacle_hull`)."""
        return [obstacle_hull(o) for o in self.scene.obstacles]


def make_engine(name: str, robot: Robot, scene: Scene) -> Engine:
    """Build engine ``name`` (one of :data:`ENGINES`) for a robot and scene.

    Raises:
        ConfigError: Unknown engine name.
    """
    if name == "coal":
        from baornn_cli.geometry.coal_engine import CoalEngine

        return CoalEngine(robot, scene)
    if name == "fcl":
        from baornn_cli.geometry.fcl_engine import FclEngine

        return FclEngine(robot, scene)
    raise ConfigError(f"engine: unknown {name!r} (allowed: {', '.join(ENGINES)})")
