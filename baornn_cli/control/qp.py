"""Velocity-level QP with velocity dampers, in the style of mink, pink and NEO.

Each control step solves, for the joint velocity ``qdot`` [rad/s or m/s]::

    min   ||J qdot - (xdot_ref + K e)||² + rho ||qdot||²
    s.t.  max(-qdot_max, gamma (q- - q)/Ts) ≤ qdot ≤ min(qdot_max, gamma (q+ - q)/Ts)
          -n_iᵀ J_i qdot ≤ xi (d_i - d_s) / (d_infl - d_s)      for each link i with d_i < d_infl

then integrates ``q_{k+1} = P_Omega(q_k + Ts qdot)`` (the run's limits,
:mod:`~baornn_cli.control.limits`). ``J`` is the end-effector position Jacobian, ``qdot_max``
the run's velocity limits (``velocity_scale`` times the URDF's; none with velocity limits off),
the same ones every controller's step is clipped to. For link i, ``n_i`` is the unit vector from
the obstacle witness point to the link witness point and ``J_i`` the position Jacobian of the
link witness point, so ``n_iᵀ J_i qdot`` is the distance rate ``ḋ_i`` and the inequality is
the velocity damper ``ḋ_i ≥ -xi (d_i - d_s)/(d_infl - d_s)`` (Faverjon–Tournassoud; NEO):
a link may approach no faster than its distance to ``d_s`` allows, and is pushed away below
``d_s``. ``d_s`` is the run's ``dmin`` plus ``margin``. One pair per link: the collision world
gives each link's minimum over all obstacles. ``qdot = 0`` satisfies every bound and every
damper with ``d_i ≥ d_s``; if the solver reports no solution the arm holds still that step.

Solver: qpsolvers with the ``daqp`` backend (dense dual active-set, exact). Measured on
this problem (m = 7, 7 two-sided bounds, 4 dampers: 1000 QPs recorded along the default circle
next to the obstacle, each solved through ``qpsolvers.solve_qp`` on this 2-core machine,
qpsolvers 4.13): daqp median 14 µs (p99 23 µs); proxsuite (``proxqp``, dense) 57 µs (p99 94),
solutions within 3e-5 of daqp; osqp 512 µs (p99 4.8 ms) with sparse inputs (qpsolvers sets the
ADMM problem up on every call, and warns on dense input), and its 1e-3-tolerance solutions
differ from daqp's by up to 3e-3 rad/s. daqp is the fastest by 4x and exact, so it is the
default; the ``solver`` argument takes any other qpsolvers backend.

Logged fields: ``objective`` is the tracking error ``||e||`` [m] at the start of the step,
``antenna_length`` is 0, ``step_size`` is ``||q_{k+1} - q_k||``, ``accepted`` whether ``q``
moved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baornn_cli.control.base import StepOutput
from baornn_cli.control.gains import check_ranges
from baornn_cli.control.limits import Limits
from baornn_cli.control.objective import Objective, State
from baornn_cli.control.velocity import baseline_limits, integrate, task_velocity, witness

_UNBOUNDED = 1e6  # stands in for an infinite velocity bound [rad/s or m/s]

SOLVER = "daqp"
"""qpsolvers backend used by :class:`Qp` (see the module docstring for the measurement)."""


@dataclass(frozen=True, slots=True)
class QpGains:
    """Gains of ``qp``.

    Attributes:
        K: Position feedback gain [1/s].
        rho: Weight of the velocity regulariser ``||qdot||²`` [m²/rad²]; keeps the problem
            strictly convex at singular poses (the iiwa's home) at a tracking cost of
            about ``rho / σ²`` of the commanded velocity, which the feedback removes.
        limit_gain: Fraction of the distance to a joint limit that one step may cover (0, 1].
        xi: Damper gain [m/s]: the largest approach speed, reached at ``d_influence``.
        d_influence: Distance below which a link's damper is active [m]; > dmin + margin.
        margin: Added to the run's ``dmin`` to give the damper's stop distance ``d_s`` [m],
            absorbing the first-order (one-step) error of the linearised distance.
    """

    K: float = 10.0
    rho: float = 1e-3
    limit_gain: float = 0.5
    xi: float = 1.0
    d_influence: float = 0.15
    margin: float = 0.001

    def __post_init__(self) -> None:
        check_ranges(self, {
            "K": (lambda v: v >= 0, "K ≥ 0 [1/s]"),
            "rho": (lambda v: v > 0, "rho > 0"),
            "limit_gain": (lambda v: 0 < v <= 1, "0 < limit_gain ≤ 1"),
            "xi": (lambda v: v > 0, "xi > 0 [m/s]"),
            "d_influence": (lambda v: v > 0, "d_influence > 0 [m]"),
            "margin": (lambda v: v >= 0, "margin ≥ 0 [m]"),
        })  # fmt: skip


class Qp:
    """Tracking QP with joint position/velocity limits and link–obstacle velocity dampers."""

    name = "qp"
    applies_limits = True

    def __init__(
        self,
        objective: Objective,
        gains: QpGains,
        ts: float,
        solver: str = SOLVER,
        limits: Limits | None = None,
    ) -> None:
        """Create the controller.

        Args:
            objective: Objective bound to the robot and collision world; its ``dmin`` (plus
                ``margin``) is the dampers' stop distance.
            gains: Gains.
            ts: Sampling period [s].
            solver: qpsolvers backend name.
            limits: The run's limits; None: the URDF's velocity limits.
        """
        import qpsolvers  # deferred: only QP runs pay for importing it

        self._solve_qp = qpsolvers.solve_qp
        self.objective = objective
        self.gains = gains
        self.ts = ts
        self.solver = solver
        self.limiter = baseline_limits(objective, ts, limits)
        self.d_s = objective.params.dmin + gains.margin
        self._span = max(gains.d_influence - self.d_s, 1e-9)
        m = objective.engine.robot.n_joints
        self._rho_I = gains.rho * np.eye(m)
        self.failures = 0
        """Steps on which the solver found no solution (the arm held still)."""

    def dampers(
        self, state: State, poses: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Return the damper rows ``G qdot ≤ h`` at ``state``, None if no link is near.

        Args:
            state: Geometry at the current configuration.
            poses: The engine's frame poses at ``state.q`` if already known (saves FKs).

        Returns:
            ``(G, h)`` of shapes (p, m) and (p,), one row per link within ``d_influence``.
        """
        obj = self.objective
        d_links = obj.engine.link_distances(state.q)
        near = np.flatnonzero(d_links < self.gains.d_influence)
        rows, rhs = [], []
        for link in near:
            w = witness(obj, state, int(link), poses)
            if w is None:
                continue
            rows.append(-(w.normal @ w.jacobian))
            rhs.append(self.gains.xi * (w.distance - self.d_s) / self._span)
        if not rows:
            return None
        return np.array(rows), np.array(rhs)

    def step(self, q: np.ndarray, x_ref: np.ndarray, xdot_ref: np.ndarray) -> StepOutput:
        """Solve the QP of this step and integrate its velocity.

        Args:
            q: Current joint positions, shape (m,).
            x_ref: Reference position of this step [m], shape (3,).
            xdot_ref: Reference velocity of this step [m/s], shape (3,).
        """
        obj, g, ts = self.objective, self.gains, self.ts
        state = obj.state(q)
        poses = obj.engine.poses(q)  # one FK for every Jacobian of the step
        J, v, err = task_velocity(obj, state, x_ref, xdot_ref, g.K, poses)
        vmax = self.limiter.limits.velocity
        lb = np.maximum(-vmax, g.limit_gain * (obj.lower - q) / ts)
        ub = np.minimum(vmax, g.limit_gain * (obj.upper - q) / ts)
        lo, hi = self.limiter.start(q)  # with acceleration limits, a box around q_k + dq_prev
        lb, ub = (
            np.minimum(np.maximum(lb, (lo - q) / ts), ub),
            np.maximum(np.minimum(ub, (hi - q) / ts), lb),
        )
        lb, ub = np.maximum(lb, -_UNBOUNDED), np.minimum(ub, _UNBOUNDED)  # continuous joints
        damp = self.dampers(state, poses)
        G, h = damp if damp is not None else (None, None)
        qdot = self._solve_qp(
            J.T @ J + self._rho_I, -(J.T @ v), G, h, lb=lb, ub=ub, solver=self.solver
        )
        if qdot is None:
            self.failures += 1
            return StepOutput(q, False, err, 0.0, 0.0)
        return integrate(self.limiter, q, qdot, ts, err)
