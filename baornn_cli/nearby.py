"""Rigorous bounds for configurations near a state whose exact distances are known.

The optimised BAORNN path (see :mod:`baornn_cli.objective`) decides most comparisons from
these bounds and computes exact distances only where a bound cannot decide. Every bound
here encloses the *computed* exact distance (the collision module's certified value, within
``EXACT_TOL`` of the true one), so a decision taken from a bound is the decision the exact
value would give.
"""

from __future__ import annotations

import math

import numpy as np

from baornn_cli.collision import BOUND_EPS, CollisionWorld, Witnesses
from baornn_cli.convex import EXACT_TOL

#: Relative slack on penalty bounds, covering the rounding of ``d**beta`` (a few ulp).
PENALTY_SLACK = 1e-12


def distance_intervals(
    d_base: np.ndarray, T_base: np.ndarray, T: np.ndarray, radius: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Rigorous intervals of every link's computed distance at poses near a known state.

    A pose change ``(dR, dt)`` moves every point of link i by at most
    ``delta_i = |dt| + |dR|_F r_i`` (``|dR|_2 <= |dR|_F``; ``r_i`` the largest hull-vertex
    radius), so the true distance changes by at most ``delta_i``. A computed distance is
    within ``EXACT_TOL`` of the true one, at the base and at the new pose: hence
    ``+- (delta_i + 2 EXACT_TOL)``, plus a rounding margin. Where a link may touch (a bound
    ``<= 0``) computed values are uncertified penetration estimates: the lower end is -inf.

    Args:
        d_base: Computed per-link distances at the base state [m], shape (L,).
        T_base: Link poses at the base state, shape (L, 4, 4).
        T: Link poses at N nearby configurations, shape (N, L, 4, 4).
        radius: Hull radius of each link [m], shape (L,).

    Returns:
        ``(lo, hi)`` [m], each shape (N, L): every computed distance lies in ``[lo, hi]``.
    """
    dT = T[..., :3, :] - T_base[:, :3, :]  # (N, L, 3, 4)
    sq = (dT * dT).sum(axis=-2)  # (N, L, 4): squared column norms of dR, then of dt
    delta = np.sqrt(sq[..., :3].sum(axis=-1)) * radius + np.sqrt(sq[..., 3])
    delta += 2 * EXACT_TOL + BOUND_EPS
    hi = np.maximum(d_base, 0.0) + delta
    lo = d_base - delta
    lo[~(lo > 0.0)] = -np.inf  # touching possible: computed values are not certified there
    return lo, hi


def witness_in_link_frames(T_base: np.ndarray, w: Witnesses) -> np.ndarray:
    """The base witness points in their links' frames, homogeneous, shape (L, 4, 1).

    Depends only on the base, so a caller may keep it while the base stays the same.
    """
    Rb, tb = T_base[:, :3, :3], T_base[:, :3, 3]
    yh = np.empty((len(tb), 4, 1))
    yh[:, :3, 0] = ((w.p_link - tb)[:, None, :] @ Rb)[:, 0]
    yh[:, 3] = 1.0
    return yh


def witness_bounds(
    world: CollisionWorld,
    T_base: np.ndarray,
    w: Witnesses,
    T: np.ndarray,
    y_h: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Bounds on each link's true distance at poses near a base pose with known witnesses.

    Upper: the base witness point, carried rigidly with the link, stays in the link hull,
    so ``d <= |p_link' - p_obs|`` (nearly tight: the error is second order in the
    tangential motion). Lower: any unit ``u`` separates by at least the slab
    ``min_obstacle u.x - max_link' u.y``; ``u`` is the base certificate's normal and
    ``min_obstacle u.x`` its obstacle support (static). Valid for a scene of one
    obstacle without radius (None otherwise); links in contact at the base get
    ``(-inf, inf)``.

    Args:
        world: The collision world.
        T_base: Link poses at the base, shape (L, 4, 4).
        w: The base's witnesses (:meth:`CollisionWorld.pair_witnesses` of all links).
        T: Link poses at N nearby configurations, shape (N, L, 4, 4).
        y_h: :func:`witness_in_link_frames` of the base, if the caller kept it.

    Returns:
        ``(lo, hi)`` [m], each (N, L), bounding the true distances; or None.
    """
    if not world.single_plain_obstacle:
        return None
    yh = witness_in_link_frames(T_base, w) if y_h is None else y_h
    T3 = T[..., :3, :]  # (N, L, 3, 4)
    p_new = (T3 @ yh)[..., 0]  # (N, L, 3): the witness carried with the link
    gap = w.p_obs - p_new
    hi = np.sqrt((gap * gap).sum(axis=-1))
    # u . (R y + t) over the hull vertices y, homogeneous: the link's support along u.
    support = (w.normal[:, None, :] @ T3 @ world.padded_link_hulls_h).max(axis=-1)[..., 0]
    lo = w.obs_min - support
    bad = ~(w.d > 0)
    if bad.any():
        lo[:, bad], hi[:, bad] = -np.inf, np.inf
    return lo, hi


def computed_bounds(lo_true: np.ndarray, hi_true: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Turn bounds on true distances into bounds on the computed (certified) distances.

    A computed positive distance is within ``EXACT_TOL`` of the true one. Where the true
    lower bound is ``<= 0`` the link may touch, and computed values there are uncertified
    penetration estimates: the lower end is -inf.

    Args:
        lo_true: Lower bounds of the true distances [m], any shape.
        hi_true: Upper bounds [m], same shape.

    Returns:
        ``(lo, hi)`` [m] enclosing the computed distances.
    """
    slack = EXACT_TOL + BOUND_EPS
    lo = lo_true - slack
    lo[~(lo > 0.0)] = -np.inf
    return lo, hi_true + slack


def penalty_bounds(d_lo: float, d_hi: float, Lambda: float, beta: float) -> tuple[float, float]:
    """Bounds of the computed penalty ``Lambda / d**beta`` (inf for ``d <= 0``) for d in a range.

    The penalty decreases with ``d``; ``PENALTY_SLACK`` covers the rounding of the power.

    Args:
        d_lo: Lower bound of the computed minimum distance [m].
        d_hi: Upper bound [m].
        Lambda: Penalty weight (> 0).
        beta: Exponent.

    Returns:
        ``(p_lo, p_hi)``.
    """
    p_lo = Lambda / d_hi**beta * (1.0 - PENALTY_SLACK) if d_hi > 0.0 else math.inf
    p_hi = Lambda / d_lo**beta * (1.0 + PENALTY_SLACK) if d_lo > 0.0 else math.inf
    return p_lo, p_hi
