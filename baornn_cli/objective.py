"""The BAORNN objective (paper eqs. 11–13) and the geometry it needs, cached per configuration.

``g(q, x_ref) = ||x_ref - f(q)|| + Lambda / (min_i d_i(q))^beta``

Distances depend only on the configuration (obstacles are static), so the geometric part of an
evaluation is computed once per distinct ``q`` and kept in a small cache; re-evaluating ``g`` for
an unchanged ``q`` against a moved reference costs only the tracking term.

**Optimised path** (``optimised=True``, used by BAORNN; bit-identical to the plain path):

- *Local models* (:meth:`Objective.local_columns`, :mod:`baornn_cli.local_model`): around
  the current state the end effector, the carried witness points and the links' supports
  along the certificates' slab normals are linear in the joint step, up to a rigorous
  second-order remainder. With no FK and no distance query this bounds the tracking term
  and the minimum distance of any nearby configuration to a few µm; the controller
  decides almost every comparison from these bounds (and bounds its coming steps at once,
  when it arrives at a state). Where they overlap it evaluates exactly
  (:meth:`Objective.near_states`: FK, and the exact distance of the links that can be
  closest, the others lying provably above).
- *Bounded states* (:meth:`Objective.nearby`), for steps beyond a local model's reach or
  scenes it does not cover (several or rounded obstacles, prismatic joints): one batched FK,
  then every link's exact distance bounded from the current state's witnesses
  (:mod:`baornn_cli.nearby`), and :meth:`Objective.refine` where bounds overlap.
- Every exact distance is the same per-pair function as the plain path's
  (:meth:`CollisionWorld.pair_distances`), so the minimum distance — the only distance in
  ``g`` and the constraint — is the same number.
- An accepted state gets all links exact (:meth:`Objective.exact_state`,
  :meth:`Objective.accept`): the log needs them, and they are the base of the next bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from baornn_cli.collision import CollisionWorld, Witnesses
from baornn_cli.local_model import Columns, LocalModel, build_model, link_constants, local_columns
from baornn_cli.nearby import (
    computed_bounds,
    distance_intervals,
    penalty_bounds,
    witness_bounds,
    witness_in_link_frames,
)
from baornn_cli.robot import Robot


@dataclass(frozen=True, slots=True)
class ObjectiveParams:
    """Weights of the objective and the distance constraint.

    Attributes:
        Lambda: Weight of the clearance penalty; 0 switches avoidance off.
        beta: Exponent of the minimum distance in the penalty.
        dmin: Minimum admissible link–obstacle distance [m] (constraint 12).
        dmin_constraint: Whether configurations with ``min d <= dmin`` are infeasible.
    """

    Lambda: float
    beta: float
    dmin: float
    dmin_constraint: bool


@dataclass(slots=True)
class State:
    """Geometry of one configuration: what the objective and the log need.

    Attributes:
        q: Joint positions [rad or m], shape (m,).
        poses: World poses of every robot frame, shape (F, 4, 4).
        x_ee: End-effector position [m], shape (3,).
        min_distance: Exact minimum link–obstacle distance [m] (nan if not needed).
        closest_link: Index (in collision-link order) of the closest link, -1 if unknown.
        penalty: ``Lambda / min_distance**beta`` (inf in contact with Lambda > 0).
        feasible: Whether the distance constraint holds.
        link_distances: Exact per-link distances [m], filled on demand.
        exact: False for a *bounded* state of the optimised path: ``min_distance``,
            ``penalty`` and ``feasible`` are then not set yet; ``d_bounds`` encloses them
            (:meth:`Objective.refine` makes it exact).
        d_bounds: ``(lo (L,), hi (L,))`` enclosing each link's exact distance [m].
        d_range: ``(min lo, min hi)``: encloses the exact minimum distance [m].
        witnesses: Witnesses and certificate slabs of the exact per-link distances,
            when known (the base of nearby bounds).
        base_cache: Link poses and link-frame witnesses of this state as a *base* of
            bounds (:meth:`Objective.nearby`), computed once while it stays the base.
    """

    q: np.ndarray
    poses: np.ndarray
    x_ee: np.ndarray
    min_distance: float
    closest_link: int
    penalty: float
    feasible: bool
    link_distances: np.ndarray | None = field(default=None)
    exact: bool = True
    d_bounds: tuple[np.ndarray, np.ndarray] | None = None
    d_range: tuple[float, float] = (-math.inf, math.inf)
    witnesses: Witnesses | None = None
    base_cache: tuple[np.ndarray, np.ndarray | None] | None = None


class Objective:
    """Objective of the BAORNN optimisation over one robot and one collision world."""

    _CACHE_SIZE = 8

    def __init__(
        self, robot: Robot, world: CollisionWorld, params: ObjectiveParams, optimised: bool = True
    ) -> None:
        """Bind the objective to a robot, a world and weights.

        Args:
            robot: Kinematic model (fast FK).
            world: Collision world whose links follow ``robot.collision_links``.
            params: Weights and constraint.
            optimised: Whether controllers may use :meth:`nearby` (same results,
                fewer exact distance queries); False runs the plain path everywhere.
        """
        self.robot = robot
        self.world = world
        self.params = params
        self.optimised = optimised and bool(world.n_links) and bool(world.obstacle_hulls)
        self._frames = np.asarray(robot.collision_frames, dtype=np.intp)
        self._links = np.arange(len(self._frames))
        # Collision frames are usually a leading run of frames: then a view, not a copy.
        n = len(self._frames)
        self._frame_sel: slice | np.ndarray = (
            slice(0, n) if np.array_equal(self._frames, np.arange(n)) else self._frames
        )
        self._needs_distance = params.Lambda > 0.0 or params.dmin_constraint
        self._cache: dict[bytes, State] = {}
        self._local = (
            self.optimised
            and robot.chain.revolute_only
            and world.single_plain_obstacle
            and self._needs_distance  # else one batched FK is as cheap as a model
        )
        self._model: LocalModel | None = None
        self._model_base: State | None = None
        if self._local:
            ch = robot.chain
            self._consts = link_constants(
                ch.joint_reach(),
                ch.ancestors,
                robot.ee_frame,
                self._frames,
                world.link_radius,
                world.padded_link_hulls_h,
            )

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits, shape (m,)."""
        return self.robot.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits, shape (m,)."""
        return self.robot.upper

    def _geometry(self, q: np.ndarray, poses: np.ndarray, x_ee: np.ndarray) -> State:
        """The exact state of ``q`` (plain path): minimum distance, penalty, feasibility."""
        if self._needs_distance and self.world.n_links:
            d, link = self.world.min_distance(poses[self._frames])
        else:
            d, link = math.nan, -1
        s = State(q, poses, x_ee, math.nan, -1, math.nan, False)
        self._set_distance(s, d, link)
        return s

    def _lookup(self, key: bytes) -> State | None:
        """Cached state of a configuration (by its bytes), marked most recently used.

        Least-recently-used eviction keeps the current state (looked up every step) while
        the optimised path adds four nearby states per step.
        """
        hit = self._cache.pop(key, None)
        if hit is not None:
            self._cache[key] = hit
        return hit

    def _remember(self, key: bytes, state: State) -> State:
        if len(self._cache) >= self._CACHE_SIZE:
            self._cache.pop(next(iter(self._cache)))
        self._cache[key] = state
        return state

    def state(self, q: np.ndarray) -> State:
        """Return the geometry of configuration ``q`` (cached by value).

        Args:
            q: Joint positions, shape (m,).
        """
        key = q.tobytes()
        hit = self._lookup(key)
        if hit is not None:
            if not hit.exact:
                self.refine([hit])
            return hit
        poses, x_ee = self.robot.fk(q)
        return self._remember(key, self._geometry(q.copy(), poses, x_ee))

    def states(self, Q: np.ndarray) -> list[State]:
        """Return the geometry of several configurations, with one batched FK.

        Args:
            Q: Joint positions, shape (N, m).
        """
        out: list[State | None] = [self._lookup(q.tobytes()) for q in Q]
        self.refine([s for s in out if s is not None])
        missing = [i for i, s in enumerate(out) if s is None]
        if missing:
            poses, x_ee = self.robot.fk_batch(Q[missing])
            for j, i in enumerate(missing):
                q = Q[i].copy()
                out[i] = self._remember(q.tobytes(), self._geometry(q, poses[j], x_ee[j]))
        return out  # type: ignore[return-value]

    def nearby(self, base: State, Q: np.ndarray) -> list[State]:
        """Bounded states of configurations near ``base``: one batched FK, one batch of bounds.

        The states are not exact (``exact`` False): :meth:`feasibility`,
        :meth:`value_bounds` and :meth:`refine` work with them, and :meth:`accept` makes one
        the next base. A row equal to ``base.q`` gives ``base`` itself, as the cache gives
        the plain path. Without distances in the objective the states are exact at once.

        Args:
            base: An exact state near ``Q`` (its all-link distances and witnesses are
                computed here if not known yet).
            Q: Joint positions near ``base.q``, shape (N, m).
        """
        if not self._needs_distance:
            return self.states(Q)
        poses, x_ee = self.robot.fk_batch(Q)
        lo, hi = self._bounds(base, poses[:, self._frame_sel])
        lo_min, hi_min = lo.min(axis=1).tolist(), hi.min(axis=1).tolist()
        key = base.q.tobytes()
        out = []
        for j, q in enumerate(Q):
            if q.tobytes() == key:
                out.append(base)
                continue
            s = State(q.copy(), poses[j], x_ee[j], math.nan, -1, math.nan, False, exact=False)
            s.d_bounds, s.d_range = (lo[j], hi[j]), (lo_min[j], hi_min[j])
            out.append(s)
        return out

    def exact_state(self, q: np.ndarray) -> State:
        """The exact state of ``q`` with every link's distance and witnesses (cached).

        What :meth:`accept` makes of a bounded state, for a configuration bounded by a
        local model instead (:meth:`local_columns`): one FK, one all-link query.
        """
        s = self._lookup(q.tobytes())
        if s is None:
            poses, x_ee = self.robot.fk(q)
            s = State(q.copy(), poses, x_ee, math.nan, -1, math.nan, False, exact=False)
        self.accept(s)
        return s

    def local_columns(
        self, base: State, Q: np.ndarray, a: np.ndarray, scale: np.ndarray
    ) -> Columns | None:
        """Bound configurations near ``base`` with its local model: no FK, no distance query.

        See :func:`~baornn_cli.local_model.local_columns` for the arguments; read each
        column's bounds with :meth:`column_bounds`. None where no model applies (prismatic
        joints, several or rounded obstacles, contact at the base).
        """
        model = self.local_model(base)
        return None if model is None else local_columns(model, Q, a, scale)

    def column_bounds(
        self, cols: Columns, n: int, x_ref: list[float]
    ) -> tuple[float, float, bool | None]:
        """``(g_lo, g_hi, feasible)`` of column n of :meth:`local_columns` against ``x_ref``.

        The plain path's ``value`` lies in ``[g_lo, g_hi]``; ``feasible`` is True, False, or
        None if the bounds cannot tell.
        """
        e_lo, e_hi, d_lo, d_hi = cols.bounds(n, x_ref)
        p, feasible = self.params, self._feasible_within(d_lo, d_hi)
        if p.Lambda > 0.0:
            p_lo, p_hi = penalty_bounds(d_lo, d_hi, p.Lambda, p.beta)
            return e_lo + p_lo, e_hi + p_hi, feasible
        return e_lo, e_hi, feasible

    def near_states(self, base: State, Q: np.ndarray) -> list[State]:
        """Exact states (the plain path's values) of configurations bounded from ``base``.

        One FK batch; exact distances only for the base model's contender links: the other
        links lie above the model's floor, so where a contender is at or below it, the
        contenders' minimum is the minimum (the same number: each pair's distance is a
        function of that pair alone). Otherwise the plain query. Rows must be within the
        model's reach (as :meth:`local_columns` requires).

        Args:
            base: A state with a local model.
            Q: Configurations, shape (N, m).
        """
        model = self.local_model(base)
        assert model is not None
        poses, x_ee = self.robot.fk_batch(Q)
        cont = model.contenders
        T = poses[:, self._frames[cont]].reshape(-1, 4, 4)
        d = self.world.pair_distances(T[:, :3, :3], T[:, :3, 3], np.tile(cont, len(Q)))
        d = d.reshape(len(Q), -1)
        out = []
        for j, q in enumerate(Q):
            hit = self._lookup(q.tobytes())
            if hit is not None:
                self.refine([hit])
                out.append(hit)
                continue
            s = State(q.copy(), poses[j], x_ee[j], math.nan, -1, math.nan, False)
            k = int(np.argmin(d[j]))
            if d[j, k] <= model.floor:
                self._set_distance(s, float(d[j, k]), int(cont[k]))
            else:
                self._set_distance(s, *self.world.min_distance(poses[j][self._frames]))
            out.append(self._remember(s.q.tobytes(), s))
        return out

    def local_model(self, base: State) -> LocalModel | None:
        """The local model of ``base`` (built once; one kept, for the current state)."""
        if not self._local:
            return None
        if base is not self._model_base:
            self._complete(base)
            assert base.witnesses is not None and base.link_distances is not None
            links = (base.poses[self._frame_sel], base.link_distances, base.witnesses)
            axes = self.robot.chain.joint_axes(base.poses)
            self._model = build_model(base.q, axes, base.x_ee, self._consts, links)
            self._model_base = base
        return self._model

    def accept(self, s: State) -> None:
        """Make ``s`` the next base: exact with all link distances (logged), cached."""
        self.refine([s], full=True)
        self._remember(s.q.tobytes(), s)

    def _bounds(self, base: State, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Intervals of every link's exact distance at link poses T (n, L, 4, 4) near base.

        The witness bounds (:func:`~baornn_cli.nearby.witness_bounds`) where the scene allows
        them, else the displacement intervals (:func:`distance_intervals`).
        """
        self._complete(base)
        assert base.witnesses is not None and base.link_distances is not None
        if base.base_cache is None:  # what depends on the base only, kept while it stays
            Tb = base.poses[self._frame_sel]
            y_h = (
                witness_in_link_frames(Tb, base.witnesses)
                if self.world.single_plain_obstacle
                else None
            )
            base.base_cache = (Tb, y_h)
        Tb, y_h = base.base_cache
        true = witness_bounds(self.world, Tb, base.witnesses, T, y_h)
        if true is None:
            return distance_intervals(base.link_distances, Tb, T, self.world.link_radius)
        return computed_bounds(*true)

    def _complete(self, state: State) -> None:
        """Give a state its all-link distances and witnesses (one query, once)."""
        if not state.exact or state.witnesses is None:
            self.refine([state], full=True)

    def refine(self, states: list[State], full: bool = False) -> None:
        """Make bounded states exact, with one batched exact query of the links that can win.

        Args:
            states: States from :meth:`nearby` (exact ones are left as they are,
                unless ``full`` asks for their all-link distances).
            full: Also compute all links' distances and witnesses.
        """
        todo = [s for s in states if not s.exact or (full and s.witnesses is None)]
        if not todo:
            return
        if full:
            for s in todo:  # usually one: the accepted candidate
                self._refine_full(s)
            return
        L = len(self._frames)
        sel = np.ones((len(todo), L), dtype=bool)
        for k, s in enumerate(todo):
            if s.d_bounds is not None:  # links whose interval starts above the smallest
                lo, hi = s.d_bounds  # upper end cannot be the minimum
                sel[k] = lo <= hi.min()
        ci, li = np.nonzero(sel)
        T = np.stack([s.poses for s in todo])[ci, self._frames[li]]
        d = np.full((len(todo), L), np.inf)
        d[ci, li] = self.world.pair_distances(T[:, :3, :3], T[:, :3, 3], li)
        for k, s in enumerate(todo):
            link = int(np.argmin(d[k]))
            self._set_distance(s, float(d[k, link]), link)

    def _refine_full(self, s: State) -> None:
        """Give ``s`` every link's exact distance and witnesses (one batched query)."""
        T = s.poses[self._frames]
        w = self.world.pair_witnesses(T[:, :3, :3], T[:, :3, 3], self._links)
        link = int(np.argmin(w.d))
        self._set_distance(s, float(w.d[link]), link)
        s.link_distances, s.witnesses = w.d, w

    def _set_distance(self, s: State, d: float, link: int) -> None:
        """Fill an exact minimum distance into ``s``: its penalty and feasibility (both paths)."""
        p = self.params
        if not self._needs_distance:
            d, link = math.nan, -1
        if p.Lambda > 0.0:
            s.penalty = float(p.Lambda / d**p.beta if d > 0.0 else math.inf)
        else:
            s.penalty = 0.0
        s.feasible = bool(not p.dmin_constraint or d > p.dmin)
        s.min_distance, s.closest_link, s.exact = float(d), int(link), True

    def feasibility(self, s: State) -> bool | None:
        """Whether ``s`` satisfies the distance constraint; None if its bounds cannot tell."""
        return s.feasible if s.exact else self._feasible_within(*s.d_range)

    def _feasible_within(self, d_lo: float, d_hi: float) -> bool | None:
        """Feasibility of a minimum distance known to lie in ``[d_lo, d_hi]`` (None: unsure)."""
        p = self.params
        if not p.dmin_constraint or d_lo > p.dmin:
            return True
        return False if d_hi <= p.dmin else None

    def value_bounds(self, s: State, x_ref: np.ndarray) -> tuple[float, float]:
        """Bounds of :meth:`value` (both equal to it for an exact state)."""
        if s.exact:
            g = self.value(s, x_ref)
            return g, g
        e = self.tracking(s, x_ref)
        p = self.params
        if p.Lambda <= 0.0:
            return e, e
        p_lo, p_hi = penalty_bounds(*s.d_range, p.Lambda, p.beta)
        return e + p_lo, e + p_hi

    @staticmethod
    def tracking(state: State, x_ref: np.ndarray) -> float:
        """Tracking term ``||x_ref - f(q)||`` [m]."""
        e0, e1, e2 = (x_ref - state.x_ee).tolist()  # Python floats: the same IEEE operations
        return math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)

    def value(self, state: State, x_ref: np.ndarray) -> float:
        """Objective ``g`` of ``state`` against reference ``x_ref`` (eq. 13)."""
        return self.tracking(state, x_ref) + state.penalty

    def link_distances(self, state: State) -> np.ndarray:
        """Exact per-link distances of ``state`` [m], shape (L,), computed once per state."""
        if state.link_distances is None:
            if self.world.n_links:
                state.link_distances = self.world.link_distances(state.poses[self._frames])
            else:
                state.link_distances = np.zeros(0)
        return state.link_distances

    def closest_points(self, state: State, link: int) -> tuple[np.ndarray, np.ndarray]:
        """World witness points ``(p_link, p_obstacle)`` [m] of ``link``'s exact distance.

        From the state's witnesses when known (for the closest link they are the ones
        :meth:`CollisionWorld.closest_points` computes, bit for bit), else queried.
        """
        w = state.witnesses
        if w is not None and state.exact and link == state.closest_link:
            return w.p_link[link], w.p_obs[link]
        p_link, p_obs, _ = self.world.closest_points(state.poses[self._frames], link)
        return p_link, p_obs
