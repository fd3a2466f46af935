"""Engines for a composed robot: several end effectors and the arm–arm pairs.

:class:`ArmsCoalEngine` and :class:`ArmsFclEngine` are the coal and fcl engines plus the
arm–arm pairs (:func:`~baornn_cli.geometry.arm_pairs.arm_pairs`) and every task's end
effector. :meth:`evaluate` returns the end effectors as ``3 T`` floats (task after task)
and, as the minimum distance, the smaller of the link–obstacle and the arm–arm minimum
(the objective's ``d``: its penalty and ``d > d_min`` see both kinds of pairs);
:meth:`arm_distance` is the arm–arm minimum alone (the log's ``arm_distance``).

The coal engine's arm pairs are pairs of its one geometry model, after the link–obstacle and
self pairs, and it answers from two *near sets*, each queried by one ``computeDistances``
call (FK, placements and the pairs, in C++):

- the evaluation's: the link–obstacle and arm pairs within :data:`NEAR_MARGIN` of the
  minimum over both at a reference configuration ``q_ref`` (and every pair of a moving
  obstacle);
- the log's: every link–obstacle pair (the log's link distances) and the arm pairs within
  :data:`ARM_MARGIN` of the arm–arm minimum at ``q_ref``.

Every pair a near set leaves out has a lower bound at ``q_ref``, ``L_p``, and is at least
``L_p - R_p · |q - q_ref|`` away at ``q``: ``R_p`` bounds how fast each joint can close it
(:func:`~baornn_cli.geometry.self_pairs.pair_bounds` for an arm pair,
:func:`~baornn_cli.geometry.self_pairs.displacement_bounds` for a link and a static
obstacle). A query checks one bound for all (the smallest ``L_p`` less the largest rates),
then each pair's own. When the culled pairs cannot be cleared, ``q`` becomes the reference:
every bound moves to it, the pairs queried at ``q`` become exact, and the pairs whose bound
now falls within a margin are computed one by one (all pairs at once when more than
:data:`FULL_AT` would be), so a re-selection computes the few pairs coming near, not all.
The minimum is the exact minimum over all pairs either way (tested against every pair on
random walks with jumps).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from baornn_cli.geometry.arm_pairs import arm_pairs
from baornn_cli.geometry.coal_engine import CoalEngine
from baornn_cli.geometry.coal_model import geometry_data
from baornn_cli.geometry.fcl_engine import FclEngine
from baornn_cli.geometry.self_pairs import displacement_bounds, pair_bounds
from baornn_cli.inputs.scene import Scene
from baornn_cli.robot.model import Robot

__all__ = ["ARM_MARGIN", "EPS", "FULL_AT", "NEAR_MARGIN", "ArmsCoalEngine", "ArmsFclEngine",
           "ee_frames", "within_arms"]  # fmt: skip

#: Pairs within this much of the minimum at the reference form the evaluation's near set [m].
NEAR_MARGIN = 0.01

#: Arm pairs within this much of the arm–arm minimum at the reference form the log's [m].
ARM_MARGIN = 0.01

#: Pairs to compute in a re-selection above which every pair is computed at once.
FULL_AT = 24

#: Margin on the culled pairs' bound for GJK's tolerance and rounding [m].
EPS = 1e-9


def within_arms(robot: Robot, pairs: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """The self pairs of ``pairs`` that are not arm pairs.

    Self-collision is within each arm (and against a shared torso); two arms' links are arm
    pairs, under ``d_min``.
    """
    arm = set(arm_pairs(robot))
    return [p for p in pairs if p not in arm]


def ee_frames(robot: Robot) -> list[int]:
    """Frame index of every task's end effector (``robot.ee_frame`` alone for one task)."""
    return list(robot.ee_frames) or [robot.ee_frame]


class ArmsCoalEngine(CoalEngine):
    """The coal engine with arm–arm pairs and several end effectors (see module doc)."""

    near_set = False  # the evaluation's near set is this class's own, with the arm pairs

    def _ee_frames(self, robot: Robot) -> list[int]:
        return ee_frames(robot)

    def _extra_pairs(self, robot: Robot) -> list[tuple[int, int]]:
        return arm_pairs(robot)

    def _candidate_self_pairs(self) -> list[tuple[int, int]]:
        return within_arms(self.robot, super()._candidate_self_pairs())

    def __init__(self, robot: Robot, scene: Scene, self_collision: bool = False) -> None:
        super().__init__(robot, scene, self_collision)
        pairs = self._extra
        index = list(range(self._arm_start, self._arm_start + len(pairs)))
        self._adata = self._data_of(index)  # every arm pair: full selections, arm_distances
        if not robot.parts and pairs:  # arms of one URDF: touching at home is left out
            pin.computeDistances(self.model, self._data, self.geometry, self._adata, robot.home)
            apart = [self._adata.distanceResults[k].min_distance > 0 for k in index]
            for k, ok in zip(index, apart, strict=True):
                if not ok:
                    self._adata.deactivateCollisionPair(k)
            pairs = [p for p, ok in zip(pairs, apart, strict=True) if ok]
            index = [k for k, ok in zip(index, apart, strict=True) if ok]
        self.arm_pairs = pairs
        self._arm_results = [self._adata.distanceResults[k] for k in index]  # live proxies
        # The pairs of moving obstacles are in every evaluation; the others (link–obstacle,
        # then arm) in a near set or culled, each with its rate row and link.
        moving = {j for j, i in enumerate(self.part_obstacle.tolist()) if scene.obstacles[i].moving}
        live = [k for k in range(self._n_pairs) if self._gdata.activeCollisionPairs[k]]
        self._always = [k for k in live if k % self._n_parts in moving]
        linked = [k for k in live if k % self._n_parts not in moving]
        self._pairs = np.array(linked + index, dtype=int)
        self._is_arm = np.arange(len(self._pairs)) >= len(linked)
        A = displacement_bounds(robot)[[self._pair_link[k] for k in linked]]
        self._R = np.vstack([A.reshape(-1, robot.n_joints), pair_bounds(robot, pairs)])
        self._link = {k: self._pair_link[k] for k in live} | {
            k: a for k, (a, _) in zip(index, pairs, strict=True)
        }  # the link each pair reports (an arm pair's first)
        self._edata = self._data_of(self._always)
        self._eres = list(self._edata.distanceResults)
        self._n_eres = len(self._eres)
        self._gres = list(self._gdata.distanceResults)
        self._ee_views = [self._edata.oMg[g].translation for g in self._ee_geoms]  # live
        self._equeried: bytes | None = None  # the q of the last evaluation query
        n = len(self._pairs)
        self._in_e = np.zeros(n, dtype=bool)  # the evaluation's near set (in _edata)
        self._in_a = np.zeros(n, dtype=bool)  # the log's arm pairs (in _gdata)
        self._a_res: list[object] = []  # their results in _gdata
        self._L = np.zeros(n)  # every pair's lower bound at _ref_q [m]
        self._ref_q = np.array(robot.home, dtype=float)
        # The culled pairs' bounds at _ref_q (+inf for a pair in the near set) and their
        # smallest, the evaluation's and the log's arm pairs' (set by each selection), and the
        # largest rate of any pair of each kind (the one bound for all).
        self._R_arm = self._R[self._is_arm]
        self._cL, self._aL = self._L, self._L[self._is_arm]
        self._cd = self._ad = math.inf
        self._cr, self._ar = self._R.max(axis=0, initial=0.0), self._R_arm.max(axis=0, initial=0.0)
        self._arm_min = math.inf
        self.selections = 0  # re-selections (tested: most queries are settled by bounds)
        if n:
            self._equery(robot.home)
            self._select(robot.home)

    def _data_of(self, active: list[int]) -> pin.GeometryData:
        """A ``GeometryData`` of the model with only the pairs ``active`` active."""
        data = geometry_data(self.geometry)
        keep = set(active)
        for k in range(len(self.geometry.collisionPairs)):
            if k not in keep:
                data.deactivateCollisionPair(k)
        return data

    def _equery(self, q: np.ndarray) -> int:
        """The evaluation's near set at ``q``; the index of its closest pair."""
        self._equeried = q.tobytes()
        return pin.computeDistances(self.model, self._data, self.geometry, self._edata, q)

    def _full(self, q: np.ndarray) -> np.ndarray:
        """Every pair's distance at ``q`` (``_pairs`` order) [m]; the log's query at ``q``."""
        pin.computeDistances(self.model, self._data, self.geometry, self._adata, q)
        self._query(q)
        n = len(self._pairs) - len(self.arm_pairs)
        D = [self._gres[k].min_distance for k in self._pairs[:n].tolist()]
        return np.array(D + [r.min_distance for r in self._arm_results])

    def _select(self, q: np.ndarray) -> tuple[float, int]:
        """Make ``q`` the reference of both near sets (module doc); the evaluation's answer.

        The evaluation's near set must have been queried at ``q``. Returns the minimum over
        every pair at ``q`` [m] and its pair.
        """
        self.selections += 1
        qb, arm = q.tobytes(), self._is_arm
        L = self._L - self._R @ np.abs(q - self._ref_q)  # every bound, moved to q
        exact = self._in_e.copy()
        pos = np.flatnonzero(exact)
        L[pos] = [self._eres[k].min_distance for k in self._pairs[pos].tolist()]
        if qb == self._queried:  # the log's query is q's: every link–obstacle pair, its arm pairs
            pos = np.flatnonzero(~arm | self._in_a)
            L[pos] = [self._gres[k].min_distance for k in self._pairs[pos].tolist()]
            exact[pos] = True
        d_always = min([self._eres[k].min_distance for k in self._always], default=math.inf)
        # Compute the pairs whose bound falls within a margin of the minimum. The minima only
        # fall as pairs are computed, so one pass does, and a second only for the arm pairs
        # near the first arm pair computed (when none was exact).
        arm_known = bool((exact & arm).any()) or not arm.any()
        while True:
            d0 = min(float(L[exact].min(initial=math.inf)), d_always)
            need = ~exact & (d0 + NEAR_MARGIN >= L)
            if arm_known:
                da = float(L[exact & arm].min(initial=math.inf))
                need |= ~exact & arm & (da + ARM_MARGIN >= L)
            else:  # no arm pair exact yet: the one of the smallest bound
                need[np.flatnonzero(arm)[L[arm].argmin()]] = True
            pos = np.flatnonzero(need)
            if len(pos) > FULL_AT:  # far from the reference: every pair at once
                L, exact[:] = self._full(q), True
                break
            geometry, edata = self.geometry, self._edata  # placed at q by the query of q
            L[pos] = [pin.computeDistance(geometry, edata, k).min_distance
                      for k in self._pairs[pos].tolist()]  # fmt: skip
            exact[pos] = True
            if arm_known:
                break
            arm_known = True
        d0 = min(float(L[exact].min(initial=math.inf)), d_always)
        in_e = exact & (d0 + NEAR_MARGIN >= L)
        self._arm_min = float(L[exact & arm].min(initial=math.inf))
        in_a = exact & arm & (self._arm_min + ARM_MARGIN >= L)
        self._toggle(self._edata, self._in_e, in_e)
        if self._toggle(self._gdata, self._in_a, in_a):
            self._queried = None  # a pair joined the log's query: q's results are not all q's
        self._equeried = None  # the values came from several queries: query q again to reuse
        self._in_e, self._in_a, self._L, self._ref_q = in_e, in_a, L, np.array(q, dtype=float)
        self._a_res = [self._gres[k] for k in self._pairs[in_a].tolist()]
        self._cL = np.where(in_e, math.inf, L)
        self._cd = float(self._cL.min(initial=math.inf))
        self._aL = np.where(in_a, math.inf, L)[arm]
        self._ad = float(self._aL.min(initial=math.inf))
        j = int(np.where(in_e, L, math.inf).argmin())
        best = (float(L[j]), int(self._pairs[j])) if in_e[j] else (math.inf, len(self._eres))
        for k in self._always:
            best = min(best, (self._eres[k].min_distance, k))
        return best

    def _toggle(self, data: pin.GeometryData, old: np.ndarray, new: np.ndarray) -> bool:
        """Turn ``data``'s active pairs from the mask ``old`` to ``new`` (over ``_pairs``).

        Returns whether a pair was activated.
        """
        for k in self._pairs[old & ~new].tolist():
            data.deactivateCollisionPair(k)
        added = self._pairs[new & ~old].tolist()
        for k in added:
            data.activateCollisionPair(k)
        return bool(added)

    def _place(self, placed: list[tuple[int, np.ndarray, np.ndarray]]) -> None:
        super()._place(placed)
        self._equeried = None

    def forget(self) -> None:  # noqa: D102
        super().forget()
        self._equeried = None

    def arm_distance(self, q: np.ndarray) -> float:
        """The arm–arm minimum distance at ``q`` [m] (+inf without pairs).

        The minimum over the log's arm pairs in the query of every link–obstacle pair at
        ``q`` (the accepted candidate's in the run loop, read by ``link_distances`` too) when
        the bound of the other arm pairs clears it; else after a re-selection at ``q``.
        """
        if not self.arm_pairs:
            return math.inf
        self._results_at(q)
        d = min(r.min_distance for r in self._a_res)  # type: ignore[attr-defined]
        dq = np.abs(q - self._ref_q)
        if self._ad - self._ar @ dq > d + EPS or (self._aL - self._R_arm @ dq).min() > d + EPS:
            return d  # no other arm pair can be closer: one bound for all, then each pair's
        if q.tobytes() != self._equeried:
            self._equery(q)
        self._select(q)
        return self._arm_min

    def arm_distances(self, q: np.ndarray) -> np.ndarray:
        """Every arm–arm pair's distance at ``q`` [m], shape (P,) (``arm_pairs`` order)."""
        pin.computeDistances(self.model, self._data, self.geometry, self._adata, q)
        return np.array([r.min_distance for r in self._arm_results])

    def ee_position(self, q: np.ndarray) -> np.ndarray:
        """Every task's end-effector position at ``q`` [m], shape (3 T,), task after task."""
        pin.forwardKinematics(self.model, self._data, q)
        frames = [self._frame_ids[f] for f in ee_frames(self.robot)]
        return np.concatenate([pin.updateFramePlacement(self.model, self._data, f).translation
                               for f in frames])  # fmt: skip

    def evaluate(self, q: np.ndarray) -> tuple[tuple[float, ...], float, int, float]:  # noqa: D102
        # The evaluation's near set in one query, and the bound of the pairs it leaves out.
        self._equeried = q.tobytes()
        k = pin.computeDistances(self.model, self._data, self.geometry, self._edata, q)
        d = self._eres[k].min_distance if k < self._n_eres else math.inf
        dq = np.abs(q - self._ref_q)
        if self._cd - self._cr @ dq <= d + EPS and (self._cL - self._R @ dq).min() <= d + EPS:
            d, k = self._select(q)  # a culled pair may be closer: q becomes the reference
        xs: list[float] = []
        for x in self._ee_views:  # a loop: half the time of a generator
            xs += x.tolist()
        d_self = self._self_min(q) if self._self_on else math.inf
        if d > self._static[0] or math.isinf(d):  # a base link is closest, or no pair
            return tuple(xs), *self._static, d_self
        return tuple(xs), d, self._link[k], d_self


class ArmsFclEngine(FclEngine):
    """The certified fcl engine with arm–arm pairs and several end effectors."""

    def _candidate_self_pairs(self) -> list[tuple[int, int]]:
        return within_arms(self.robot, super()._candidate_self_pairs())

    def __init__(self, robot: Robot, scene: Scene, self_collision: bool = False) -> None:
        super().__init__(robot, scene, self_collision)
        self.arm_pairs = arm_pairs(robot)
        self._ees = ee_frames(robot)
        if not robot.parts and self.arm_pairs:  # arms of one URDF: touching at home is left out
            d = self.arm_distances(robot.home)
            self.arm_pairs = [p for p, di in zip(self.arm_pairs, d.tolist(), strict=True) if di > 0]

    def _posed(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        P = self.robot.chain.fk(q)
        return P[self._frames], P[self._ees, :3, 3]

    def arm_distances(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.world.self_distances(self._posed(q)[0], self.arm_pairs)

    def arm_distance(self, q: np.ndarray) -> float:  # noqa: D102
        if not self.arm_pairs:
            return math.inf
        return self.world.self_min_distance(self._posed(q)[0], self.arm_pairs)

    def ee_position(self, q: np.ndarray) -> np.ndarray:  # noqa: D102
        return self._posed(q)[1].reshape(-1)

    def evaluate(self, q: np.ndarray) -> tuple[tuple[float, ...], float, int, float]:  # noqa: D102
        _, d, link, d_self = super().evaluate(q)
        T, x = self._posed(q)
        x_ee = tuple(x.reshape(-1).tolist())
        if self.arm_pairs:
            D = self.world.self_distances(T, self.arm_pairs)
            p = int(np.argmin(D))
            if D[p] < d:
                return x_ee, float(D[p]), self.arm_pairs[p][0], d_self
        return x_ee, d, link, d_self
