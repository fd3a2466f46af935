"""Culling for the coal engine: the link–obstacle near set and the self-pair bounds.

With many link–obstacle pairs (at least :data:`CULL_MIN_PAIRS` that are not static: several
obstacles or convex parts), ``evaluate`` queries only a *near set* (a third
``GeometryData``): the pairs within :data:`CULL_MARGIN` of the closest one at a reference
configuration ``q_ref``, plus every pair of a moving obstacle. A pair left out (of a static
obstacle) is at least ``D_far - A_max @ |q - q_ref|`` away, ``D_far`` being the smallest
distance left out at ``q_ref`` and ``A_max`` the links' largest displacement rates
(:func:`~baornn_cli.geometry.self_pairs.displacement_bounds`); when that bound does not
exceed the near set's minimum, all pairs are computed and ``q`` becomes the reference (after
:data:`CULL_MISSES` such in a row, all pairs are queried for :data:`CULL_PAUSE`
evaluations). The minimum is the minimum over all pairs either way (along a control run, the
arch's 3 parts: ~10 → ~6 µs per evaluation).

Self pairs live in their own ``GeometryData``. Their minimum skips pairs that cannot be the
closest: from a reference configuration whose pair distances ``D`` are known, pair p is at
least ``D_p - B_p @ |q - q_ref|`` away (:func:`~baornn_cli.geometry.self_pairs.pair_bounds`).
The reference's closest pair is computed (one ``computeDistance``, ~1.5 µs); if the
second-closest reference distance minus ``max_p B_p @ |q - q_ref|`` exceeds it, that is the
minimum; else the pairs whose own bound is below it are computed too. After
:data:`SELF_STALE` evaluations where the first test failed, all pairs are computed once and
``q`` becomes the reference. The result is the exact minimum over all pairs (to GJK's
tolerance).

:class:`CullingMixin` holds this state and these queries for
:class:`~baornn_cli.geometry.coal_engine.CoalEngine`, which builds the model and the pairs.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from baornn_cli.geometry.coal_model import geometry_data
from baornn_cli.geometry.self_pairs import displacement_bounds, pair_bounds
from baornn_cli.robot.model import Robot

#: Evaluations whose one-bound test fails before a full self query resets the reference.
SELF_STALE = 16

#: Margin on the self-pair bounds for GJK tolerance and rounding [m].
SELF_MARGIN = 1e-9

#: Link-obstacle pairs (not counting static ones) from which ``evaluate`` uses a near set.
CULL_MIN_PAIRS = 12

#: Pairs within this much of the closest one form the near set [m].
CULL_MARGIN = 0.05

#: Margin on the culled pairs' bound for GJK tolerance and rounding [m].
CULL_EPS = 1e-9

#: Consecutive re-selections after which ``evaluate`` queries all pairs for
#: :data:`CULL_PAUSE` evaluations (queries far apart, as in sampling, gain nothing).
CULL_MISSES = 3
CULL_PAUSE = 64


class CullingMixin:
    """Near-set and self-pair culling state and queries of the coal engine (see module doc).

    The engine sets the model, data and pair results below before calling
    :meth:`_init_self_pairs` and :meth:`_init_near_set`.
    """

    #: Whether ``evaluate`` may use a link–obstacle near set (the arms engine queries all).
    near_set = True

    model: pin.Model
    geometry: pin.GeometryModel
    self_pairs: list[tuple[int, int]]
    _data: Any
    _gdata: pin.GeometryData
    _sdata: pin.GeometryData
    _results: list[Any]
    _self_results: list[Any]
    _pair_link: list[int]
    _n_parts: int
    _queried: bytes | None
    _k: int
    _ee_geom: int

    def _query(self, q: np.ndarray) -> int:
        """FK, placements and every link-obstacle pair's distance at ``q``; the closest pair."""
        self._queried = q.tobytes()
        self._k = pin.computeDistances(self.model, self._data, self.geometry, self._gdata, q)
        return self._k

    # ------------------------------------------------------------ self pairs
    def _init_self_pairs(
        self, robot: Robot, candidates: list[tuple[int, int]], n_obstacle_pairs: int
    ) -> None:
        """Keep the candidates apart at home (touching ones are left out for good); bounds."""
        self._self_slot: dict[int, int] = {}  # pair index -> position in self_pairs
        if candidates:
            pin.computeDistances(self.model, self._data, self.geometry, self._sdata, robot.home)
            kept: list[int] = []
            for n, r in enumerate(self._self_results):
                if r.min_distance > 0:
                    self._self_slot[n_obstacle_pairs + n] = len(kept)
                    kept.append(n)
                else:
                    self._sdata.deactivateCollisionPair(n_obstacle_pairs + n)
            self.self_pairs = [candidates[n] for n in kept]
            self._self_results = [self._self_results[n] for n in kept]
        self._self_on = bool(self.self_pairs)
        self._self_index = [k for k, _ in sorted(self._self_slot.items(), key=lambda kv: kv[1])]
        self._self_B = pair_bounds(robot, self.self_pairs)
        self._self_Bmax = self._self_B.max(axis=0, initial=0.0)
        if self._self_on:
            self._set_reference(robot.home)

    def _self_min(self, q: np.ndarray) -> float:
        """Exact minimum self-pair distance at the FK of the last query (see module doc)."""
        geometry, sdata, index = self.geometry, self._sdata, self._self_index
        pin.updateGeometryPlacements(self.model, self._data, geometry, sdata)
        dq = np.abs(q - self._ref_q)
        k = self._ref_k
        best = pin.computeDistance(geometry, sdata, index[k]).min_distance
        if self._ref_second - self._self_Bmax @ dq > best + SELF_MARGIN:
            return best  # no other pair can be closer (one bound for all of them)
        self._self_misses += 1
        if self._self_misses >= SELF_STALE:  # the reference is far: all pairs, new reference
            pin.computeDistances(geometry, sdata)
            self._set_reference(q)
            return float(self._ref_d[self._ref_k])
        bound = self._ref_d - self._self_B @ dq
        bound[k] = math.inf
        if bound.min() > best + SELF_MARGIN:
            return best  # each pair's own bound
        for j in np.flatnonzero(bound <= best + SELF_MARGIN).tolist():
            best = min(best, pin.computeDistance(geometry, sdata, index[j]).min_distance)
        return best

    def _set_reference(self, q: np.ndarray) -> None:
        """Make ``q``, whose self-pair results are current, the bounds' reference."""
        self._ref_q = np.array(q, dtype=float)
        self._ref_d = np.array([r.min_distance for r in self._self_results])
        order = np.argsort(self._ref_d)
        self._ref_k = int(order[0])
        self._ref_second = float(self._ref_d[order[1]]) if len(order) > 1 else math.inf
        self._self_misses = 0

    # -------------------------------------------------------------- near set
    def _init_near_set(self, robot: Robot, n_obstacle_pairs: int, moving_parts: set[int]) -> None:
        """Use a near set when there are many pairs (several obstacles or parts)."""
        live = [i for i in range(n_obstacle_pairs) if self._gdata.activeCollisionPairs[i]]
        self._cullable = [i for i in live if i % max(self._n_parts, 1) not in moving_parts]
        self._cull = self.near_set and len(live) >= CULL_MIN_PAIRS and bool(self._cullable)
        if self._cull:
            self._ndata = geometry_data(self.geometry)
            for k in range(len(self.geometry.collisionPairs)):
                if k not in live:
                    self._ndata.deactivateCollisionPair(k)
            self._nresults = list(self._ndata.distanceResults)[:n_obstacle_pairs]
            self._ee_xyz_near = self._ndata.oMg[self._ee_geom].translation  # live, as _ee_xyz
            self._ee_rot_near = self._ndata.oMg[self._ee_geom].rotation
            self._near = dict.fromkeys(self._cullable, True)  # pair -> active in _ndata
            A = displacement_bounds(robot)
            self._cull_A = A[sorted({self._pair_link[i] for i in self._cullable})].max(axis=0)
            self._near_q = np.array(robot.home, dtype=float)
            self._far = -math.inf  # the first evaluation selects the near set
        # Consecutive near-set re-selections, and evaluations left that query all pairs.
        self._near_misses = self._rest = 0

    def _near_query(self, q: np.ndarray) -> tuple[int, float]:
        """The closest link-obstacle pair and its distance at ``q``, by the near set."""
        n = len(self._pair_link)
        k = pin.computeDistances(self.model, self._data, self.geometry, self._ndata, q)
        d = self._nresults[k].min_distance if k < n else math.inf
        if self._far - self._cull_A @ np.abs(q - self._near_q) > d + CULL_EPS:
            self._near_misses = 0
            return k, d  # every culled pair is provably farther
        self._near_misses += 1
        if self._near_misses >= CULL_MISSES:  # far-apart queries (sampling): all pairs for a while
            self._near_misses, self._rest = 0, CULL_PAUSE
        # Re-select: all pairs at q; the near set is those within CULL_MARGIN of the closest.
        k = self._query(q)
        d = self._results[k].min_distance if k < n else math.inf
        far = math.inf
        for i in self._cullable:
            di = self._results[i].min_distance
            near = di <= d + CULL_MARGIN
            if not near:
                far = min(far, di)
            if near != self._near[i]:
                self._near[i] = near
                if near:
                    self._ndata.activateCollisionPair(i)
                else:
                    self._ndata.deactivateCollisionPair(i)
        self._far, self._near_q = far, np.array(q, dtype=float)
        return k, d
