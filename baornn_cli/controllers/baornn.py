"""BAORNN: beetle-antennae search as a recurrent network (paper eqs. 14–23, Algorithm 1).

Each control step draws a unit direction ``b``, evaluates the objective at the two antennae
``q ± lambda_k b`` (projected onto the feasible set, eq. 16), steps ``delta_k`` away from the
worse antenna (eq. 18) and keeps the candidate only if it improves the objective (eqs. 19–21).
The objective at the current configuration is re-evaluated against the current reference
every step (PAPER.md decision 1): the reference moves, a stale ``g_k`` freezes the arm.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from itertools import islice

import numpy as np

from baornn_cli.controllers.base import StepOutput
from baornn_cli.errors import ConfigError
from baornn_cli.local_model import D_CAP, Columns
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


#: Control steps a plan bounds at once (a plan ends earlier when the state moves).
PLAN_STEPS = 6
#: Running acceptance rate above which steps skip the local models: when most steps move,
#: a new state's model and plan are rarely used, and one batched FK costs less.
PLAN_MAX_ACCEPTANCE = 0.5


@dataclass(slots=True)
class _Plan:
    """The coming steps' antennae and candidates, bounded at once from one base state.

    Most steps are rejected and leave the state as it is; so when the controller arrives
    at a state it bounds the next :data:`PLAN_STEPS` steps' four points each (one local
    model evaluation, :meth:`Objective.local_columns`), as if the state stayed. A step uses
    its entry only if its state, reference and direction are the planned ones (its
    ``g_k``, ``lambda_k`` and ``delta_k`` are then the planned ones too: the same function
    of the same numbers, :meth:`Baornn._step_law`).

    Attributes:
        base: The state the plan starts from.
        keys: Each step's reference (bytes).
        dirs: Each step's direction ``b`` (the objects the steps will draw).
        Q: Per step the antennae, then the candidates for direction +1 and -1, (4K, m).
        cols: The local model at the rows of ``Q``.
        next: Index of the next step's entry.
    """

    base: State
    keys: list[bytes]
    dirs: list[np.ndarray]
    Q: np.ndarray
    cols: Columns
    next: int = 0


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
        self._ahead = gains.iterations == 1  # plans reach ahead (one iteration per step)
        self._plan: _Plan | None = None
        self._upcoming = np.zeros((0, 3))
        self._dirs: deque[np.ndarray] = deque()  # directions drawn ahead, in draw order
        self._acceptance = 0.0  # running mean of accepted iterations (over ~32)

    def lookahead(self, x_refs: np.ndarray) -> None:
        """Give the references of the steps after the next :meth:`step` (any number).

        Used only to bound coming steps ahead (:class:`_Plan`); results do not depend on it.

        Args:
            x_refs: References [m], shape (n, 3), the first for the step after the next.
        """
        self._upcoming = x_refs

    def _clipped(self, q: np.ndarray) -> np.ndarray:
        """``q`` clipped to the joint limits, in place (``np.clip`` without its overhead)."""
        np.maximum(q, self._lower, out=q)
        return np.minimum(q, self._upper, out=q)

    def _points(self, q_k: np.ndarray, b: np.ndarray, steps: list[float]) -> np.ndarray:
        """``clip(q_k + s b)`` for each step s, shape (len(steps), m).

        ``s = lambda, -lambda`` are the antennae (eq. 15), ``s = -delta * direction`` the
        candidate (eq. 18). ``b`` is one direction (m,) or one per step (len(steps), m).
        """
        Q = np.asarray(steps)[:, None] * b
        Q += q_k
        return self._clipped(Q)

    def _project(self, q_k: np.ndarray, state_k: State, q: np.ndarray) -> State:
        """P_Omega (eq. 16): clip to the joint limits; an infeasible point collapses to q_k."""
        s = self.objective.state(self._clipped(q))
        return s if s.feasible else state_k

    def _antennae(self, state: State, x_ref: np.ndarray) -> tuple[float, float, float, np.ndarray]:
        """``g_k``, ``lambda_k``, ``delta_k`` (eqs. 22, 23) and the unit direction ``b``."""
        b = self._dirs.popleft() if self._dirs else self._draw()
        return (*self._step_law(state, x_ref), b)

    def _step_law(self, state: State, x_ref: np.ndarray) -> tuple[float, float, float]:
        """``g_k = value(state)``, ``lambda_k = c1 sqrt(g_k)`` and ``delta_k = c2 lambda_k``."""
        e = self.objective.tracking(state, x_ref)
        g_k = e + state.penalty  # Objective.value
        size = e if self.gains.antenna_from_tracking else g_k
        lam = self.gains.c1 * math.sqrt(size) if math.isfinite(size) else 0.0
        return g_k, lam, self.gains.c2 * lam

    def _draw(self) -> np.ndarray:
        """A unit direction from the generator (one draw of m normals)."""
        b = self.rng.standard_normal(self._m)
        b /= math.sqrt(float(b @ b))
        return b

    def _peek(self, n: int) -> list[np.ndarray]:
        """The next n directions (drawn now if needed; steps then take them in order)."""
        while len(self._dirs) < n:
            self._dirs.append(self._draw())
        return list(islice(self._dirs, n))

    def _make_plan(self, base: State, X: np.ndarray, dirs: list[np.ndarray]) -> _Plan | None:
        """Bound the coming steps from ``base`` (references X (K, 3), directions ``dirs``).

        The plan ends before the first step beyond the local model's reach; None if that
        is the first.
        """
        B = np.array(dirs)
        a = np.abs(B)
        keys, steps = [], []
        for x, l1 in zip(X, a.sum(axis=1).tolist(), strict=True):
            _, lam, delta = self._step_law(base, x)
            if max(lam, delta) * l1 > D_CAP:
                break
            keys.append(x.tobytes())
            steps += [lam, -lam, -delta, delta]
        K = len(keys)
        if not K:
            return None
        Q = self._points(base.q, np.repeat(B[:K], 4, axis=0), steps)
        cols = self.objective.local_columns(base, Q, a[:K], np.abs(steps))
        return None if cols is None else _Plan(base, keys, dirs[:K], Q, cols)

    def _planned(self, state: State, x_ref: np.ndarray, b: np.ndarray) -> tuple[_Plan, int] | None:
        """This step's entry in the current plan (a new plan if it has none), or None."""
        plan = self._plan
        if plan is not None and plan.base is state and plan.next < len(plan.keys):
            j = plan.next
            if plan.dirs[j] is b and plan.keys[j] == x_ref.tobytes():
                plan.next = j + 1
                return plan, j
        upcoming = self._upcoming[: PLAN_STEPS - 1] if self._ahead else self._upcoming[:0]
        X = np.vstack([x_ref, upcoming])
        plan = self._plan = self._make_plan(state, X, [b, *self._peek(len(upcoming))])
        if plan is None:
            return None
        plan.next = 1
        return plan, 0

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
        values and made exact only where the bounds overlap: first the plan's local-model
        bounds (:meth:`_decide_local`), else bounded nearby states
        (:meth:`Objective.value_bounds`, :meth:`Objective.feasibility`). Every number that
        is returned or feeds the next step (``g_k``, the accepted state and its objective)
        is exact.
        """
        obj = self.objective
        g_k, lam, delta, b = self._antennae(state, x_ref)
        q_k = state.q
        # The antennae and both possible candidates (direction +-1), bounded in one batch:
        # from the plan (local model, no FK), else from nearby exact states.
        planning = self._acceptance < PLAN_MAX_ACCEPTANCE
        planned = self._planned(state, x_ref, b) if planning else None
        if planned is not None:
            plan, j = planned
            Q = plan.Q[4 * j : 4 * j + 4]
            decided = self._decide_local(state, x_ref, g_k, lam, delta, Q, plan.cols, 4 * j)
            if decided is not None:
                return decided
        else:
            Q = self._points(q_k, b, [lam, -lam, -delta, delta])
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
        cols: Columns,
        n0: int,
    ) -> tuple[State, bool, float, float, float] | None:
        """The plain path's iteration decided from local-model bounds; None if they cannot tell.

        Rows of ``Q`` (and columns ``n0...`` of ``cols``): the two antennae, then the
        candidates for direction +1 and -1. The direction comes from the bounds, or else
        from the exact antennae (the plain path's evaluation); rejections the bounds prove
        come from the bounds; any other candidate is evaluated exactly (with all links: if
        it improves, it is the next state).
        """
        reject = state, False, g_k, lam, delta
        if lam == 0.0:
            return reject
        obj = self.objective
        xr = x_ref.tolist()
        direction = self._local_direction(
            g_k, obj.column_bounds(cols, n0, xr), obj.column_bounds(cols, n0 + 1, xr)
        )
        if direction is None:  # the plain path's exact antennae decide
            s_l, s_r = obj.near_states(state, Q[:2])
            g_l = obj.value(s_l, x_ref) if s_l.feasible else g_k
            g_r = obj.value(s_r, x_ref) if s_r.feasible else g_k
            direction = float(np.sign(g_l - g_r))
            if math.isnan(direction):
                return None
        if direction == 0.0:
            return reject
        c = 2 if direction > 0 else 3
        q_c = Q[c]
        g_lo, _, feasible = obj.column_bounds(cols, n0 + c, xr)
        if q_c.tobytes() == state.q.tobytes() or feasible is False or g_lo >= g_k:
            return reject  # the candidate is the state itself, infeasible, or no better
        cand = obj.exact_state(q_c)  # the next state if it improves: all links exact
        g_c = obj.value(cand, x_ref)
        if not (cand.feasible and g_c < g_k):
            return reject
        # The next base (exact_state accepted it); its plan is part of moving there.
        if self._ahead and len(self._upcoming) and self._acceptance < PLAN_MAX_ACCEPTANCE:
            X = self._upcoming[:PLAN_STEPS]
            self._plan = self._make_plan(cand, X, self._peek(len(X)))
        return cand, True, g_c, lam, delta

    @staticmethod
    def _local_direction(
        g_k: float, left: tuple[float, float, bool | None], right: tuple[float, float, bool | None]
    ) -> float | None:
        """``sign(g_l - g_r)`` from the antennae's ``(g_lo, g_hi, feasible)``; None if unsure.

        An infeasible antenna counts as ``g_k``, as in the plain path.
        """
        lo_l, hi_l, f_l = left
        lo_r, hi_r, f_r = right
        if f_l is None or f_r is None:
            return None
        if not f_l:
            lo_l = hi_l = g_k
        if not f_r:
            lo_r = hi_r = g_k
        if lo_l > hi_r:
            return 1.0
        if hi_l < lo_r:
            return -1.0
        return 0.0 if not (f_l or f_r) else None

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
            self._acceptance += (moved - self._acceptance) / 32
        return StepOutput(
            q=state.q if accepted else q,
            accepted=accepted,
            objective=g,
            antenna_length=lam,
            step_size=delta,
        )
