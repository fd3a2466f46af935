"""Arm–arm pairs: which link pairs of a composed robot are checked, and their culled minimum.

Arm–arm pairs are every collision link of one arm against every collision link of another
(:attr:`Robot.arm_of`), less the pairs of which neither link moves (two bases: checked once,
at the start) and, for arms of one URDF, the pairs self-collision leaves out too: links
adjacent in the kinematic tree (:func:`~baornn_cli.geometry.self_pairs.adjacent_links`).
They enter the objective as any link–obstacle pair: ``d > d_min`` and the penalty's
minimum (docs/method.md, "Two arms").

:class:`BoundedMinimum` gives their exact minimum without computing every pair each time.
From a reference configuration ``q_ref`` whose pair distances ``D`` are known, pair p is at
least ``D_p - B_p @ |q - q_ref|`` away (:func:`~baornn_cli.geometry.self_pairs.pair_bounds`:
``B_p`` bounds how fast each joint can close the pair). The pair of the smallest bound is
computed, then every pair whose bound is not above the best distance so far; when that
takes more than :data:`STALE` pairs, every pair is computed and ``q`` becomes the reference.
A caller that already has a distance (the link–obstacle minimum) passes it as a cap: pairs
whose bound is above it are not computed (first by one bound for all pairs,
``min D - max_p B_p @ |dq|``), since only the smaller of the two matters to the objective.
No pair is skipped that could be the minimum (tested against the exhaustive minimum).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from baornn_cli.geometry.self_pairs import adjacent_links, pair_bounds
from baornn_cli.robot.model import Robot

__all__ = ["MARGIN", "STALE", "BoundedMinimum", "arm_pairs"]

#: Margin on the bounds for GJK's tolerance and rounding [m].
MARGIN = 1e-9

#: Pairs computed beyond the reference's closest one after which the reference is renewed.
STALE = 6


def arm_pairs(robot: Robot) -> list[tuple[int, int]]:
    """The arm–arm pairs ``(a, b)``, ``a < b``, of collision-link indices (see module doc)."""
    if not robot.arm_of:
        return []
    # Robots of their own: adjacency across robots means only "both on the world body".
    adjacent = set() if robot.parts else adjacent_links(robot)
    moving = robot.chain.ancestors[robot.collision_frames].any(axis=1).tolist()
    arm = robot.arm_of
    n = len(arm)
    return [
        (a, b)
        for a in range(n)
        for b in range(a + 1, n)
        if arm[a] != arm[b] and (a, b) not in adjacent and (moving[a] or moving[b])
    ]


class BoundedMinimum:
    """The exact minimum over pairs, computing only the pairs that could be it (module doc).

    Args:
        robot: The robot (for the bounds).
        pairs: The pairs ``(a, b)`` of collision-link indices.
        one: ``one(p)``: pair p's distance at the configuration of the current query [m].
        every: ``every()``: every pair's distance at that configuration [m], shape (P,).
        q_ref: A configuration at which ``every()`` may be called first.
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
        self._Dmin = math.inf
        self._one, self._every = one, every
        self._q_ref: np.ndarray | None = None
        self._D = np.zeros(len(pairs))
        self._k = 0
        self.renewals = 0  # references renewed (all pairs computed), for the bench

    def reset(self, q: np.ndarray) -> tuple[float, int]:
        """Compute every pair at ``q`` (the current query's), make ``q`` the reference."""
        self._D = np.asarray(self._every(), dtype=float)
        self._q_ref = np.array(q, dtype=float)
        self._k = int(np.argmin(self._D)) if len(self._D) else -1
        self._Dmin = float(self._D[self._k]) if self._k >= 0 else math.inf
        self.renewals += 1
        return self._Dmin, self._k

    def minimum(self, q: np.ndarray, cap: float = math.inf) -> tuple[float, int]:
        """``(d, p)``: the minimum pair distance at ``q`` [m] and its pair, or ``(cap, -1)``.

        Args:
            q: The configuration of the current query (``one`` and ``every`` answer for it).
            cap: A distance the caller has already [m]: pairs that cannot come closer than
                it are not computed, and when none does, ``(cap, -1)`` is returned.
        """
        if not len(self._D) and self._q_ref is not None:
            return cap, -1
        if self._q_ref is None:
            d, k = self.reset(q)
            return (d, k) if d < cap else (cap, -1)
        dq = np.abs(q - self._q_ref)
        if self._Dmin - self._Bmax @ dq > cap + MARGIN:  # one bound for every pair
            return cap, -1
        bound = self._D - self._B @ dq
        j0 = int(bound.argmin())  # the pair that could be closest
        if bound[j0] > cap + MARGIN:
            return cap, -1
        d0 = self._one(j0)
        best, p = (d0, j0) if d0 < cap else (cap, -1)
        bound[j0] = math.inf
        near = np.flatnonzero(bound <= best + MARGIN)
        if len(near) > STALE:  # the reference is far: every pair, and a new reference
            d, k = self.reset(q)
            return (d, k) if d < cap else (cap, -1)
        for j in near.tolist():
            d = self._one(j)
            if d < best:
                best, p = d, j
        return best, p
