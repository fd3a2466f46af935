"""The feasible set of the executed step (eq. 16): joint position, velocity and acceleration limits.

The paper's projection ``P_Omega`` clips a configuration into the joint position limits.
A real arm also bounds how far each joint moves in one control period, so ``Omega`` here is,
per joint ``i`` and control step ``k`` (a box: the projection is an elementwise clip)::

    lower_i ≤ q_{k+1,i} ≤ upper_i                                       (position)
    |q_{k+1,i} - q_{k,i}| ≤ s v_max,i Ts                                 (velocity)
    |q_{k+1,i} - 2 q_{k,i} + q_{k-1,i}| ≤ A_i Ts²                        (acceleration)

``v_max`` is the URDF's ``<limit velocity>`` (a joint without one is unlimited), ``s`` the
run's ``velocity_scale`` in (0, 1] (MoveIt's velocity scaling), ``A`` the optional
``accel_limits``; the arm is at rest before step 0 (``q_{-1} = q_0``). The velocity and
acceleration bounds give one box around ``q_k`` (:meth:`Limits.box`); position limits are
applied last and win where the boxes do not meet (a joint that reaches its position limit
faster than ``A`` can stop it is stopped there). Every controller's *executed* step goes
through this set; BAORNN's antennae are virtual probes and are not clipped (docs/limits.md).

:class:`Limits` is the set, built once per run (:meth:`Limits.of_run`); :class:`StepLimiter`
is the small state a controller keeps to apply it (the previous step, for the acceleration
bound).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from baornn_cli.errors import ConfigError

if TYPE_CHECKING:
    from baornn_cli.inputs.config import RunConfig

__all__ = ["LIMIT_AWARE", "Limits", "StepLimiter", "applies_limits", "clip_into"]

LIMIT_AWARE = "applies_limits"
"""Class attribute a controller sets (True) to say its steps already go through
``setup.limits`` (velocity and acceleration); the run loop then leaves its steps alone. A
controller without it has its steps clipped into the velocity box by the loop, and cannot
run with acceleration limits."""


def applies_limits(controller: object) -> bool:
    """Whether ``controller`` applies the run's limits to its own steps (:data:`LIMIT_AWARE`)."""
    return bool(getattr(controller, LIMIT_AWARE, False))


@dataclass(frozen=True, slots=True)
class Limits:
    """The feasible set ``Omega`` of one run's executed steps.

    Attributes:
        lower: Lower position limits [rad or m], shape (m,).
        upper: Upper position limits [rad or m], shape (m,).
        ts: Control period Ts [s].
        velocity: Enforced speed limits ``s v_max`` [rad/s or m/s], shape (m,); inf where
            a joint is unlimited (every joint with velocity limits off).
        accel: Acceleration limits A [rad/s² or m/s²], shape (m,), or None: none.
    """

    lower: np.ndarray
    upper: np.ndarray
    ts: float
    velocity: np.ndarray
    accel: np.ndarray | None = None
    _step: np.ndarray = field(init=False, repr=False, compare=False)  # velocity * ts
    _dd: np.ndarray | None = field(init=False, repr=False, compare=False)  # accel * ts²

    def __post_init__(self) -> None:
        object.__setattr__(self, "_step", self.velocity * self.ts)
        dd = None if self.accel is None else self.accel * (self.ts * self.ts)
        object.__setattr__(self, "_dd", dd)
        if not (self.ts > 0 and math.isfinite(self.ts)):
            raise ConfigError(f"ts: {self.ts} out of range (allowed: finite > 0 [s])")
        if not np.all(self.velocity > 0):
            raise ConfigError(
                f"velocity limits: {self.velocity.tolist()} (allowed: > 0 [rad/s], or inf)"
            )

    @classmethod
    def of_run(
        cls,
        lower: np.ndarray,
        upper: np.ndarray,
        urdf_velocity: np.ndarray,
        config: RunConfig,
    ) -> Limits:
        """Build the set from a robot's limits and a run's options.

        Args:
            lower: Lower position limits, shape (m,).
            upper: Upper position limits, shape (m,).
            urdf_velocity: The URDF's velocity limits, shape (m,) (inf where none).
            config: A :class:`~baornn_cli.inputs.config.RunConfig` (``ts``,
                ``velocity_limits``, ``velocity_scale``, ``accel_limits``).

        Raises:
            ConfigError: ``accel_limits`` has neither one value nor one per joint.
        """
        m = len(lower)
        on = config.velocity_limits
        velocity = config.velocity_scale * urdf_velocity if on else np.full(m, math.inf)
        accel = None
        if config.accel_limits is not None:
            accel = per_joint(config.accel_limits, m, config.origin("accel_limits"))
        return cls(lower, upper, config.ts, np.asarray(velocity, dtype=float), accel)

    @property
    def step(self) -> np.ndarray:
        """Largest joint move per step ``velocity * Ts`` [rad or m], shape (m,)."""
        return self._step

    @property
    def active(self) -> bool:
        """Whether the set bounds steps at all (a finite velocity limit, or accelerations)."""
        return self.accel is not None or bool(np.isfinite(self.velocity).any())

    def box(self, q: np.ndarray, dq_prev: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The velocity and acceleration box of ``q_{k+1}``: ``(lo, hi)``, shapes (m,).

        Args:
            q: ``q_k``, shape (m,).
            dq_prev: The previous executed step ``q_k - q_{k-1}``, shape (m,).
        """
        step, dd = self._step, self._dd
        lo, hi = q - step, q + step
        if dd is not None:
            coast = q + dq_prev  # q_{k+1} at the previous step's velocity
            np.maximum(lo, coast - dd, out=lo)
            np.minimum(hi, coast + dd, out=hi)
        return lo, hi

    def clip(self, q_next: np.ndarray, box: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """``P_Omega``: clip ``q_next`` (in place) into ``box``, then the position limits."""
        return clip_into(clip_into(q_next, *box), self.lower, self.upper)


def clip_into(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``np.clip(q, lo, hi, out=q)`` as its two ufuncs.

    The same values, without ``np.clip``'s Python wrapper (a few µs a call, on the hot path
    of a limited step).
    """
    return np.minimum(np.maximum(q, lo, out=q), hi, out=q)


class StepLimiter:
    """Applies :class:`Limits` to one controller's steps, remembering the previous step.

    Call :meth:`start` with ``q_k`` at the start of each control step; :meth:`clip` then
    projects any proposed ``q_{k+1}`` onto the set.
    """

    __slots__ = ("_box", "_last", "limits")

    def __init__(self, limits: Limits) -> None:
        """Create the limiter; the arm is taken to be at rest before its first step."""
        self.limits = limits
        self._last: np.ndarray | None = None
        self._box: tuple[np.ndarray, np.ndarray] | None = None

    def start(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Begin the step from ``q`` (``q_k``); return its box (see :meth:`Limits.box`)."""
        last = q if self._last is None else self._last
        self._last = q.copy()
        self._box = self.limits.box(q, q - last)
        return self._box

    def clip(self, q_next: np.ndarray) -> np.ndarray:
        """Project ``q_next`` (in place) onto the set of the step :meth:`start` began."""
        if self._box is None:
            raise RuntimeError("StepLimiter.clip before start")
        return self.limits.clip(q_next, self._box)


def per_joint(values: Sequence[float], m: int, where: str) -> np.ndarray:
    """One value for every joint, or one per joint, as an (m,) array.

    Raises:
        ConfigError: Neither one value nor ``m`` values (naming ``where``).
    """
    if len(values) == 1:
        return np.full(m, float(values[0]))
    if len(values) != m:
        raise ConfigError(
            f"{where}: {len(values)} values for {m} joints "
            f"(allowed: one value for every joint, or {m} values, one per joint)"
        )
    return np.array(values, dtype=float)
