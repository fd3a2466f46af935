"""Certificates for python-fcl's distances, and the numpy GJK where one fails.

fcl's GJK stops early on ties (parallel faces, aligned edges), so each of its answers is
checked: its witness points ``pa``, ``pb`` give an upper bound ``|pb - pa|``, the slab between
the two shapes' support planes normal to ``pb - pa`` a lower bound; the answer is accepted
when the bounds agree to :data:`~baornn_cli.geometry.convex.EXACT_TOL`, and otherwise
recomputed by :func:`~baornn_cli.geometry.convex.gjk_distance`. A contact fcl claims is
accepted when a common point of both hulls proves it (:func:`verified_contact`). See
:mod:`baornn_cli.geometry.collision` for the penetration convention.
"""

from __future__ import annotations

import math

import numpy as np

from baornn_cli.geometry.collision_shapes import LinkShapes, ObstacleParts
from baornn_cli.geometry.convex import EXACT_TOL, Hull, gjk_distance


def inside(hull: Hull, x: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether point ``x`` lies in the polytope (within ``tol`` of every face plane)."""
    return bool((hull.normals @ x - hull.offsets <= tol).all())


def segment_hits(hull: Hull, p: np.ndarray, q: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether segment p–q meets the polytope (clip against every face plane)."""
    sp, sq = hull.normals @ p - hull.offsets, hull.normals @ q - hull.offsets
    lo, hi = 0.0, 1.0
    for a, b in zip(sp, sq, strict=True):
        if a > tol and b > tol:
            return False
        if a > tol or b > tol:
            t = a / (a - b)
            lo, hi = (max(lo, t), hi) if a > tol else (lo, min(hi, t))
    return lo <= hi + 1e-12


def certify_parts(
    links: LinkShapes,
    parts: ObstacleParts,
    j: int,
    link: np.ndarray,
    R: np.ndarray,
    t: np.ndarray,
    d_fcl: list[float],
    w: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Accept fcl's core distances that a separating slab proves; redo the others.

    For fcl's witnesses ``pa`` (link) and ``pb`` (obstacle core), ``u = (pb - pa)/|pb - pa|``:
    the slab between the link's and the obstacle's support planes normal to ``u`` has
    width ``lower <= true distance <= |pb - pa|``. fcl's ``d`` is accepted when
    ``d > 0``, ``| |pb - pa| - d | <= EXACT_TOL`` and ``d - lower <= EXACT_TOL``.

    Args:
        links: The link shapes.
        parts: The obstacle parts at their current poses.
        j: Obstacle part index.
        link: Link of each pair, shape (k,).
        R: Link rotations, shape (k, 3, 3).
        t: Link translations [m], shape (k, 3).
        d_fcl: fcl's distances [m], k values.
        w: fcl's witnesses ``(pa, pb)`` [m], shape (k, 2, 3).

    Returns:
        ``(d (k,), pa (k, 3), pb (k, 3))``, certified (or recomputed) [m].
    """
    tol, sqrt = EXACT_TOL, math.sqrt
    n = (w[:, 1] - w[:, 0]).tolist()
    tl = t.tolist()
    Rl = R.reshape(-1, 9).tolist()
    dn, u, m, tu = [], [], [], []
    for (x, y, z), (r0, r1, r2, r3, r4, r5, r6, r7, r8), (t0, t1, t2) in zip(
        n, Rl, tl, strict=True
    ):
        norm = sqrt(x * x + y * y + z * z)
        s = 1.0 / norm if norm > 0 else 0.0
        ux, uy, uz = x * s, y * s, z * s
        dn.append(norm)
        u.append((ux, uy, uz))
        m.append(
            (
                r0 * ux + r3 * uy + r6 * uz,
                r1 * ux + r4 * uy + r7 * uz,
                r2 * ux + r5 * uy + r8 * uz,
            )
        )  # R^T u: the normal in the link frame
        tu.append(t0 * ux + t1 * uy + t2 * uz)
    # Supports, stacked per pair: (k, V, 3) @ (k, 3, 1) and (k, 1, 3) @ (3, V_obstacle).
    ua = np.array(u)
    link_max = (links.padded[link] @ np.array(m)[:, :, None]).max(axis=1)[:, 0].tolist()
    om_a = (ua[:, None, :] @ parts.core_t[j]).min(axis=2)[:, 0]
    obs_min = om_a.tolist()
    bad = [
        i
        for i, (di, ni, lm, om, ti) in enumerate(zip(d_fcl, dn, link_max, obs_min, tu, strict=True))
        if not (di > 0 and abs(ni - di) <= tol and di - (om - (lm + ti)) <= tol)
    ]
    d = np.array(d_fcl)
    pa, pb = w[:, 0].copy(), w[:, 1].copy()
    for i in bad:
        li = link[i]
        if d[i] > 0 or not verified_contact(links, parts, j, li, R[i], t[i], pa[i], pb[i]):
            world = links.vertices[li] @ R[i].T + t[i]
            g, a, b = gjk_distance(
                world, parts.core[j], direction=np.array(u[i]) if dn[i] > 0 else None
            )
            if g > 0:
                d[i], pa[i], pb[i] = g, a, b
                continue
            if d[i] > 0:  # fcl missed the contact: depth unknown
                d[i], pa[i], pb[i] = 0.0, a, b
                continue
        d[i] = min(d[i], 0.0)
    return d, pa, pb


def verified_contact(
    links: LinkShapes,
    parts: ObstacleParts,
    j: int,
    li: int,
    R: np.ndarray,
    t: np.ndarray,
    pa: np.ndarray,
    pb: np.ndarray,
) -> bool:
    """Whether fcl's contact claim (link ``li`` at ``(R, t)``, part ``j``) has a common point."""
    link = links.hulls[li]
    hull = parts.hull[j]
    if hull is not None:
        return inside(hull, pa) or inside(link, R.T @ (pb - t))
    core = (parts.core[j] - t) @ R  # core in the link frame
    if len(core) == 1:
        return inside(link, core[0])
    return segment_hits(link, core[0], core[-1])


def certify_pair(
    d: float, nearest_points: tuple[np.ndarray, np.ndarray], wa: np.ndarray, wb: np.ndarray
) -> float:
    """The distance ``d`` fcl gave between hulls ``wa`` and ``wb`` (world vertices), if certified.

    The certificate is the same separating slab as :func:`certify_parts`; otherwise the numpy
    GJK's distance, or in contact ``min(d, 0)`` (fcl's EPA depth, or 0).
    """
    pa, pb = (np.asarray(p, float) for p in nearest_points)
    gap = float(np.linalg.norm(pb - pa))
    if d > 0 and gap > 0 and abs(gap - d) <= EXACT_TOL:
        u = (pb - pa) / gap
        lower = float((wb @ u).min() - (wa @ u).max())
        if d - lower <= EXACT_TOL:
            return d
    g = gjk_distance(wa, wb)[0]
    return g if g > 0 else min(d, 0.0)
