"""The certified python-fcl engine (``--engine fcl``): our numpy FK and certified distances.

Every distance comes from :class:`~baornn_cli.geometry.collision.CollisionWorld` (python-fcl's GJK,
certified by a separating slab, recomputed in numpy where the certificate fails), after one
FK of the compiled chain (:mod:`baornn_cli.robot.kinematics`). The minimum over links skips links
whose bounding-capsule lower bound cannot win. Cylinders are the scene's circumscribed 32-gon
prism here (distances at most ``radius * (1/cos(pi/32) - 1)`` too small).
"""

from __future__ import annotations

import numpy as np

from baornn_cli.geometry.collision import CollisionWorld
from baornn_cli.geometry.engine import Engine
from baornn_cli.inputs.scene import Scene
from baornn_cli.robot.model import Robot


class FclEngine(Engine):
    """Distances by certified python-fcl queries on our compiled FK."""

    name = "fcl"

    def __init__(self, robot: Robot, scene: Scene) -> None:
        super().__init__(robot, scene)
        self.world = CollisionWorld(self.link_hulls, scene)

    def _links(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        P = self.robot.chain.fk(q)
        return P[self._frames], P[self.robot.ee_frame, :3, 3].copy()

    def ee_position(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self._links(q)[1]

    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, float, int]:  # noqa: D102
        T, x_ee = self._links(q)
        d, link = self.world.min_distance(T)
        return x_ee, d, link

    def link_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.world.link_distances(self._links(q)[0])

    def closest_points(  # noqa: D102
        self, q: np.ndarray, link: int
    ) -> tuple[np.ndarray, np.ndarray, float]:
        return self.world.closest_points(self._links(q)[0], link)
