"""The interface every controller implements, and what one control step returns."""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

from baornn_cli.control.objective import State


class StepOutput(NamedTuple):
    """Result of one control step (a named tuple: one per step, made faster than a dataclass).

    Attributes:
        q: Joint positions after the step, shape (m,). The same object as the input ``q``
            when the controller did not move (callers may rely on identity to skip work).
        accepted: Whether the controller moved.
        objective: Objective value after the step (0 for controllers without one).
        antenna_length: BAORNN antenna length ``lambda_k`` (0 where it does not apply).
        step_size: BAORNN step size ``delta_k``; for velocity controllers ``||qdot|| * Ts``.
        state: The objective's state of ``q`` when the controller has it (the run loop then
            needs no query of its own), else None.
    """

    q: np.ndarray
    accepted: bool
    objective: float
    antenna_length: float
    step_size: float
    state: State | None = None


class Controller(Protocol):
    """A position-level controller: one call per control step."""

    name: str

    def step(self, q: np.ndarray, x_ref: np.ndarray, xdot_ref: np.ndarray) -> StepOutput:
        """Advance one control step.

        Args:
            q: Current joint positions, shape (m,).
            x_ref: Reference end-effector position at this step [m], shape (3,).
            xdot_ref: Reference velocity at this step [m/s], shape (3,).
        """
        ...
