"""BAORNN: beetle-antennae search as a recurrent network (paper eqs. 14–23, Algorithm 1).

docs/method.md, "The BAORNN update (Algorithm 1)", maps each step below to this code;
"Decisions the paper leaves open" says why ``g_k`` is re-evaluated and how antennae are sized.

Each iteration, at the current configuration ``q_k`` against the reference ``x_ref``:

1. ``g_k = g(q_k, x_ref)``, ``lambda_k = c1 sqrt(g_k)``, ``delta_k = c2 lambda_k`` (22, 23);
2. draw a unit direction ``b`` (a normalised standard normal);
3. antennae ``P(q_k + lambda_k b)`` and ``P(q_k - lambda_k b)`` (14–17);
4. candidate ``P(q_k - delta_k sign(g_L - g_R) b)``, away from the worse antenna (18);
5. keep the candidate only if ``g`` improves (19–21).

``P`` is the projection onto the feasible set (16): clip to the joint limits; a point that
violates a distance constraint (``d_min``, and ``d_self`` with self-collision) collapses to
``q_k``. ``g_k`` is re-evaluated every step against the moving reference (a stale ``g_k``
freezes the arm); its distance part is reused while ``q_k`` is unchanged and the obstacles
stand still. **Moving obstacles**: one that comes within ``d_min`` of a resting ``q_k`` makes
``q_k`` infeasible; an antenna collapsed to it then counts as worse (``g = inf``) and step 5
keeps any feasible candidate, better or not (the arm gives way; else ``q_k`` stays).

**Velocity and acceleration limits** (:mod:`baornn_cli.control.limits`): the candidate of
step 4 is first clipped into the step's box (``|q' - q_k| <= s v_max Ts``, and with
acceleration limits ``|q' - 2 q_k + q_{k-1}| <= A Ts²``), then projected as above, so step 5
judges the step the arm would execute. The antennae are virtual and are not clipped. With
acceleration limits, holding still after a fast step would break the bound: a rejected step
then brakes (the point of the box nearest ``q_k``), if that point is feasible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baornn_cli.control.base import StepOutput
from baornn_cli.control.limits import Limits, StepLimiter, clip_into
from baornn_cli.control.objective import Objective, State
from baornn_cli.errors import ConfigError


@dataclass(frozen=True, slots=True)
class BaornnGains:
    """Step-size law of BAORNN (eqs. 22, 23).

    Attributes:
        c1: Antenna gain: ``lambda_k = c1 * sqrt(g_k)``; proportional to the sampling time.
        c2: Step ratio: ``delta_k = c2 * lambda_k`` (the paper suggests [1, 3]).
        iterations: Search iterations per control step (the paper: 1).
        antenna_from_tracking: Size the antennae from the tracking term only, so the
            penalty's floor on ``g`` does not cause a ripple.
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
    applies_limits = True  # the candidate goes through the run's limits (module docstring)

    def __init__(
        self,
        objective: Objective,
        gains: BaornnGains,
        rng: np.random.Generator,
        limits: Limits | None = None,
    ):
        """Create the controller; ``rng`` gives the directions, the only randomness used.

        ``limits``: the run's velocity and acceleration limits; None: position limits only.
        """
        self.objective = objective
        self.gains = gains
        self.rng = rng
        self._state: State | None = None  # the current configuration's state
        self._moving = getattr(objective, "moving", False)  # obstacles move: no state lasts
        self._directions = np.zeros((0, len(objective.lower)))  # drawn ahead, in draw order
        self._margin: tuple[np.ndarray | None, float] = (None, 0.0)  # a q's distance to a limit
        self._limits = limits if limits is not None and limits.active else None
        self._limiter: StepLimiter | None = None  # acceleration limits: the previous step
        # Velocity limits alone, one iteration: the clip is needed only when the step
        # delta_k b leaves the box, i.e. delta_k max_i |b_i| / (v_i Ts) > 1; that maximum is
        # computed with each batch of directions (``_reach``), so most steps skip the clip.
        self._step: np.ndarray | None = None
        self._reach: list[float] = []  # max_i |b_i| / step_i of the directions drawn, reversed
        self._b_reach = math.inf  # that of the current direction (inf: always clip)
        if self._limits is not None:
            if self._limits.accel is not None:
                self._limiter = StepLimiter(self._limits)
            elif gains.iterations == 1:
                self._step = self._limits.step
        self._box: tuple[np.ndarray, np.ndarray] | None = None  # this step's box, when needed
        self._q_k = np.zeros(0)  # the configuration this step started from

    def step(self, q: np.ndarray, x_ref: np.ndarray, xdot_ref: np.ndarray) -> StepOutput:
        """Run ``iterations`` search iterations against the reference of this step.

        Args:
            q: Current joint positions, shape (m,).
            x_ref: Reference position of this step [m], shape (3,).
            xdot_ref: Unused (BAORNN is position-level); part of the common interface.
        """
        state = self._state  # the one cache: an unchanged configuration in a still scene
        if state is None or state.q is not q or self._moving:
            state = self.objective.state(q)
        if self._limits is not None:
            self._q_k = q
            self._box = None if self._limiter is None else self._limiter.start(q)
        accepted, g, lam, delta = False, 0.0, 0.0, 0.0
        x = x_ref.tolist()  # three floats: the objective's tracking term is one math.dist
        for _ in range(self.gains.iterations):
            state, moved, g, lam, delta = self._iterate(state, x)
            accepted |= moved
        if not accepted and self._limiter is not None:
            state, g = self._brake(state, x, g)
            self._state = state
            return StepOutput(state.q, False, g, lam, delta, state)
        self._state = state
        return StepOutput(state.q if accepted else q, accepted, g, lam, delta, state)

    def _clip_step(self, q: np.ndarray) -> np.ndarray:
        """Clip a candidate (in place) into this step's velocity/acceleration box."""
        box = self._box
        if box is None:  # velocity limits only: the box of q_k, made when first needed
            assert self._limits is not None
            step = self._limits.step
            box = self._box = (self._q_k - step, self._q_k + step)
        return clip_into(q, box[0], box[1])

    def _brake(self, state: State, x_ref: list[float], g: float) -> tuple[State, float]:
        """A rejected step under acceleration limits: the box's point nearest ``q_k``.

        Returns that point's state and ``g`` if it is feasible (or ``q_k`` is in the box),
        else ``state`` and ``g`` unchanged (the distance constraint wins over the bound).
        """
        assert self._box is not None
        q = clip_into(state.q.copy(), self._box[0], self._box[1])
        if not (q != state.q).any():  # q_k is in the box (np.array_equal, less its wrapper)
            return state, g
        clip_into(q, self.objective.lower, self.objective.upper)
        braked = self.objective.state(q)
        if not braked.feasible:
            return state, g
        return braked, self.objective.value(braked, x_ref)

    def _iterate(self, state: State, x_ref: list[float]) -> tuple[State, bool, float, float, float]:
        """One search iteration (eqs. 14–21): ``(state, moved, g, lambda_k, delta_k)``."""
        obj = self.objective
        g_k = obj.value(state, x_ref)
        size = obj.tracking(state, x_ref) if self.gains.antenna_from_tracking else g_k
        lam = self.gains.c1 * math.sqrt(size) if math.isfinite(size) else 0.0
        delta = self.gains.c2 * lam
        b = self._direction()
        clip = self._limit_within(state, max(lam, delta))
        antenna = lam * b
        left = self._project(state, state.q + antenna, clip)
        right = self._project(state, state.q - antenna, clip)
        g_l, g_r = obj.value(left, x_ref), obj.value(right, x_ref)
        if not state.feasible:  # q_k infeasible (a moving obstacle): so are antennae at q_k
            g_l, g_r = (math.inf if a is state else g for a, g in ((left, g_l), (right, g_r)))
        direction = 1.0 if g_l > g_r else -1.0 if g_l < g_r else 0.0  # sign(g_L - g_R)
        if lam == 0.0 or direction == 0.0:  # no step, a tie, or both antennae in contact
            return state, False, g_k, lam, delta
        q_c = state.q - (delta * direction) * b
        if self._limits is not None and delta * self._b_reach > 1.0:  # it leaves the box
            q_c = self._clip_step(q_c)
        candidate = self._project(state, q_c, clip)
        g_c = obj.value(candidate, x_ref)
        if candidate is not state and (g_c < g_k or not state.feasible):  # (21)
            return candidate, True, g_c, lam, delta
        return state, False, g_k, lam, delta

    def _limit_within(self, state: State, step: float) -> bool:
        """Whether a joint limit lies within ``step`` (+1 nm for rounding) of ``state.q``.

        If not, no point ``q_k + s b`` with ``|s| <= step`` needs clipping (``|b_i| <= 1``).
        """
        if self._margin[0] is not state.q:
            q, lower, upper = state.q, self.objective.lower, self.objective.upper
            self._margin = q, min(np.minimum(q - lower, upper - q).tolist())
        return step + 1e-9 >= self._margin[1]

    def _direction(self) -> np.ndarray:
        """A random unit direction in joint space: m standard normals, normalised.

        Drawn 256 at a time (the generator gives the same numbers in the same order as 256
        draws of m; one call costs about what one draw does).
        """
        if not len(self._directions):
            B = self.rng.standard_normal((256, self._directions.shape[1]))
            self._directions = B / np.sqrt(np.einsum("ij,ij->i", B, B))[:, None]
            if self._step is not None:
                self._reach = (np.abs(self._directions) / self._step).max(axis=1).tolist()[::-1]
        b, self._directions = self._directions[0], self._directions[1:]
        if self._step is not None:
            self._b_reach = self._reach.pop()
        return b

    def _project(self, state: State, q: np.ndarray, clip: bool) -> State:
        """P_Omega (eq. 16): clip ``q`` to the joint limits; infeasible points give ``state``.

        ``clip`` False: ``q`` is known to be inside the limits (:meth:`_limit_within`).
        """
        if clip:
            np.maximum(q, self.objective.lower, out=q)
            np.minimum(q, self.objective.upper, out=q)
        s = self.objective.state(q)
        return s if s.feasible else state
