"""A BAORNN variant in one file: also step onto the better antenna tip when it is best.

BAORNN (paper eqs. 14-23) probes two antenna tips ``q ± lambda_k b`` and then steps
``delta_k`` away from the worse one, keeping the step only if ``g`` improves. This variant
keeps the best of the three points it has evaluated (both tips and the step), so a step
that overshoots is not wasted. Run it with::

    baornn run --traj circle --controller examples/greedy_baornn.py:GreedyBaornn

``--c1``, ``--c2`` and ``--seed`` work as for ``baornn``; ``--gain shrink=0.5`` scales the
antenna length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baornn_cli.control.base import Setup, StepOutput
from baornn_cli.control.objective import State


@dataclass(frozen=True)
class GreedyGains:
    """Gains ``--gain NAME=VALUE`` accepts for this controller.

    Attributes:
        shrink: Antenna length relative to BAORNN's ``c1 sqrt(g_k)``, in (0, 1].
    """

    shrink: float = 1.0

    def __post_init__(self) -> None:
        if not 0 < self.shrink <= 1:
            raise ValueError(f"shrink: {self.shrink} out of range (allowed: 0 < shrink ≤ 1)")


class GreedyBaornn:
    """BAORNN that keeps the best of both antenna tips and the step."""

    name = "greedy-baornn"
    gains = GreedyGains

    @classmethod
    def from_setup(cls, setup: Setup) -> GreedyBaornn:
        """Build the controller for one run (``setup.gains`` is a GreedyGains)."""
        return cls(setup, setup.gains)

    def __init__(self, setup: Setup, gains: GreedyGains) -> None:
        """Keep what a step needs: the objective, the step-size law and the random numbers."""
        self.objective = setup.objective
        self.c1 = setup.params.c1 * gains.shrink
        self.c2 = setup.params.c2
        self.rng = setup.rng

    def step(self, q: np.ndarray, x_ref: np.ndarray, xdot_ref: np.ndarray) -> StepOutput:
        """One search iteration against this step's reference ``x_ref``."""
        obj, x = self.objective, x_ref.tolist()
        here = obj.state(q)
        g = obj.value(here, x)
        lam = self.c1 * math.sqrt(g) if math.isfinite(g) else 0.0
        b = self.rng.standard_normal(len(q))
        b /= np.linalg.norm(b)
        left, right = self._feasible(q + lam * b), self._feasible(q - lam * b)
        g_left = obj.value(left, x) if left else math.inf
        g_right = obj.value(right, x) if right else math.inf
        towards = 1.0 if g_right > g_left else -1.0  # away from the worse tip
        jump = self._feasible(q + towards * self.c2 * lam * b)
        g_jump = obj.value(jump, x) if jump else math.inf
        best, g_best = here, g
        for s, g_s in ((left, g_left), (right, g_right), (jump, g_jump)):
            if s is not None and g_s < g_best:
                best, g_best = s, g_s
        moved = best is not here
        return StepOutput(best.q if moved else q, moved, g_best, lam, self.c2 * lam, best)

    def _feasible(self, q: np.ndarray) -> State | None:
        """The state of ``q`` clipped to the joint limits, or None if it is infeasible."""
        s = self.objective.state(np.clip(q, self.objective.lower, self.objective.upper))
        return s if s.feasible else None
