"""The objective with an orientation term: ``g = ||x_ref - f(q)|| + w_o theta + Lambda / d^beta``.

docs/method.md, "Orientation"; the tasks and angles are in :mod:`baornn_cli.control.tasks`.
The rotation of the end-effector frame comes out of the same engine query as its position
(:meth:`~baornn_cli.geometry.engine.Engine.evaluate_pose`), so a state costs one read more.
The orientation reference moves with time like the position reference; since the controller
interface passes positions only, the run loop gives the objective each step's orientation
reference first (:meth:`OrientedObjective.set_orientation`), and ``value`` / ``tracking``
measure against it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from baornn_cli.control.objective import Objective, ObjectiveParams, State
from baornn_cli.control.tasks import Task, axis_angle, rotation_angle
from baornn_cli.geometry.engine import Engine

__all__ = ["OrientedObjective", "make_objective"]

_IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


def make_objective(
    engine: Engine, params: ObjectiveParams, tasks: tuple[Task, ...] = ()
) -> Objective:
    """The run's objective: :class:`OrientedObjective` with an orientation task, else plain."""
    if any(t.oriented for t in tasks):
        return OrientedObjective(engine, params, tasks)
    return Objective(engine, params, tasks)


class OrientedObjective(Objective):
    """The objective of one end effector tracking a position and an orientation.

    Attributes:
        weight: ``w_o`` [m/rad].
        axis: The ``axis`` target's axis in the end-effector frame (three floats), or None
            for a full rotation target.
        reference: This step's orientation reference (:meth:`set_orientation`).
    """

    oriented = True

    def __init__(self, engine: Engine, params: ObjectiveParams, tasks: tuple[Task, ...]) -> None:
        super().__init__(engine, params, tasks)
        if len(tasks) != 1 or tasks[0].orientation is None:
            raise ValueError("OrientedObjective: one task with an orientation (got "
                             f"{len(tasks)} tasks)")  # fmt: skip
        task = tasks[0]
        o = task.orientation
        assert o is not None
        self.weight = task.orientation_weight
        self.axis: tuple[float, ...] | None = tuple(o.axis.tolist()) if o.axis is not None else None
        refs = task.orientation_references(np.zeros(1))
        self.reference: tuple[float, ...] = refs[0] if refs else _IDENTITY

    def set_orientation(self, reference: Sequence[float]) -> None:
        """Set this step's orientation reference (:meth:`Task.orientation_references`).

        Args:
            reference: A rotation (nine floats, row-major), or for an ``axis`` target the
                world direction (three floats).
        """
        self.reference = tuple(reference)

    def state(self, q: np.ndarray) -> State:
        """Evaluate configuration ``q`` (one engine query), with the end effector's rotation."""
        if not self._needs_distance:
            x_ee, R = self.engine.ee_pose(q)
            return State(q, x_ee, math.nan, -1, 0.0, True, math.inf, R)
        x_ee, R, d, link, d_self = self.engine.evaluate_pose(q)
        if self._Lambda > 0.0:
            penalty = self._Lambda / d**self._beta if d > 0.0 else math.inf
        else:
            penalty = 0.0
        feasible = (not self._constraint or d > self._dmin) and (
            not self._self or d_self > self._dself_min
        )
        return State(q, x_ee, d, link, penalty, feasible, d_self, R)

    def orientation_error(self, state: State) -> float:
        """``theta``: the angle between the reference and the end-effector frame [rad]."""
        assert state.R_ee is not None
        if self.axis is None:
            return rotation_angle(self.reference, state.R_ee)
        return axis_angle(state.R_ee, self.axis, self.reference)

    def tracking(self, state: State, x_ref: Sequence[float]) -> float:  # type: ignore[override]
        """Tracking term ``||x_ref - f(q)|| + w_o theta`` [m]."""
        return math.dist(x_ref, state.x_ee) + self.weight * self.orientation_error(state)

    def value(self, state: State, x_ref: Sequence[float]) -> float:
        """Objective ``g``: the tracking term plus the clearance penalty."""
        return self.tracking(state, x_ref) + state.penalty
