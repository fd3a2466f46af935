"""The BAORNN objective (paper eqs. 11–13) and the geometry it needs, cached per configuration.

``g(q, x_ref) = ||x_ref - f(q)|| + Lambda / (min_i d_i(q))^beta``

Distances depend only on the configuration (obstacles are static), so the geometric part of an
evaluation is computed once per distinct ``q`` and kept in a small cache; re-evaluating ``g`` for
an unchanged ``q`` against a moved reference costs only the tracking term.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from baornn_cli.collision import CollisionWorld
from baornn_cli.robot import Robot


@dataclass(frozen=True, slots=True)
class ObjectiveParams:
    """Weights of the objective and the distance constraint.

    Attributes:
        Lambda: Weight of the clearance penalty; 0 switches avoidance off.
        beta: Exponent of the minimum distance in the penalty.
        dmin: Minimum admissible link–obstacle distance [m] (constraint 12).
        dmin_constraint: Whether configurations with ``min d <= dmin`` are infeasible.
    """

    Lambda: float
    beta: float
    dmin: float
    dmin_constraint: bool


@dataclass(slots=True)
class State:
    """Geometry of one configuration: what the objective and the log need.

    Attributes:
        q: Joint positions [rad or m], shape (m,).
        poses: World poses of every robot frame, shape (F, 4, 4).
        x_ee: End-effector position [m], shape (3,).
        min_distance: Exact minimum link–obstacle distance [m] (nan if not needed).
        closest_link: Index (in collision-link order) of the closest link, -1 if unknown.
        penalty: ``Lambda / min_distance**beta`` (inf in contact with Lambda > 0).
        feasible: Whether the distance constraint holds.
        link_distances: Exact per-link distances [m], filled on demand.
    """

    q: np.ndarray
    poses: np.ndarray
    x_ee: np.ndarray
    min_distance: float
    closest_link: int
    penalty: float
    feasible: bool
    link_distances: np.ndarray | None = field(default=None)


class Objective:
    """Objective of the BAORNN optimisation over one robot and one collision world."""

    _CACHE_SIZE = 8

    def __init__(self, robot: Robot, world: CollisionWorld, params: ObjectiveParams) -> None:
        """Bind the objective to a robot, a world and weights.

        Args:
            robot: Kinematic model (fast FK).
            world: Collision world whose links follow ``robot.collision_links``.
            params: Weights and constraint.
        """
        self.robot = robot
        self.world = world
        self.params = params
        self._frames = np.asarray(robot.collision_frames, dtype=np.intp)
        self._needs_distance = params.Lambda > 0.0 or params.dmin_constraint
        self._cache: dict[bytes, State] = {}

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits, shape (m,)."""
        return self.robot.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits, shape (m,)."""
        return self.robot.upper

    def _geometry(self, q: np.ndarray, poses: np.ndarray, x_ee: np.ndarray) -> State:
        p = self.params
        if self._needs_distance and self.world.n_links:
            d, link = self.world.min_distance(poses[self._frames])
        else:
            d, link = math.nan, -1
        if p.Lambda > 0.0:
            penalty = p.Lambda / d**p.beta if d > 0.0 else math.inf
        else:
            penalty = 0.0
        feasible = not p.dmin_constraint or d > p.dmin
        return State(q, poses, x_ee, float(d), int(link), float(penalty), bool(feasible))

    def _remember(self, key: bytes, state: State) -> State:
        if len(self._cache) >= self._CACHE_SIZE:
            self._cache.pop(next(iter(self._cache)))
        self._cache[key] = state
        return state

    def state(self, q: np.ndarray) -> State:
        """Return the geometry of configuration ``q`` (cached by value).

        Args:
            q: Joint positions, shape (m,).
        """
        key = q.tobytes()
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        poses, x_ee = self.robot.fk(q)
        return self._remember(key, self._geometry(q.copy(), poses, x_ee))

    def states(self, Q: np.ndarray) -> list[State]:
        """Return the geometry of several configurations, with one batched FK.

        Args:
            Q: Joint positions, shape (N, m).
        """
        out: list[State | None] = [self._cache.get(q.tobytes()) for q in Q]
        missing = [i for i, s in enumerate(out) if s is None]
        if missing:
            poses, x_ee = self.robot.fk_batch(Q[missing])
            for j, i in enumerate(missing):
                q = Q[i].copy()
                out[i] = self._remember(q.tobytes(), self._geometry(q, poses[j], x_ee[j]))
        return out  # type: ignore[return-value]

    @staticmethod
    def tracking(state: State, x_ref: np.ndarray) -> float:
        """Tracking term ``||x_ref - f(q)||`` [m]."""
        e = x_ref - state.x_ee
        return math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])

    def value(self, state: State, x_ref: np.ndarray) -> float:
        """Objective ``g`` of ``state`` against reference ``x_ref`` (eq. 13)."""
        return self.tracking(state, x_ref) + state.penalty

    def link_distances(self, state: State) -> np.ndarray:
        """Exact per-link distances of ``state`` [m], shape (L,), computed once per state."""
        if state.link_distances is None:
            if self.world.n_links:
                state.link_distances = self.world.link_distances(state.poses[self._frames])
            else:
                state.link_distances = np.zeros(0)
        return state.link_distances

    def exact_min_distance(self, state: State) -> tuple[float, int]:
        """Exact minimum distance and closest link of ``state``, even where control skips it."""
        if not math.isnan(state.min_distance):
            return state.min_distance, state.closest_link
        d = self.link_distances(state)
        if d.size == 0:
            return math.inf, -1
        i = int(np.argmin(d))
        return float(d[i]), i
