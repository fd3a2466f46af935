"""Resolved-rate baselines: Jacobian pseudo-inverse (JMPI), with and without null-space avoidance.

``jmpi`` is closed-loop inverse kinematics, the paper's "traditional" comparison point::

    qdot = J⁺ (xdot_ref + K e),   e = x_ref - f(q),   q_{k+1} = clip(q_k + Ts qdot, q-, q+)

with no obstacle avoidance. ``J⁺`` is the Moore–Penrose inverse; singular values at or below
``sigma_cutoff`` count as zero, so the exactly singular home pose of the iiwa (arm straight
up, rank 1) moves along the one direction it can. Joint limits by clamping (Baerlocher and
Boulic 2004): a joint that would overshoot is stopped on its limit and the task re-solved
with the remaining joints. ``qdot`` is then scaled uniformly into the run's velocity limits
(``velocity_scale`` times the URDF's; direction kept) and the step projected onto the run's
limits (:mod:`~baornn_cli.control.limits`; this clips only with acceleration limits).

``jmpi-nullspace`` adds Maciejewski and Klein's (1985) obstacle-avoidance term for the
closest link, restricted to the normal direction. With ``J_n = nᵀ J_o`` the distance rate
of the closest link's witness point (``n`` the unit vector from the obstacle witness point
to the link witness point, ``J_o`` that point's Jacobian) and ``N = I - J⁺J``::

    qdot = qdot_t + a(d) (J_n N)⁺ max(0, v_escape - J_n qdot_t),   qdot_t = J⁺ (xdot_ref + K e)

The correction lives in the task's null space, so tracking is untouched while it is
feasible; it only ever speeds the link away (one-sided), and its activation ``a(d)`` rises
smoothly from 0 at the influence distance ``d_influence`` to 1 at ``dmin`` (the run's
``--dmin``). Both pseudo-inverses are damped near singularities (adaptive damped least
squares, :func:`~baornn_cli.control.velocity.pseudoinverse`).

Logged fields: ``objective`` is the tracking error ``||e||`` [m] the step acted on (at the
start of the step), ``antenna_length`` is 0, ``step_size`` is ``||q_{k+1} - q_k||``
(``||qdot|| Ts`` unless a position limit clamped it), ``accepted`` is whether ``q`` moved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baornn_cli.control.base import StepOutput
from baornn_cli.control.gains import check_ranges
from baornn_cli.control.limits import Limits
from baornn_cli.control.objective import Objective, State
from baornn_cli.control.velocity import (
    adaptive_damping,
    baseline_limits,
    integrate,
    pseudoinverse,
    scale_to_limits,
    task_velocity,
    witness,
)


@dataclass(frozen=True, slots=True)
class JmpiGains:
    """Gains of ``jmpi``.

    Attributes:
        K: Position feedback gain [1/s] (error time constant 1/K); stable for ``K Ts < 2``.
        sigma_cutoff: Singular values of J at or below this count as zero [m/rad].
    """

    K: float = 10.0
    sigma_cutoff: float = 1e-6

    def __post_init__(self) -> None:
        check_ranges(
            self,
            {
                "K": (lambda v: v >= 0, "K ≥ 0 [1/s]"),
                "sigma_cutoff": (lambda v: v >= 0, "sigma_cutoff ≥ 0 [m/rad]"),
            },
        )


@dataclass(frozen=True, slots=True)
class NullspaceGains:
    """Gains of ``jmpi-nullspace``.

    Attributes:
        K: Position feedback gain [1/s].
        sigma_cutoff: Singular values at or below this count as zero [m/rad].
        damping: Maximum damping λ_max of the damped least squares [m/rad].
        epsilon: Smallest singular value below which damping starts [m/rad].
        d_influence: Distance below which the avoidance term acts [m]; > the run's dmin.
        v_escape: Distance rate the avoidance term asks of the closest link [m/s].
    """

    K: float = 10.0
    sigma_cutoff: float = 1e-6
    damping: float = 0.05
    epsilon: float = 0.05
    d_influence: float = 0.15
    v_escape: float = 0.2

    def __post_init__(self) -> None:
        check_ranges(self, {
            "K": (lambda v: v >= 0, "K ≥ 0 [1/s]"),
            "sigma_cutoff": (lambda v: v >= 0, "sigma_cutoff ≥ 0 [m/rad]"),
            "damping": (lambda v: v >= 0, "damping ≥ 0 [m/rad]"),
            "epsilon": (lambda v: v >= 0, "epsilon ≥ 0 [m/rad]"),
            "d_influence": (lambda v: v > 0, "d_influence > 0 [m]"),
            "v_escape": (lambda v: v >= 0, "v_escape ≥ 0 [m/s]"),
        })  # fmt: skip


class Jmpi:
    """Closed-loop inverse kinematics with the Jacobian pseudo-inverse; no avoidance."""

    name = "jmpi"
    applies_limits = True

    def __init__(
        self, objective: Objective, gains: JmpiGains, ts: float, limits: Limits | None = None
    ) -> None:
        """Create the controller.

        Args:
            objective: Objective bound to the robot (FK, Jacobians, limits).
            gains: Gains.
            ts: Sampling period [s].
            limits: The run's limits; None: the URDF's velocity limits.
        """
        self.objective = objective
        self.gains = gains
        self.ts = ts
        self.limiter = baseline_limits(objective, ts, limits)

    def _pinv(self, J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = pseudoinverse(J, self.gains.sigma_cutoff)
        return p.pinv, p.null

    def _distance_row(self, state: State, poses: np.ndarray) -> tuple[float, np.ndarray] | None:
        """Avoidance activation and distance-rate row ``J_n`` at ``state``; None: no avoidance."""
        return None

    def _avoid(
        self, qdot: np.ndarray, null: np.ndarray, row: tuple[float, np.ndarray] | None
    ) -> np.ndarray:
        return qdot

    def step(self, q: np.ndarray, x_ref: np.ndarray, xdot_ref: np.ndarray) -> StepOutput:
        """Integrate one resolved-rate step towards ``x_ref``.

        Joint limits by clamping (Baerlocher and Boulic): a joint whose step would leave its
        range is fixed at the velocity that stops it on the limit, its column removed from the
        task, and the rest re-solved, until no active joint overshoots.

        Args:
            q: Current joint positions, shape (m,).
            x_ref: Reference position of this step [m], shape (3,).
            xdot_ref: Reference velocity of this step [m/s], shape (3,).
        """
        obj, ts = self.objective, self.ts
        state = obj.state(q)
        poses = obj.engine.poses(q)  # one FK for every Jacobian of the step
        J, v, err = task_velocity(obj, state, x_ref, xdot_ref, self.gains.K, poses)
        lower, upper = obj.lower, obj.upper
        active = np.ones(len(q), dtype=bool)
        fixed = np.zeros(len(q))
        row = self._distance_row(state, poses)
        while True:
            Ja = J * active
            pinv, null = self._pinv(Ja)
            if not active.all():  # joints clamped at a limit leave the null space
                null *= active[:, None] & active[None, :]
            qdot = self._avoid(fixed + pinv @ (v - J @ fixed), null, row)
            q_next = q + ts * qdot
            over = active & ((q_next > upper) | (q_next < lower))
            if not over.any():
                break
            fixed[over] = (np.clip(q_next[over], lower[over], upper[over]) - q[over]) / ts
            active &= ~over
        qdot = scale_to_limits(qdot, self.limiter.limits.velocity)
        self.limiter.start(q)
        return integrate(self.limiter, q, qdot, ts, err)


class JmpiNullspace(Jmpi):
    """JMPI plus Maciejewski–Klein avoidance of the closest link in the task's null space."""

    name = "jmpi-nullspace"

    def __init__(
        self,
        objective: Objective,
        gains: NullspaceGains,
        ts: float,
        limits: Limits | None = None,
    ) -> None:
        """Create the controller.

        Args:
            objective: Objective bound to the robot and collision world; its ``dmin`` is
                where the avoidance term reaches full strength.
            gains: Gains.
            ts: Sampling period [s].
            limits: The run's limits; None: the URDF's velocity limits.
        """
        super().__init__(objective, JmpiGains(gains.K, gains.sigma_cutoff), ts, limits)
        self.ns = gains
        self.dmin = objective.params.dmin
        self._span = max(gains.d_influence - self.dmin, 1e-9)

    def _pinv(self, J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = self.ns
        p = pseudoinverse(J, g.sigma_cutoff, g.damping, g.epsilon)
        return p.pinv, p.null

    def activation(self, d: float) -> float:
        """Smoothstep from 0 at ``d_influence`` to 1 at ``dmin`` and below."""
        s = min(max((self.ns.d_influence - d) / self._span, 0.0), 1.0)
        return s * s * (3.0 - 2.0 * s)

    def _distance_row(self, state: State, poses: np.ndarray) -> tuple[float, np.ndarray] | None:
        obj = self.objective
        d_links = obj.engine.link_distances(state.q)
        if d_links.size == 0:
            return None
        link = int(np.argmin(d_links))
        a = self.activation(float(d_links[link]))
        if a == 0.0:
            return None
        w = witness(obj, state, link, poses)
        return None if w is None else (a, w.normal @ w.jacobian)

    def _avoid(
        self, qdot: np.ndarray, null: np.ndarray, row: tuple[float, np.ndarray] | None
    ) -> np.ndarray:
        if row is None:
            return qdot
        a, Jn = row
        JnN = Jn @ null
        deficit = self.ns.v_escape - float(Jn @ qdot)
        norm2 = float(JnN @ JnN)
        if deficit <= 0.0 or norm2 == 0.0:
            return qdot
        # (J_n N)⁺ as damped least squares, same adaptive rule as for J: bounded as N J_nᵀ → 0.
        lam2 = adaptive_damping(math.sqrt(norm2), self.ns.damping, self.ns.epsilon)
        return qdot + a * JnN * (deficit / (norm2 + lam2))
