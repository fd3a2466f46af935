"""BAORNN: beetle-antennae search as a recurrent network (paper eqs. 14–23, Algorithm 1).

Each control step draws a unit direction ``b``, evaluates the objective at the two antennae
``q ± lambda_k b`` (projected onto the feasible set, eq. 16), steps ``delta_k`` away from the
worse antenna (eq. 18) and keeps the candidate only if it improves the objective (eqs. 19–21).
The objective at the current configuration is re-evaluated against the current reference
every step (PAPER.md decision 1): the reference moves, a stale ``g_k`` freezes the arm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baornn_cli.controllers.base import StepOutput
from baornn_cli.errors import ConfigError
from baornn_cli.objective import Objective, State


@dataclass(frozen=True, slots=True)
class BaornnGains:
    """Step-size law of BAORNN (eqs. 22, 23).

    Attributes:
        c1: Antenna gain: ``lambda_k = c1 * sqrt(g_k)``; proportional to the sampling time.
        c2: Step ratio: ``delta_k = c2 * lambda_k`` (the paper suggests [1, 3]).
        iterations: Search iterations per control step (the paper: 1).
        antenna_from_tracking: Size the antennae from the tracking term only, so the
            penalty's floor on ``g`` does not cause a ripple (PAPER.md decision 6).
    """

    c1: float = 0.002
    c2: float = 2.0
    iterations: int = 1
    antenna_from_tracking: bool = False

    def __post_init__(self) -> None:
        if not (self.c1 > 0 and math.isfinite(self.c1)):
            raise ConfigError(f"c1: {self.c1} is out of range (allowed: finite > 0)")
        if not (self.c2 > 0 and math.isfinite(self.c2)):
            raise ConfigError(f"c2: {self.c2} is out of range (allowed: finite > 0)")
        if self.iterations < 1:
            raise ConfigError(f"iterations: {self.iterations} is out of range (allowed: >= 1)")


class Baornn:
    """The BAORNN controller. Knows an objective and joint limits, not a robot."""

    name = "baornn"

    def __init__(self, objective: Objective, gains: BaornnGains, rng: np.random.Generator):
        """Create the controller.

        Args:
            objective: The objective to minimise (owns the joint limits).
            gains: Step-size law.
            rng: Source of the search directions; the only randomness used.
        """
        self.objective = objective
        self.gains = gains
        self.rng = rng
        self._lower = objective.lower
        self._upper = objective.upper
        self._m = len(self._lower)
        # The optimised objective bounds configurations near the current state and queries
        # few exact distances; results are identical (see baornn_cli.objective).
        self._near = bool(getattr(objective, "optimised", False))

    def _clipped(self, q: np.ndarray) -> np.ndarray:
        """``q`` clipped to the joint limits, in place (``np.clip`` without its overhead)."""
        np.maximum(q, self._lower, out=q)
        return np.minimum(q, self._upper, out=q)

    def _points(self, q_k: np.ndarray, b: np.ndarray, steps: list[float]) -> np.ndarray:
        """``clip(q_k + s b)`` for each step s, shape (len(steps), m).

        ``s = lambda, -lambda`` are the antennae (eq. 15), ``s = -delta * direction`` the
        candidate (eq. 18).
        """
        Q = np.multiply.outer(steps, b)
        Q += q_k
        return self._clipped(Q)

    def _project(self, q_k: np.ndarray, state_k: State, q: np.ndarray) -> State:
        """P_Omega (eq. 16): clip to the joint limits; an infeasible point collapses to q_k."""
        s = self.objective.state(self._clipped(q))
        return s if s.feasible else state_k

    def _antennae(self, state: State, x_ref: np.ndarray) -> tuple[float, float, float, np.ndarray]:
        """``g_k``, ``lambda_k``, ``delta_k`` (eqs. 22, 23) and the unit direction ``b``."""
        obj = self.objective
        g_k = obj.value(state, x_ref)
        size = obj.tracking(state, x_ref) if self.gains.antenna_from_tracking else g_k
        lam = self.gains.c1 * math.sqrt(size) if math.isfinite(size) else 0.0
        delta = self.gains.c2 * lam
        b = self.rng.standard_normal(self._m)
        b /= math.sqrt(float(b @ b))
        return g_k, lam, delta, b

    def _iterate(self, state: State, x_ref: np.ndarray) -> tuple[State, bool, float, float, float]:
        """One search iteration (eqs. 15–21); every evaluation exact unless optimised.

        With an optimised objective this is :meth:`_iterate_near` (same result, bit for
        bit); the code below is the plain path, the reference for the identity test.
        """
        if self._near:
            return self._iterate_near(state, x_ref)
        obj = self.objective
        g_k, lam, delta, b = self._antennae(state, x_ref)
        q_k = state.q
        s_l, s_r = obj.states(self._points(q_k, b, [lam, -lam]))
        g_l = obj.value(s_l, x_ref) if s_l.feasible else g_k
        g_r = obj.value(s_r, x_ref) if s_r.feasible else g_k
        direction = float(np.sign(g_l - g_r))
        if direction == 0.0 or lam == 0.0:
            return state, False, g_k, lam, delta
        cand = self._project(q_k, state, q_k - delta * direction * b)
        g_c = obj.value(cand, x_ref)
        if cand is not state and g_c < g_k:
            return cand, True, g_c, lam, delta
        return state, False, g_k, lam, delta

    def _iterate_near(
        self, state: State, x_ref: np.ndarray
    ) -> tuple[State, bool, float, float, float]:
        """:meth:`_iterate` with decisions from rigorous bounds: the same result, bit for bit.

        Every comparison of the plain path is decided from bounds that enclose the exact
        values (:meth:`Objective.value_bounds`, :meth:`Objective.feasibility`) and made
        exact only where the bounds overlap; every number that is returned or feeds the
        next step (``g_k``, the accepted state and its objective) is exact.
        """
        obj = self.objective
        g_k, lam, delta, b = self._antennae(state, x_ref)
        q_k = state.q
        # The antennae and both possible candidates (direction +-1), bounded in one batch.
        Q = self._points(q_k, b, [lam, -lam, -delta, delta])
        local = obj.local_bounds(state, Q, x_ref, [lam, lam, delta, delta], b)
        if local is not None:
            decided = self._decide_local(state, x_ref, g_k, lam, delta, Q, *local)
            if decided is not None:
                return decided
        s_l, s_r, c_plus, c_minus = obj.nearby(state, Q)
        direction = self._direction(s_l, s_r, g_k, x_ref)
        if direction == 0.0 or lam == 0.0:
            return state, False, g_k, lam, delta
        if math.isnan(direction):  # both antennae at inf: the plain path's candidate
            cand = self._project(q_k, state, q_k - delta * direction * b)
            g_c = obj.value(cand, x_ref)
            if cand is not state and g_c < g_k:
                return cand, True, g_c, lam, delta
            return state, False, g_k, lam, delta
        cand = c_plus if direction > 0 else c_minus
        if cand is state or not self._feasible(cand) or not self._improves(cand, g_k, x_ref):
            return state, False, g_k, lam, delta
        obj.accept(cand)  # exact, all links: logged, and the next base
        return cand, True, obj.value(cand, x_ref), lam, delta

    def _decide_local(
        self,
        state: State,
        x_ref: np.ndarray,
        g_k: float,
        lam: float,
        delta: float,
        Q: np.ndarray,
        g_lo: list[float],
        g_hi: list[float],
        feas: list[bool | None],
    ) -> tuple[State, bool, float, float, float] | None:
        """The plain path's iteration decided from local-model bounds; None if they cannot tell.

        Rows of ``Q``: the two antennae, then the candidates for direction +1 and -1.

        The direction and the rejections the bounds prove come from the bounds; any other
        candidate is evaluated exactly (with all links: if it improves, it is the next state).
        """
        reject = state, False, g_k, lam, delta
        if lam == 0.0:
            return reject
        f_l, f_r = feas[0], feas[1]
        if f_l is None or f_r is None:
            return None
        lo_l, hi_l = (g_lo[0], g_hi[0]) if f_l else (g_k, g_k)
        lo_r, hi_r = (g_lo[1], g_hi[1]) if f_r else (g_k, g_k)
        if lo_l > hi_r:
            c = 2
        elif hi_l < lo_r:
            c = 3
        elif not (f_l or f_r):  # both antennae at g_k: sign 0
            return reject
        else:
            return None
        obj = self.objective
        q_c = Q[c]
        if q_c.tobytes() == state.q.tobytes() or feas[c] is False or g_lo[c] >= g_k:
            return reject  # the candidate is the state itself, infeasible, or no better
        cand = obj.exact_state(q_c)  # the next state if it improves: all links exact
        g_c = obj.value(cand, x_ref)
        if not (cand.feasible and g_c < g_k):
            return reject
        obj.accept(cand)  # the next base
        return cand, True, g_c, lam, delta

    def _feasible(self, s: State) -> bool:
        """``s.feasible`` of the plain path, from bounds if they decide."""
        f = self.objective.feasibility(s)
        if f is None:
            self.objective.refine([s])
            return s.feasible
        return f

    def _improves(self, s: State, g_k: float, x_ref: np.ndarray) -> bool:
        """``value(s) < g_k`` of the plain path, from bounds if they decide."""
        lo, hi = self.objective.value_bounds(s, x_ref)
        if lo == hi:  # exact
            return lo < g_k
        if lo >= g_k:
            return False
        if hi < g_k:
            return True
        self.objective.refine([s])
        return self.objective.value(s, x_ref) < g_k

    def _direction(self, s_l: State, s_r: State, g_k: float, x_ref: np.ndarray) -> float:
        """``sign(g_l - g_r)`` of the plain path, decided from bounds where they suffice.

        ``g`` of an antenna is its objective if feasible, else ``g_k`` (a point). When
        the bounds of ``g_l`` and ``g_r`` are disjoint, the sign of the exact difference
        is that of the bounds (floating-point ``a - b > 0`` iff ``a > b``); otherwise the
        antennae are made exact and the plain expression is evaluated.
        """
        obj = self.objective
        while True:
            undecided = [s for s in (s_l, s_r) if obj.feasibility(s) is None]
            if undecided:
                obj.refine(undecided)
            lo_l, hi_l = obj.value_bounds(s_l, x_ref) if obj.feasibility(s_l) else (g_k, g_k)
            lo_r, hi_r = obj.value_bounds(s_r, x_ref) if obj.feasibility(s_r) else (g_k, g_k)
            if lo_l == hi_l and lo_r == hi_r:  # exact values: the plain expression
                return float(np.sign(lo_l - lo_r))
            if lo_l > hi_r:
                return 1.0
            if hi_l < lo_r:
                return -1.0
            obj.refine([s_l, s_r])

    def step(self, q: np.ndarray, x_ref: np.ndarray, xdot_ref: np.ndarray) -> StepOutput:
        """Run ``iterations`` search iterations against the reference of this step.

        Args:
            q: Current joint positions, shape (m,).
            x_ref: Reference position of this step [m], shape (3,).
            xdot_ref: Unused (BAORNN is position-level); part of the common interface.
        """
        state = self.objective.state(q)
        accepted = False
        g, lam, delta = 0.0, 0.0, 0.0
        for _ in range(self.gains.iterations):
            state, moved, g, lam, delta = self._iterate(state, x_ref)
            accepted |= moved
        return StepOutput(
            q=state.q if accepted else q,
            accepted=accepted,
            objective=g,
            antenna_length=lam,
            step_size=delta,
        )
