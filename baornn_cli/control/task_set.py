"""Several tasks at once: their paths sampled together and the objective that sums them.

With several tasks ``g = Σ_j ||x_ref,j − f_j(q)|| + Λ / d^β`` (docs/method.md, "Two arms"),
``d`` the minimum over the link–obstacle and the arm–arm pairs. A configuration's state
carries every end effector (``3 T`` floats, task after task, from the engine) and a
reference is ``3 T`` floats too (:class:`TaskPaths` samples every task's path at once), so
the controllers, which see only an objective, need no change. One task is the run as
before (:class:`~baornn_cli.control.objective.Objective` itself).

Several tasks are position-only here (:class:`~baornn_cli.control.tasks.Task` without an
orientation): an oriented task's term would add to its own summand.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baornn_cli.control.objective import Objective, ObjectiveParams, State
from baornn_cli.control.tasks import Task
from baornn_cli.geometry.engine import Engine
from baornn_cli.inputs.trajectory import Trajectory

__all__ = ["TaskObjective", "TaskPaths", "in_frame", "task_errors"]


@dataclass(frozen=True, slots=True)
class _Placed:
    """A curve moved by a rigid transform ``T`` (shape (4, 4)): ``R x(t) + p``."""

    curve: object
    T: np.ndarray

    def position(self, t: np.ndarray) -> np.ndarray:
        return self.curve.position(t) @ self.T[:3, :3].T + self.T[:3, 3]  # type: ignore[attr-defined]

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.curve.velocity(t) @ self.T[:3, :3].T  # type: ignore[attr-defined]


def in_frame(traj: Trajectory, T: np.ndarray, label: str) -> Trajectory:
    """``traj`` given in a frame at world pose ``T`` (4, 4), as a world-frame path.

    ``label`` names the frame in the path's name (``circle@right``).
    """
    if np.allclose(T, np.eye(4), rtol=0, atol=0):
        return traj
    return dataclasses.replace(traj, curve=_Placed(traj.curve, np.array(T, float)),
                               name=f"{traj.name}@{label}")  # fmt: skip


class TaskPaths:
    """Every task's path sampled at once: positions of shape S + (3 T,), task after task.

    Quacks like a :class:`~baornn_cli.inputs.trajectory.Trajectory` where the run loop and
    the recorder use one (``sample``, ``velocity``, ``duration``, ``name``, ``source``).

    Args:
        tasks: The tasks (at least one).
    """

    def __init__(self, tasks: Sequence[Task]) -> None:
        self.tasks = tuple(tasks)
        trajs = [t.trajectory for t in self.tasks]
        self.duration = max(tr.duration for tr in trajs)
        self.name = " + ".join(tr.name for tr in trajs)
        self.kind = "tasks"
        self.source: Path | None = trajs[0].source
        self.sources = [tr.source for tr in trajs]
        self.knots = np.unique(np.concatenate([tr.knots for tr in trajs]))

    @property
    def label(self) -> str:
        """The paths in messages."""
        return " + ".join(t.trajectory.label for t in self.tasks)

    def sample(self, t: np.ndarray | float) -> np.ndarray:
        """Every task's reference position at ``t`` [s], shape S + (3 T,) [m]."""
        return np.concatenate([k.trajectory.sample(t) for k in self.tasks], axis=-1)

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        """Every task's reference velocity at ``t`` [s], shape S + (3 T,) [m/s]."""
        return np.concatenate([k.trajectory.velocity(t) for k in self.tasks], axis=-1)

    def x_ref(self, t: float) -> np.ndarray:
        """:meth:`sample` at one time, shape (3 T,)."""
        return self.sample(float(t))


def task_errors(x_ref: Sequence[float], x_ee: Sequence[float]) -> list[float]:
    """Each task's tracking error ``||x_ref,j − f_j(q)||`` [m] from ``3 T`` floats each."""
    return [math.dist(x_ref[i : i + 3], x_ee[i : i + 3]) for i in range(0, len(x_ee), 3)]


class TaskObjective(Objective):
    """The objective of several tasks: the sum of their tracking terms plus the penalty."""

    def __init__(
        self, engine: Engine, params: ObjectiveParams, tasks: tuple[Task, ...] = ()
    ) -> None:
        super().__init__(engine, params, tasks)
        self._slices = [slice(i, i + 3) for i in range(0, 3 * len(tasks), 3)]  # task j's floats

    # Methods, not the base's static ones: they read the tasks' slices of this objective.
    def tracking(self, state: State, x_ref: Sequence[float]) -> float:  # type: ignore[override]
        """``Σ_j ||x_ref,j − f_j(q)||`` [m] (``x_ref``: ``3 T`` floats)."""
        x, s = state.x_ee, 0.0
        for j in self._slices:  # a loop over slices: half the time of a generator of slices
            s += math.dist(x_ref[j], x[j])
        return s

    def position_error(self, state: State, x_ref: Sequence[float]) -> float:  # type: ignore[override]
        """The log's ``error`` of several tasks: the sum of their position errors."""
        return self.tracking(state, x_ref)

    def value(self, state: State, x_ref: Sequence[float]) -> float:
        """``g``: the summed tracking terms plus the penalty."""
        x, s = state.x_ee, state.penalty  # tracking's loop inlined: four calls a control step
        for j in self._slices:
            s += math.dist(x_ref[j], x[j])
        return s
