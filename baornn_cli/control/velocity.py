"""What the velocity-level baselines share: task Jacobian, pseudo-inverses, limits, witnesses.

The baselines (:mod:`~baornn_cli.control.jmpi`, :mod:`~baornn_cli.control.qp`) are
resolved-rate controllers: each step they compute a joint velocity ``qdot`` [rad/s or m/s]
from the end-effector position Jacobian of our own kinematics and integrate it over one
sampling period, ``q_{k+1} = P_Omega(q_k + Ts qdot)``: clipped into the run's velocity (and
acceleration) box, then the position limits (:mod:`~baornn_cli.control.limits`). Geometry
(the end effector, link distances, witness points, Jacobians) comes from the objective's
engine, as for BAORNN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baornn_cli.control.base import StepOutput
from baornn_cli.control.limits import Limits, StepLimiter
from baornn_cli.control.objective import Objective, State
from baornn_cli.control.pose_rates import orientation_rows


def task_velocity(
    objective: Objective,
    state: State,
    x_ref: np.ndarray,
    xdot_ref: np.ndarray,
    K: float,
    poses: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Return the end-effector Jacobian, the CLIK task velocity and the tracking error.

    Args:
        objective: Objective bound to the robot.
        state: Geometry at the current configuration.
        x_ref: Reference position [m], shape (3,).
        xdot_ref: Reference velocity [m/s], shape (3,).
        K: Position feedback gain [1/s].
        poses: The engine's frame poses at ``state.q`` if already known (saves an FK).

    Returns:
        ``(J, v, error)``: Jacobian d x_ee / d q, shape (3, m); ``v = xdot_ref + K e`` [m/s],
        shape (3,); ``error = ||e||`` with ``e = x_ref - f(q)`` [m]. With an orientation
        task (:func:`~baornn_cli.control.pose_rates.orientation_rows`) the angular rows
        follow, weighted by ``w_o``: shape (6, m) and (6,), or (5, m) and (5,) for an
        ``axis`` target; ``error`` is then the objective's tracking term.
    """
    J = objective.engine.ee_jacobian(state.q, poses)
    e = x_ref - np.array(state.x_ee)
    if objective.oriented:
        Jo, vo = orientation_rows(objective, state, K, poses)  # type: ignore[arg-type]
        err = objective.tracking(state, x_ref.tolist())
        return np.vstack([J, Jo]), np.concatenate([xdot_ref + K * e, vo]), err
    return J, xdot_ref + K * e, math.sqrt(float(e @ e))


@dataclass(frozen=True, slots=True)
class Pseudoinverse:
    """A (damped) pseudo-inverse of a task Jacobian and the projector onto its null space.

    Attributes:
        pinv: ``J⁺``, shape (m, n).
        null: ``I - V_r V_rᵀ``, the exact projector onto the null space of the rank-r part of
            ``J`` (singular values above the cutoff), shape (m, m).
    """

    pinv: np.ndarray
    null: np.ndarray


def adaptive_damping(sigma: float, damping: float, epsilon: float) -> float:
    """``λ² = damping² (1 - (σ/ε)²)`` for ``σ < ε``, else 0 (Maciejewski and Klein 1988).

    Args:
        sigma: Smallest singular value [m/rad].
        damping: Maximum damping factor λ_max [m/rad] (0: none).
        epsilon: Singular value below which damping starts [m/rad].
    """
    if damping > 0.0 and sigma < epsilon:
        return damping * damping * (1.0 - (sigma / epsilon) ** 2)
    return 0.0


def pseudoinverse(
    J: np.ndarray, cutoff: float, damping: float = 0.0, epsilon: float = 0.0
) -> Pseudoinverse:
    """Return the pseudo-inverse of ``J`` from its SVD, damped near singularities.

    With ``damping = 0`` it is the Moore–Penrose inverse with singular values at or below
    ``cutoff`` treated as zero. Otherwise it is damped least squares with the adaptive
    damping of Maciejewski and Klein (1988) / Nakamura: ``λ² = damping² (1 - (σ_min/ε)²)``
    when ``σ_min < ε`` and 0 elsewhere, so tracking is exact away from singularities.

    Args:
        J: Jacobian, shape (n, m) with n ≤ m.
        cutoff: Singular values ≤ this count as zero (rank and null space) [m/rad].
        damping: Maximum damping factor λ_max [m/rad]; 0 disables damping.
        epsilon: Singular value below which damping starts [m/rad].
    """
    U, s, Vt = np.linalg.svd(J)
    n = len(s)
    lam2 = adaptive_damping(float(s[-1]), damping, epsilon)
    keep = s > cutoff
    w = np.zeros(n)
    w[keep] = s[keep] / (s[keep] ** 2 + lam2)
    if lam2 > 0.0:  # damped least squares also acts on the directions below the cutoff
        w[~keep] = s[~keep] / (s[~keep] ** 2 + lam2)
    V = Vt[:n].T
    pinv = (V * w) @ U.T
    Vr = Vt[: int(keep.sum())]
    null = np.eye(J.shape[1]) - Vr.T @ Vr
    return Pseudoinverse(pinv, null)


def scale_to_limits(qdot: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """Scale ``qdot`` uniformly so that every ``|qdot_i| ≤ velocity_i`` (direction kept).

    Args:
        qdot: Joint velocity, shape (m,).
        velocity: Velocity limits (inf where none), shape (m,).
    """
    ratio = float(np.max(np.abs(qdot) / velocity))
    return qdot / ratio if ratio > 1.0 else qdot


def baseline_limits(objective: Objective, ts: float, limits: Limits | None) -> StepLimiter:
    """The limiter of a baseline: the run's ``limits``, or None: the URDF's (scale 1)."""
    if limits is None:
        limits = Limits(objective.lower, objective.upper, ts, objective.engine.robot.velocity)
    return StepLimiter(limits)


def integrate(
    limiter: StepLimiter, q: np.ndarray, qdot: np.ndarray, ts: float, error: float
) -> StepOutput:
    """Integrate ``qdot`` over one period and project the step onto the run's limits.

    Args:
        limiter: The run's limits, started at ``q`` (:meth:`StepLimiter.start`).
        q: Current joint positions, shape (m,).
        qdot: Commanded joint velocity, shape (m,).
        ts: Sampling period [s].
        error: Tracking error at the start of the step [m]; logged as ``objective``.

    Returns:
        The step; ``q`` is the input object itself when nothing moved, ``step_size`` is the
        realised ``||q_{k+1} - q_k||`` (``||qdot|| Ts`` unless a limit clipped it),
        ``antenna_length`` is 0.
    """
    q_next = limiter.clip(q + ts * qdot)
    dq = q_next - q
    size = math.sqrt(float(dq @ dq))
    if size == 0.0:
        return StepOutput(q, False, error, 0.0, 0.0)
    return StepOutput(q_next, True, error, 0.0, size)


@dataclass(frozen=True, slots=True)
class Witness:
    """The closest point pair between one link and the obstacles, and how it moves.

    Attributes:
        link: Collision-link index.
        distance: Exact distance [m] (≤ 0 in contact).
        normal: Unit vector from the obstacle witness point to the link witness point
            (reversed in penetration), shape (3,); the distance rate is
            ``normal @ jacobian @ qdot``.
        jacobian: Position Jacobian of the link witness point, shape (3, m).
    """

    link: int
    distance: float
    normal: np.ndarray
    jacobian: np.ndarray


def witness(
    objective: Objective, state: State, link: int, poses: np.ndarray | None = None
) -> Witness | None:
    """Return the witness geometry of ``link`` at ``state``, None if the normal is undefined.

    The normal is undefined when the witness points coincide (touching or penetrating
    hulls); callers then skip the pair for this step.

    Args:
        objective: Objective bound to the robot and collision world.
        state: Geometry at the current configuration.
        link: Collision-link index.
        poses: The engine's frame poses at ``state.q`` if already known (saves an FK).
    """
    engine = objective.engine
    p_link, p_obs, d = engine.closest_points(state.q, link)
    diff = np.asarray(p_link, dtype=float) - np.asarray(p_obs, dtype=float)
    norm = math.sqrt(float(diff @ diff))
    if norm < 1e-9:
        return None
    if d < 0.0:  # penetrating: the witness points are the deepest ones, the pair is reversed
        diff = -diff
    Jp = engine.link_point_jacobian(state.q, link, p_link, poses)
    return Witness(link, float(d), diff / norm, Jp)
