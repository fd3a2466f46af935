"""The certified python-fcl engine (``--engine fcl``): our numpy FK and certified distances.

Every distance comes from :class:`~baornn_cli.geometry.collision.CollisionWorld` (python-fcl's GJK,
certified by a separating slab, recomputed in numpy where the certificate fails), after one
FK of the compiled chain (:mod:`baornn_cli.robot.kinematics`). The minimum over links skips links
whose bounding-capsule lower bound cannot win. Cylinders are the scene's circumscribed 32-gon
prism here (distances at most ``radius * (1/cos(pi/32) - 1)`` too small). Moving obstacles
are re-placed by :meth:`FclEngine.set_time`; the self-pair minimum skips pairs whose
bounding-capsule lower bound cannot win.
"""

from __future__ import annotations

import math

import numpy as np

from baornn_cli.geometry.collision import CollisionWorld
from baornn_cli.geometry.engine import Engine
from baornn_cli.inputs.scene import Scene
from baornn_cli.robot.model import Robot


class FclEngine(Engine):
    """Distances by certified python-fcl queries on our compiled FK."""

    name = "fcl"

    def __init__(self, robot: Robot, scene: Scene, self_collision: bool = False) -> None:
        super().__init__(robot, scene, self_collision)
        self.world = CollisionWorld(self.link_hulls, scene)
        if self_collision:
            candidates = self._candidate_self_pairs()
            if candidates:
                T = self._links(robot.home)[0]
                d = self.world.self_distances(T, candidates)
                kept = zip(candidates, d.tolist(), strict=True)
                self.self_pairs = [p for p, di in kept if di > 0]

    def _place(self, placed: list[tuple[int, np.ndarray, np.ndarray]]) -> None:
        for i, R, p in placed:
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R, p
            self.world.set_pose(i, T)

    def _links(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        P = self.robot.chain.fk(q)
        return P[self._frames], P[self.robot.ee_frame, :3, 3].copy()

    def ee_position(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self._links(q)[1]

    def evaluate(self, q: np.ndarray) -> tuple[tuple[float, ...], float, int, float]:  # noqa: D102
        T, x_ee = self._links(q)
        d, link = self.world.min_distance(T)
        d_self = self.world.self_min_distance(T, self.self_pairs) if self.self_pairs else math.inf
        return tuple(x_ee.tolist()), d, link, d_self

    def distance_table(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        d = self.world.part_distances(self._links(q)[0])
        if d.shape[1] == self.n_obstacles or not d.size:
            return d.reshape(self.n_links, self.n_obstacles)
        return np.minimum.reduceat(d, self._part_starts, axis=1)

    def link_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.world.link_distances(self._links(q)[0])

    def self_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        if not self.self_pairs:
            return np.zeros(0)
        return self.world.self_distances(self._links(q)[0], self.self_pairs)

    def closest_points(  # noqa: D102
        self, q: np.ndarray, link: int
    ) -> tuple[np.ndarray, np.ndarray, float]:
        return self.world.closest_points(self._links(q)[0], link)
