"""Parametric curves behind trajectories: polyline, circle, cubic spline.

Each maps times ``t`` [s] of any shape S to positions [m] and velocities [m/s]
of shape S + (3,), vectorised. Times are already clipped to the trajectory's
``[0, T]`` by the caller. scipy stays inside this module.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np


class Curve(Protocol):
    """A curve x(t): positions and velocities for times of shape S, shape S + (3,)."""

    def position(self, t: np.ndarray) -> np.ndarray:
        """Return positions [m] at times ``t`` [s]."""
        ...

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Return velocities [m/s] at times ``t`` [s]."""
        ...


@dataclass(frozen=True, slots=True)
class Polyline:
    """Piecewise-linear curve through ``points`` at parameter values ``knots``.

    The parameter is ``s = rate * t`` (``rate = 1``: knots are times; for a
    rectangle, knots are arc lengths [m] and ``rate`` the speed [m/s]). Before
    the first knot and after the last the curve holds its end points.

    Attributes:
        knots: Strictly increasing parameter values, shape (K,), K ≥ 1.
        points: Positions at the knots [m], shape (K, 3).
        rate: ds/dt.

    """

    knots: np.ndarray
    points: np.ndarray
    rate: float = 1.0

    def _segment(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.clip(t * self.rate, self.knots[0], self.knots[-1])
        # Right-continuous segment choice; the last knot belongs to the last segment.
        i = np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, len(self.knots) - 2)
        return i, s

    def position(self, t: np.ndarray) -> np.ndarray:
        """Return positions [m] at times ``t`` [s], shape S + (3,)."""
        if len(self.knots) == 1:
            return np.broadcast_to(self.points[0], (*t.shape, 3)).copy()
        i, s = self._segment(t)
        frac = (s - self.knots[i]) / (self.knots[i + 1] - self.knots[i])
        return self.points[i] + frac[..., None] * (self.points[i + 1] - self.points[i])

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Return velocities [m/s] at times ``t`` [s] (of the segment being entered)."""
        if len(self.knots) == 1:
            return np.zeros((*t.shape, 3))
        i, _ = self._segment(t)
        span = self.knots[i + 1] - self.knots[i]
        slope = (self.points[i + 1] - self.points[i]) / span[..., None]
        outside = (t * self.rate < self.knots[0]) | (t * self.rate > self.knots[-1])
        return np.where(outside[..., None], 0.0, slope * self.rate)


@dataclass(frozen=True, slots=True)
class Circle:
    """``x = center + radius (cos(phi) a + sin(phi) b)``, ``phi = phase + omega t``.

    Attributes:
        center: Centre [m], shape (3,).
        a: Unit vector, shape (3,).
        b: Unit vector perpendicular to ``a``, shape (3,).
        radius: Radius [m].
        omega: Angular rate [rad/s].
        phase: Angle at t = 0 [rad].

    """

    center: np.ndarray
    a: np.ndarray
    b: np.ndarray
    radius: float
    omega: float
    phase: float

    def position(self, t: np.ndarray) -> np.ndarray:
        """Return positions [m] at times ``t`` [s], shape S + (3,)."""
        phi = (self.phase + self.omega * t)[..., None]
        return self.center + self.radius * (np.cos(phi) * self.a + np.sin(phi) * self.b)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Return velocities [m/s] at times ``t`` [s], shape S + (3,)."""
        phi = (self.phase + self.omega * t)[..., None]
        return self.radius * self.omega * (-np.sin(phi) * self.a + np.cos(phi) * self.b)


@dataclass(frozen=True, slots=True)
class Spline:
    """C2 cubic spline through waypoints (scipy ``CubicSpline``), holding its ends outside.

    Build with :meth:`fit`.
    """

    spline: Any
    derivative: Any
    t0: float
    t1: float

    @classmethod
    def fit(cls, times: np.ndarray, points: np.ndarray, boundary: str) -> Spline:
        """Fit a spline through ``points`` (K, 3) [m] at ``times`` (K,) [s], K ≥ 2.

        Args:
            times: Strictly increasing times [s], shape (K,).
            points: Positions [m], shape (K, 3).
            boundary: ``"natural"`` (zero acceleration at the ends), ``"clamped"``
                (zero velocity at the ends) or ``"periodic"`` (first point == last).

        """
        from scipy.interpolate import CubicSpline  # deferred: only cubic paths need scipy

        spline = CubicSpline(times, points, axis=0, bc_type=boundary)
        return cls(spline, spline.derivative(), float(times[0]), float(times[-1]))

    def position(self, t: np.ndarray) -> np.ndarray:
        """Return positions [m] at times ``t`` [s], shape S + (3,)."""
        return np.asarray(self.spline(np.clip(t, self.t0, self.t1)))

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Return velocities [m/s] at times ``t`` [s]; zero outside the knots."""
        v = np.asarray(self.derivative(np.clip(t, self.t0, self.t1)))
        return np.where(((t < self.t0) | (t > self.t1))[..., None], 0.0, v)
