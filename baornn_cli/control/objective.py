"""The BAORNN objective (paper eqs. 11–13) and the distance constraints (eq. 12).

``g(q, x_ref) = ||x_ref - f(q)|| + Lambda / (min_i d_i(q))^beta``

docs/method.md: "Objective and constraint"; the contact (``d <= 0``) policy is item 2 of
"Decisions the paper leaves open".

A :class:`State` is what one engine query says about a configuration: the end effector, the
minimum link distance, its penalty and whether the constraints hold (``d_min > dmin``, and
with self-collision on ``d_self > dself_min``). It does not depend on the reference, so
re-evaluating ``g`` at an unchanged configuration against a moved reference needs only the
tracking term (:meth:`Objective.value` on the same state). It does depend on the obstacle
poses: in a scene that moves (:attr:`Objective.moving`) a state is valid only for the time
the engine was set to (``engine.set_time``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from baornn_cli.geometry.engine import Engine

if TYPE_CHECKING:
    from baornn_cli.control.tasks import Task


@dataclass(frozen=True, slots=True)
class ObjectiveParams:
    """Weights of the objective and the distance constraint.

    Attributes:
        Lambda: Weight of the clearance penalty; 0 switches avoidance off.
        beta: Exponent of the minimum distance in the penalty.
        dmin: Minimum admissible link–obstacle distance [m] (constraint 12).
        dmin_constraint: Whether configurations with ``min d <= dmin`` are infeasible.
        self_collision: Whether configurations with ``d_self <= dself_min`` are infeasible
            (the engine must have been made with its self pairs).
        dself_min: Minimum admissible distance between the self pairs' links [m].
    """

    Lambda: float
    beta: float
    dmin: float
    dmin_constraint: bool
    self_collision: bool = False
    dself_min: float = 0.005


class State(NamedTuple):
    """One configuration as the objective sees it.

    A named tuple, not a frozen dataclass: three are made per control step, and a tuple is
    made in a third of the time.

    Attributes:
        q: Joint positions [rad or m], shape (m,).
        x_ee: End-effector position [m], three floats (a tuple: the tracking term is then
            one ``math.dist``).
        min_distance: Minimum link–obstacle distance [m] (nan when the objective needs no
            distances: ``Lambda = 0`` without the constraint).
        closest_link: Collision-link index of that minimum, -1 if unknown.
        penalty: ``Lambda / min_distance**beta`` (inf in contact with ``Lambda > 0``).
        feasible: Whether the distance constraints hold.
        self_distance: Minimum distance over the self pairs [m] (+inf with self-collision
            off: no pairs).
        R_ee: End-effector rotation, nine floats, row-major, when a task tracks an
            orientation (:class:`~baornn_cli.control.oriented.OrientedObjective`); else None.
    """

    q: np.ndarray
    x_ee: tuple[float, ...]
    min_distance: float
    closest_link: int
    penalty: float
    feasible: bool
    self_distance: float = math.inf
    R_ee: tuple[float, ...] | None = None


#: ``State(*fields)`` without the Python frame of a named tuple's own ``__new__`` (~0.1 µs of
#: the ~1 µs a state costs beyond its engine query).
_new_state = partial(tuple.__new__, State)


class Objective:
    """The objective of one run: an engine, the weights and the tasks.

    This class is the position-only objective of one end effector (the paper's); a run
    with an orientation task uses its subclass
    :class:`~baornn_cli.control.oriented.OrientedObjective` (built by
    :func:`~baornn_cli.control.oriented.make_objective`).

    Attributes:
        engine: The geometry engine.
        params: Weights and constraint.
        tasks: What the tracking term sums (:class:`~baornn_cli.control.tasks.Task`; empty
            when built without: one position-only task of the robot's end effector).
        oriented: Whether a task tracks an orientation (then states carry ``R_ee``).
        lower: Lower joint limits, shape (m,).
        upper: Upper joint limits, shape (m,).
        moving: Whether the engine's obstacles move (a state is then valid for one time).
    """

    oriented = False

    def __init__(
        self, engine: Engine, params: ObjectiveParams, tasks: tuple[Task, ...] = ()
    ) -> None:
        self.engine = engine
        self.params = params
        self.tasks = tasks
        self.lower = engine.robot.lower
        self.upper = engine.robot.upper
        self.moving = engine.moving
        self._needs_distance = params.Lambda > 0.0 or params.dmin_constraint
        self._needs_distance |= params.self_collision
        self._Lambda, self._beta, self._dmin = params.Lambda, params.beta, params.dmin
        self._constraint = params.dmin_constraint
        self._self, self._dself_min = params.self_collision, params.dself_min

    def state(self, q: np.ndarray) -> State:
        """Evaluate configuration ``q`` (one engine query).

        Args:
            q: Joint positions, shape (m,); kept by reference (do not modify it later).
        """
        if not self._needs_distance:
            return State(q, tuple(self.engine.ee_position(q).tolist()), math.nan, -1, 0.0, True)
        x_ee, d, link, d_self = self.engine.evaluate(q)
        if self._Lambda > 0.0:
            penalty = self._Lambda / d**self._beta if d > 0.0 else math.inf
        else:
            penalty = 0.0
        feasible = (not self._constraint or d > self._dmin) and (
            not self._self or d_self > self._dself_min
        )
        return _new_state((q, x_ee, d, link, penalty, feasible, d_self, None))

    @staticmethod
    def position_error(state: State, x_ref: Sequence[float]) -> float:
        """Position error ``||x_ref - f(q)||`` [m] (what the log's ``error`` is).

        Args:
            state: The configuration's state.
            x_ref: Reference position [m], three floats.
        """
        return math.dist(x_ref, state.x_ee)

    @staticmethod
    def tracking(state: State, x_ref: Sequence[float]) -> float:
        """Tracking term ``||x_ref - f(q)||`` [m] (with orientation: plus ``w_o theta``).

        Args:
            state: The configuration's state.
            x_ref: Reference position [m], three floats (a list or tuple is fastest).
        """
        return math.dist(x_ref, state.x_ee)

    def value(self, state: State, x_ref: Sequence[float]) -> float:
        """Objective ``g`` of ``state`` against reference ``x_ref`` (eq. 13)."""
        return math.dist(x_ref, state.x_ee) + state.penalty
