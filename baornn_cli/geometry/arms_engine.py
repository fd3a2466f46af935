"""Engines for a composed robot: several end effectors and the arm–arm pairs.

:class:`ArmsCoalEngine` and :class:`ArmsFclEngine` are the coal and fcl engines plus the
arm–arm pairs (:func:`~baornn_cli.geometry.arm_pairs.arm_pairs`) and every task's end
effector. :meth:`evaluate` returns the end effectors as ``3 T`` floats (task after task)
and, as the minimum distance, the smaller of the link–obstacle and the arm–arm minimum
(the objective's ``d``: its penalty and ``d > d_min`` see both kinds of pairs);
:meth:`arm_distance` is the arm–arm minimum alone (the log's ``arm_distance``).

The coal engine keeps the arm pairs in a geometry model of their own (the link hulls
again, on the same pinocchio joints, and a point at each end effector): one
``updateGeometryPlacements`` after the link–obstacle query places them, and
:class:`~baornn_cli.geometry.arm_pairs.BoundedMinimum` computes only the pairs that could
be the closest. The link–obstacle engine underneath is unchanged.
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from baornn_cli.geometry.arm_pairs import BoundedMinimum, arm_pairs
from baornn_cli.geometry.coal_engine import CoalEngine
from baornn_cli.geometry.coal_model import build_model, convex, geometry_data
from baornn_cli.geometry.fcl_engine import FclEngine
from baornn_cli.inputs.scene import Scene
from baornn_cli.robot.model import Robot

__all__ = ["ArmsCoalEngine", "ArmsFclEngine", "ee_frames"]


def ee_frames(robot: Robot) -> list[int]:
    """Frame index of every task's end effector (``robot.ee_frame`` alone for one task)."""
    return list(robot.ee_frames) or [robot.ee_frame]


class ArmsCoalEngine(CoalEngine):
    """The coal engine with arm–arm pairs and several end effectors (see module doc)."""

    def __init__(self, robot: Robot, scene: Scene, self_collision: bool = False) -> None:
        super().__init__(robot, scene, self_collision)
        self.arm_pairs = arm_pairs(robot)
        self._build_arms(robot)
        if not robot.parts and self.arm_pairs:  # arms of one URDF: touching at home is left out
            d = self.arm_distances(robot.home)
            self.arm_pairs = [p for p, di in zip(self.arm_pairs, d.tolist(), strict=True) if di > 0]
            self._build_arms(robot)

    def _build_arms(self, robot: Robot) -> None:
        """The geometry model of the arm pairs and the end effectors (see module doc)."""
        _, joint, placement = build_model(robot)  # the same joints as self.model's
        geom = pin.GeometryModel()
        used = sorted({i for p in self.arm_pairs for i in p})
        obj = {
            i: geom.addGeometryObject(
                pin.GeometryObject(
                    f"link:{robot.collision_links[i].name}",
                    joint[f := int(robot.collision_frames[i])],
                    placement[f],
                    convex(robot.collision_links[i].hull),
                )
            )
            for i in used
        }
        ees = [
            geom.addGeometryObject(
                pin.GeometryObject(f"ee:{k}", joint[f], placement[f], coal.Sphere(0))
            )
            for k, f in enumerate(ee_frames(robot))
        ]
        for a, b in self.arm_pairs:
            geom.addCollisionPair(pin.CollisionPair(obj[a], obj[b]))
        self._arm_geom, self._arm_data = geom, geometry_data(geom)
        self._arm_ee = [self._arm_data.oMg[g].translation for g in ees]  # live views
        self._arm_bound = BoundedMinimum(robot, self.arm_pairs, self._arm_one, self._arm_every)
        self._arm_q: bytes | None = None
        self._arm_exact: tuple[bytes | None, float] = (None, math.inf)  # (q, its minimum)

    def _arm_one(self, p: int) -> float:
        return float(pin.computeDistance(self._arm_geom, self._arm_data, p).min_distance)

    def _arm_every(self) -> np.ndarray:
        pin.computeDistances(self._arm_geom, self._arm_data)
        return np.array([r.min_distance for r in self._arm_data.distanceResults])

    def _arm_place(self, q: np.ndarray) -> None:
        qb = q.tobytes()
        if qb != self._arm_q:  # FK and placements of the arm model at q
            pin.updateGeometryPlacements(self.model, self._data, self._arm_geom, self._arm_data, q)
            self._arm_q = qb

    def forget(self) -> None:  # noqa: D102
        super().forget()
        self._arm_q, self._arm_exact = None, (None, math.inf)

    def arm_minimum(self, q: np.ndarray) -> tuple[float, int]:
        """The arm–arm minimum distance at ``q`` [m] and its pair (index into ``arm_pairs``)."""
        self._arm_place(q)
        return self._arm_bound.minimum(q)

    def arm_distance(self, q: np.ndarray) -> float:
        """The arm–arm minimum distance at ``q`` [m] (+inf without pairs).

        Read from the last :meth:`evaluate` when that was at ``q`` and found it (the arms
        closer than the obstacles): the accepted candidate's, in the run loop. ``q`` becomes
        the reference of the pairs' bounds (the run loop asks at each configuration it
        passes through).
        """
        if self._arm_exact[0] == q.tobytes():
            d = self._arm_exact[1]
        else:
            d = self.arm_minimum(q)[0]
        self._arm_bound.rebase(q)  # the run passes here: the bounds' reference
        return d

    def arm_distances(self, q: np.ndarray) -> np.ndarray:
        """Every arm–arm pair's distance at ``q`` [m], shape (P,) (``arm_pairs`` order)."""
        self._arm_place(q)
        return self._arm_every()

    def ee_positions(self, q: np.ndarray) -> np.ndarray:
        """Every task's end-effector position at ``q`` [m], shape (T, 3)."""
        self._arm_place(q)
        return np.array([np.array(v) for v in self._arm_ee])

    def ee_position(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.ee_positions(q).reshape(-1)

    def evaluate(self, q: np.ndarray) -> tuple[tuple[float, ...], float, int, float]:  # noqa: D102
        _, d, link, d_self = super().evaluate(q)
        self._arm_place(q)
        d_arm, p = self._arm_bound.minimum(q, d)  # only pairs that could come closer than d
        x_ee = tuple(v for x in self._arm_ee for v in x.tolist())
        if p >= 0:  # found: the arms are closer than the obstacles
            self._arm_exact = (self._arm_q, d_arm)
            return x_ee, d_arm, self.arm_pairs[p][0], d_self
        return x_ee, d, link, d_self


class ArmsFclEngine(FclEngine):
    """The certified fcl engine with arm–arm pairs and several end effectors."""

    def __init__(self, robot: Robot, scene: Scene, self_collision: bool = False) -> None:
        super().__init__(robot, scene, self_collision)
        self.arm_pairs = arm_pairs(robot)
        self._ees = ee_frames(robot)
        if not robot.parts and self.arm_pairs:  # arms of one URDF: touching at home is left out
            d = self.arm_distances(robot.home)
            self.arm_pairs = [p for p, di in zip(self.arm_pairs, d.tolist(), strict=True) if di > 0]

    def _posed(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        P = self.robot.chain.fk(q)
        return P[self._frames], P[self._ees, :3, 3]

    def arm_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.world.self_distances(self._posed(q)[0], self.arm_pairs)

    def arm_distance(self, q: np.ndarray) -> float:  # noqa: D102
        if not self.arm_pairs:
            return math.inf
        return self.world.self_min_distance(self._posed(q)[0], self.arm_pairs)

    def ee_positions(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self._posed(q)[1]

    def ee_position(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.ee_positions(q).reshape(-1)

    def evaluate(self, q: np.ndarray) -> tuple[tuple[float, ...], float, int, float]:  # noqa: D102
        _, d, link, d_self = super().evaluate(q)
        T, x = self._posed(q)
        x_ee = tuple(x.reshape(-1).tolist())
        if self.arm_pairs:
            D = self.world.self_distances(T, self.arm_pairs)
            p = int(np.argmin(D))
            if D[p] < d:
                return x_ee, float(D[p]), self.arm_pairs[p][0], d_self
        return x_ee, d, link, d_self
