"""Arm–arm pairs: which link pairs of a composed robot are checked, and their culled minimum.

Arm–arm pairs are every collision link of one arm against every collision link of another
(:attr:`Robot.arm_of`), less the pairs of which neither link moves (two bases: checked once,
at the start) and, for arms of one URDF (links below the branch, ``arm_of`` >= 0), the pairs
self-collision leaves out too: links adjacent in the kinematic tree
(:func:`~baornn_cli.geometry.self_pairs.adjacent_links`), the pairs its SRDF disables
(:attr:`Robot.disabled_pairs`) and, in the engines, links touching at home.
They enter the objective as any link–obstacle pair: ``d > d_min`` and the penalty's
minimum (docs/method.md, "Two arms").

:class:`BoundedMinimum` gives their exact minimum without computing every pair each time.
From a reference configuration ``q_ref`` whose pair distances ``D`` are known, pair p is at
least ``D_p - B_p @ |q - q_ref|`` away (:func:`~baornn_cli.geometry.self_pairs.pair_bounds`:
``B_p`` bounds how fast each joint can close the pair). The pair of the smallest bound is
computed, then every pair whose bound is not above the best distance so far; a computed
pair's bound is tightened. When that takes more than :data:`STALE` pairs, ``q`` becomes the
reference: the bounds moved to it (``D_p - B_p @ |dq|``, the computed pairs' exact), so no
pair is computed for the move; every pair is computed only once, at the first query.
A caller that already has a distance (the link–obstacle minimum) passes it as a cap: pairs
whose bound is above it are not computed (first by one bound for all pairs,
``min D - max_p B_p @ |dq|``), since only the smaller of the two matters to the objective.
No pair is skipped that could be the minimum (tested against the exhaustive minimum).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from baornn_cli.geometry.self_pairs import adjacent_links, disabled_links, pair_bounds
from baornn_cli.robot.model import Robot

__all__ = ["MARGIN", "STALE", "BoundedMinimum", "arm_pairs"]

#: Margin on the bounds for GJK's tolerance and rounding [m].
MARGIN = 1e-9

#: Pairs computed in one query after which that query's configuration becomes the reference.
STALE = 6


def arm_pairs(robot: Robot) -> list[tuple[int, int]]:
    """The arm–arm pairs ``(a, b)``, ``a < b``, of collision-link indices (see module doc)."""
    if not robot.arm_of:
        return []
    # Robots of their own: adjacency across robots means only "both on the world body".
    # An SRDF disables pairs of its own URDF only (within a robot, never across two).
    adjacent = set() if robot.parts else adjacent_links(robot) | disabled_links(robot)
    moving = robot.chain.ancestors[robot.collision_frames].any(axis=1).tolist()
    arm = robot.arm_of
    n = len(arm)
    return [
        (a, b)
        for a in range(n)
        for b in range(a + 1, n)
        if arm[a] != arm[b]
        and min(arm[a], arm[b]) >= 0
        and (a, b) not in adjacent
        and (moving[a] or moving[b])
    ]


class BoundedMinimum:
    """The exact minimum over pairs, computing only the pairs that could be it (module doc).

    Args:
        robot: The robot (for the bounds).
        pairs: The pairs ``(a, b)`` of collision-link indices.
        one: ``one(p)``: pair p's distance at the configuration of the current query [m].
        every: ``every()``: every pair's distance at that configuration [m], shape (P,).
    """

    def __init__(
        self,
        robot: Robot,
        pairs: Sequence[tuple[int, int]],
        one: Callable[[int], float],
        every: Callable[[], np.ndarray],
    ) -> None:
        self._B = pair_bounds(robot, list(pairs))
        self._Bmax = self._B.max(axis=0, initial=0.0)
        self._one, self._every = one, every
        self._q_ref: np.ndarray | None = None
        self._L = np.zeros(len(pairs))  # lower bounds of the pairs' distances at q_ref [m]
        self._Lmin = math.inf
        self._last: tuple[bytes | None, np.ndarray] = (None, self._L)  # q and its bounds
        self.computed = 0  # pairs computed one by one, and rebasings (for the bench)
        self.rebased = 0

    def _rebase(self, q: np.ndarray, bound: np.ndarray) -> None:
        """Make ``q`` the reference, ``bound`` (valid at ``q``) the pairs' lower bounds."""
        self._L, self._q_ref = bound.copy(), np.array(q, dtype=float)
        self._Lmin = float(bound.min())
        self.rebased += 1

    def rebase(self, q: np.ndarray) -> None:
        """Make ``q`` the reference (the bounds moved to it; computed pairs exact).

        Call it at the configurations a run passes through (not at every trial point): the
        bounds then loosen with the distance travelled, not with the search's back and forth.
        """
        if self._q_ref is None:
            return
        if self._last[0] == q.tobytes():
            self._rebase(q, self._last[1])
        else:
            self._rebase(q, self._L - self._B @ np.abs(q - self._q_ref))

    def minimum(self, q: np.ndarray, cap: float = math.inf) -> tuple[float, int]:
        """``(d, p)``: the minimum pair distance at ``q`` [m] and its pair, or ``(cap, -1)``.

        Args:
            q: The configuration of the current query (``one`` and ``every`` answer for it).
            cap: A distance the caller has already [m]: pairs that cannot come closer than
                it are not computed, and when none does, ``(cap, -1)`` is returned.
        """
        if self._q_ref is None:  # the first query: every pair, exactly
            if not len(self._L):
                return cap, -1
            D = np.asarray(self._every(), dtype=float)
            self._rebase(q, D)
            self._last = (q.tobytes(), D)
            k = int(D.argmin())
            return (float(D[k]), k) if D[k] < cap else (cap, -1)
        dq = np.abs(q - self._q_ref)
        if self._Lmin - self._Bmax @ dq > cap + MARGIN:  # one bound for every pair
            return cap, -1
        bound = self._L - self._B @ dq  # lower bounds at q
        exact: dict[int, float] = {}  # the pairs computed, at q
        best, p = cap, -1
        while True:  # the pair of the smallest bound, until no bound is below the best
            j = int(bound.argmin())
            if bound[j] > best + MARGIN:
                break
            exact[j] = d = self._one(j)
            bound[j] = math.inf
            if d < best:
                best, p = d, j
        for j, d in exact.items():  # still a lower bound at the reference, and a tighter one
            self._L[j] = max(self._L[j], d - float(self._B[j] @ dq))
            bound[j] = d
        self.computed += len(exact)
        self._last = (q.tobytes(), bound)
        if len(exact) > STALE:  # far from the reference: q becomes it (no pair computed for that)
            self._rebase(q, bound)
        return best, p
