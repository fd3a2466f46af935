"""The controller interface: one control step, its output, and what a controller is built from.

A plugin's ``from_setup`` receives a :class:`Setup` (see :class:`ControllerClass`).
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

import numpy as np

from baornn_cli.control.limits import Limits
from baornn_cli.control.objective import Objective, State
from baornn_cli.inputs.config import ControllerParams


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


class Setup(NamedTuple):
    """What a controller is built from: one per run (see :mod:`baornn_cli.control.registry`).

    Attributes:
        objective: The run's objective ``g(q) = tracking + penalty`` with its joint limits
            and feasibility test (shared with the loop's logging).
        ts: Control period Ts [s].
        rng: Random generator seeded from the run's ``seed`` (the only randomness to use,
            so the same seed gives the same run).
        params: The run's BAORNN parameters (``--c1``, ``--c2``, ``--iterations``, ...),
            a :class:`~baornn_cli.inputs.config.ControllerParams`.
        gains: The controller's ``gains`` dataclass filled from the run's ``--gain NAME=VALUE``
            / ``gains:`` values (unspecified gains keep their defaults); None for a
            controller without gains (see :class:`ControllerClass`).
        limits: The feasible set of the executed step (position, velocity, acceleration;
            :class:`~baornn_cli.control.limits.Limits`). A controller that applies it itself
            says so with ``applies_limits = True``; otherwise the run loop clips its steps
            into the velocity box.
    """

    objective: Objective
    ts: float
    rng: np.random.Generator
    params: ControllerParams
    gains: Any
    limits: Limits | None = None


class ControllerClass(Protocol):
    """What ``--controller MODULE:CLASS`` must name: a class building a :class:`Controller`.

    ``gains`` (optional class attribute) is a frozen dataclass of floats with defaults: the
    names ``--gain NAME=VALUE`` accepts for this controller (absent or None: no gains; a
    range check goes in its ``__post_init__``). ``from_setup`` builds the controller for one
    run; ``setup.gains`` is that dataclass, filled from the run's values.
    """

    __name__: str

    @classmethod
    def from_setup(cls, setup: Setup) -> Controller:
        """Build the controller for one run."""
        ...
