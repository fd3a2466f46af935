"""Streaming run statistics for the end-of-run summary, in constant memory.

The definitions match :mod:`baornn_cli.analysis.metrics` (which recomputes them from the log):
a run has *converged* at the first time after which the error stays within ``settle_tol``
(and in a run with an orientation task the orientation error within ``settle_tol_rad``) for the
rest of the run; the steady-state statistics are taken over that settled part.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# Log-spaced histogram of step times: 0.1 µs .. 10 s, 200 bins per decade (~1.2 % resolution).
_BINS_PER_DECADE = 200
_LOG_MIN, _LOG_MAX = -1.0, 7.0
_LAST_BIN = int((_LOG_MAX - _LOG_MIN) * _BINS_PER_DECADE)


@dataclass(slots=True)
class RunStats:
    """Accumulates what the run summary shows, one step at a time.

    Attributes:
        settle_tol: Error band that defines convergence [m].
        settle_tol_rad: Orientation-error band that convergence needs too [rad] (1°).
    """

    settle_tol: float = 0.003
    settle_tol_rad: float = math.radians(1.0)
    steps: int = 0
    accepted: int = 0
    settle_time: float = 0.0
    _sum_sq: float = 0.0
    _settled_steps: int = 0
    _settled_max: float = 0.0
    min_distance: float = math.inf
    min_distance_time: float = math.nan
    min_distance_link: int = -1
    self_min_distance: float = math.inf
    collision_steps: int = 0
    collision_episodes: int = 0
    _in_collision: bool = False
    _hist: list[int] = field(  # a list: one increment per step costs less than on an array
        default_factory=lambda: [0] * (_LAST_BIN + 1)
    )
    last_error: float = math.nan
    orientation_max: float = math.nan
    last_orientation_error: float = math.nan
    _orientation_out: bool = False  # the step's orientation error is outside its band
    arm_min_distance: float = math.inf  # runs of several robots: the arm–arm minimum [m]
    arm_min_time: float = math.nan
    arm_collision_steps: int = 0

    def add(
        self,
        t: float,
        error: float,
        min_distance: float,
        closest_link: int,
        accepted: bool,
        compute_us: float,
        self_distance: float = math.inf,
    ) -> None:
        """Account for one control step.

        Args:
            t: Time of the step [s].
            error: Tracking error after the step [m].
            min_distance: Minimum link–obstacle distance after the step [m].
            closest_link: Index of the closest link.
            accepted: Whether the controller moved.
            compute_us: Wall time of the control step [µs].
            self_distance: Minimum over the self pairs after the step [m] (+inf: off).
        """
        self.steps += 1
        self.accepted += accepted
        self.last_error = error
        if error > self.settle_tol or self._orientation_out:
            # Any excursion restarts the settled part after this step.
            self.settle_time = math.nan
            self._sum_sq = 0.0
            self._settled_steps = 0
            self._settled_max = 0.0
        else:
            if self._settled_steps == 0:
                self.settle_time = t
            self._sum_sq += error * error
            self._settled_steps += 1
            if error > self._settled_max:
                self._settled_max = error
        if min_distance < self.min_distance:
            self.min_distance = min_distance
            self.min_distance_time = t
            self.min_distance_link = closest_link
        if self_distance < self.self_min_distance:
            self.self_min_distance = self_distance
        collided = min_distance <= 0.0
        if collided or self._in_collision:
            self.collision_steps += collided
            self.collision_episodes += collided and not self._in_collision
            self._in_collision = collided
        b = (math.log10(max(compute_us, 1e-1)) - _LOG_MIN) * _BINS_PER_DECADE
        self._hist[min(int(b), _LAST_BIN)] += 1

    def add_arm(self, t: float, arm_distance: float) -> None:
        """Account for the arm–arm minimum distance of the step at ``t`` [s] (several robots)."""
        if arm_distance < self.arm_min_distance:
            self.arm_min_distance, self.arm_min_time = arm_distance, t
        self.arm_collision_steps += arm_distance <= 0.0

    def add_orientation(self, orientation_error: float) -> None:
        """Account for the orientation error of the step :meth:`add` accounts for next [rad]."""
        self.last_orientation_error = orientation_error
        self._orientation_out = orientation_error > self.settle_tol_rad
        if not orientation_error <= self.orientation_max:  # nan at first
            self.orientation_max = orientation_error

    @property
    def converged(self) -> bool:
        """Whether the error is inside the band at the end of the run."""
        return self._settled_steps > 0

    @property
    def steady_rms(self) -> float:
        """RMS error over the settled part [m] (nan if not converged)."""
        return math.sqrt(self._sum_sq / self._settled_steps) if self._settled_steps else math.nan

    @property
    def steady_max(self) -> float:
        """Max error over the settled part [m] (nan if not converged)."""
        return self._settled_max if self._settled_steps else math.nan

    @property
    def acceptance(self) -> float:
        """Fraction of steps in which the controller moved."""
        return self.accepted / self.steps if self.steps else math.nan

    def compute_quantile(self, p: float) -> float:
        """Quantile ``p`` of the step compute time [µs], to the histogram's ~1 % resolution."""
        total = sum(self._hist)
        if total == 0:
            return math.nan
        i = int(np.searchsorted(np.cumsum(self._hist), p * total))
        return float(10 ** (_LOG_MIN + (i + 0.5) / _BINS_PER_DECADE))
