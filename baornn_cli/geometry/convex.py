"""Convex-geometry helpers in plain numpy: hulls, face planes, bounds, a certified GJK.

Everything here works on vertex arrays; nothing depends on python-fcl. The
collision world uses these to build its shapes, to certify fcl's answers (an fcl
distance is accepted only if a separating slab of the same width proves it) and
as the exact fallback where fcl's GJK gives up early.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

#: Gap between upper and lower distance bounds accepted as exact [m].
EXACT_TOL = 1e-10


@dataclass(frozen=True, slots=True)
class Hull:
    """A convex polytope (3-D, non-degenerate) given by its vertices and faces.

    Attributes:
        vertices: Hull vertices [m], shape (V, 3).
        faces: Triangles indexing ``vertices``, outward-oriented, shape (F, 3).
        normals: Unit outward normals of the distinct face planes, shape (K, 3).
        offsets: Plane offsets: ``x`` is inside iff ``normals @ x <= offsets``, shape (K,).
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray


def convex_hull(points: np.ndarray) -> Hull:
    """Return the convex hull of a point set.

    Args:
        points: Points [m], shape (N, 3), spanning a volume.

    Raises:
        ValueError: If the points are fewer than 4, not finite, or (nearly) coplanar.
    """
    from scipy.spatial import ConvexHull, QhullError  # deferred: ~0.3 s to import

    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(pts) < 4 or not np.isfinite(pts).all():
        raise ValueError(f"need at least 4 finite points for a hull, got {len(pts)}")
    try:
        h = ConvexHull(pts)
    except QhullError as exc:
        raise ValueError("points span no volume (flat or degenerate)") from exc
    index = np.full(len(pts), -1)
    index[h.vertices] = np.arange(len(h.vertices))
    vertices = pts[h.vertices]
    faces = index[h.simplices]
    # Qhull's simplices are not consistently oriented; its equations are outward.
    n = np.cross(
        vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]]
    )
    flip = np.einsum("ij,ij->i", n, h.equations[:, :3]) < 0
    faces[flip] = faces[flip][:, ::-1]
    # Coplanar triangles share a plane: keep each plane once (rounded key).
    eq = h.equations
    _, keep = np.unique(np.round(eq, 9), axis=0, return_index=True)
    eq = eq[np.sort(keep)]
    return Hull(vertices, faces.astype(np.int64), eq[:, :3].copy(), -eq[:, 3])


def bounding_capsule(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Return a capsule (segment ``p``–``q``, radius ``r``) containing all points.

    The axis is the points' principal direction; the segment is shortened as far
    as the end caps still cover every point. A sphere is the case ``p == q``.

    Args:
        points: Points [m], shape (N, 3).

    Returns:
        ``p`` (3,), ``q`` (3,) [m] and ``r`` [m], with ``dist(x, [p, q]) <= r`` for all x.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    c = pts.mean(axis=0)
    u = np.linalg.svd(pts - c, full_matrices=False)[2][0]
    t = (pts - c) @ u
    rho = np.linalg.norm((pts - c) - np.outer(t, u), axis=1)
    r = float(rho.max())
    slack = np.sqrt(np.maximum(r * r - rho * rho, 0.0))
    lo, hi = float(np.min(t + slack)), float(np.max(t - slack))
    if lo > hi:
        lo = hi = 0.5 * (lo + hi)
    p, q = c + lo * u, c + hi * u
    # Guard against rounding: grow r to the true covering radius.
    r = max(r, float(segment_point_distance(p, q, pts).max()))
    return p, q, r * (1 + 1e-12) + 1e-12


def segment_point_distance(p: np.ndarray, q: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Distance from points ``x`` (N, 3) to the segment ``p``–``q`` [m], shape (N,)."""
    d = q - p
    dd = float(d @ d)
    t = np.zeros(len(x)) if dd == 0 else np.clip((x - p) @ d / dd, 0.0, 1.0)
    return np.asarray(np.linalg.norm(x - (p + t[:, None] * d), axis=1))


def segment_segment_distance(
    p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray
) -> np.ndarray:
    """Distance between segments ``p1``–``q1`` and ``p2``–``q2`` (broadcast over ``...``).

    Args:
        p1: Start of the first segments [m], shape (..., 3).
        q1: End of the first segments [m], shape (..., 3).
        p2: Start of the second segments [m], shape (..., 3).
        q2: End of the second segments [m], shape (..., 3). Zero-length segments are allowed.

    Returns:
        Distances [m], shape (...).
    """
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("...i,...i", d1, d1)
    e = np.einsum("...i,...i", d2, d2)
    f = np.einsum("...i,...i", d2, r)
    c = np.einsum("...i,...i", d1, r)
    b = np.einsum("...i,...i", d1, d2)
    a_s, e_s = np.where(a > 0, a, 1.0), np.where(e > 0, e, 1.0)
    den = a * e - b * b
    # Ericson, Real-Time Collision Detection 5.1.9, branch-free over the batch.
    s = np.where(
        den > 1e-14 * a_s * e_s, np.clip((b * f - c * e) / np.where(den > 0, den, 1.0), 0, 1), 0.0
    )
    t = (b * s + f) / e_s
    s = np.where(t < 0, np.clip(-c / a_s, 0, 1), np.where(t > 1, np.clip((b - c) / a_s, 0, 1), s))
    t = np.clip(t, 0, 1)
    point2 = e <= 0  # second segment is a point: t = 0
    s = np.where(point2, np.clip(-c / a_s, 0, 1), s)
    t = np.where(point2, 0.0, t)
    point1 = a <= 0  # first segment is a point: s = 0
    s = np.where(point1, 0.0, s)
    t = np.where(point1, np.where(point2, 0.0, np.clip(f / e_s, 0, 1)), t)
    return np.asarray(np.linalg.norm(r + d1 * s[..., None] - d2 * t[..., None], axis=-1))


def _dot(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _affine_nearest(
    s: list[tuple[float, ...]],
) -> tuple[list[float], tuple[float, float, float]] | None:
    """Weights and position of the point of aff(s) nearest the origin (``len(s)`` ≤ 4).

    None if ``s`` is affinely degenerate.

    Solves the Gram system ``G mu = -D s_0`` (``D`` the edges ``s_i - s_0``) by Cramer's
    rule in Python floats: a few hundred times faster than numpy on these 1×1 to 3×3
    systems.
    """
    s0 = s[0]
    d = [(p[0] - s0[0], p[1] - s0[1], p[2] - s0[2]) for p in s[1:]]
    r = [-_dot(di, s0) for di in d]
    n = len(d)
    if n == 0:
        return [1.0], (s0[0], s0[1], s0[2])
    if n == 1:
        g = _dot(d[0], d[0])
        if abs(g) <= 1e-24 * max(g, 1e-300):
            return None
        mu = [r[0] / g]
    elif n == 2:
        a, b, c = _dot(d[0], d[0]), _dot(d[0], d[1]), _dot(d[1], d[1])
        det = a * c - b * b
        if abs(det) <= 1e-24 * max((a + c) ** 2, 1e-300):
            return None
        mu = [(r[0] * c - b * r[1]) / det, (a * r[1] - b * r[0]) / det]
    else:
        g00, g01, g02 = _dot(d[0], d[0]), _dot(d[0], d[1]), _dot(d[0], d[2])
        g11, g12, g22 = _dot(d[1], d[1]), _dot(d[1], d[2]), _dot(d[2], d[2])
        c00, c01, c02 = g11 * g22 - g12 * g12, g02 * g12 - g01 * g22, g01 * g12 - g02 * g11
        det = g00 * c00 + g01 * c01 + g02 * c02
        if abs(det) <= 1e-24 * max((g00 + g11 + g22) ** 3, 1e-300):
            return None
        c11, c12, c22 = g00 * g22 - g02 * g02, g01 * g02 - g00 * g12, g00 * g11 - g01 * g01
        mu = [  # the symmetric inverse (cofactors / det) times r
            (c00 * r[0] + c01 * r[1] + c02 * r[2]) / det,
            (c01 * r[0] + c11 * r[1] + c12 * r[2]) / det,
            (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det,
        ]
    x = [s0[0], s0[1], s0[2]]
    for m_i, d_i in zip(mu, d, strict=True):
        x[0] += m_i * d_i[0]
        x[1] += m_i * d_i[1]
        x[2] += m_i * d_i[2]
    return [1.0 - sum(mu), *mu], (x[0], x[1], x[2])


def _nearest_on_simplex(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Barycentric weights of the point of conv(w) nearest the origin (w: (k, 3), k ≤ 4).

    Every face of the simplex (every subset of its points) is tried: the nearest point of
    the affine hull of a face, if it lies in the face, is a candidate; the nearest wins.
    """
    pts = [tuple(p) for p in w.tolist()]
    best, best_lam = np.inf, np.zeros(len(pts))
    for size in range(1, len(pts) + 1):
        for subset in itertools.combinations(range(len(pts)), size):
            found = _affine_nearest([pts[i] for i in subset])
            if found is None or min(found[0]) < -1e-12:
                continue
            lam, x = found
            n = x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
            if n < best:
                best, best_lam = n, np.zeros(len(pts))
                best_lam[list(subset)] = lam
    return best_lam, best_lam @ w


def gjk_distance(
    a: np.ndarray,
    b: np.ndarray,
    tol: float = EXACT_TOL,
    max_iter: int = 200,
    direction: np.ndarray | None = None,
) -> tuple[float, np.ndarray, np.ndarray]:
    """Distance between conv(a) and conv(b), certified by its duality gap.

    Slow (pure Python, ~1 ms) but robust to the ties (parallel faces, aligned
    edges) on which fcl's GJK stops early. Terminates when the upper bound
    ``||pA - pB||`` and the slab lower bound differ by at most ``tol``.

    Args:
        a: Vertices of the first set [m], shape (N, 3).
        b: Vertices of the second set [m], shape (M, 3).
        tol: Accepted gap between upper and lower bound [m].
        max_iter: Iteration limit.
        direction: Optional guess of the direction from ``a`` to ``b`` (warm start).

    Returns:
        ``(d, pA, pB)``: distance [m] (0.0 if the hulls intersect) and witness points.
    """
    ia, ib = (
        (0, 0)
        if direction is None
        else (int(np.argmax(a @ direction)), int(np.argmin(b @ direction)))
    )
    pa, pb = a[ia], b[ib]
    sa, sb = [pa], [pb]
    last = np.inf  # the distance of the last iteration: GJK's decreases until rounding
    for _ in range(max_iter):
        wa, wb = np.array(sa), np.array(sb)
        lam, v = _nearest_on_simplex(wa - wb)
        keep = lam > 0
        sa, sb = list(wa[keep]), list(wb[keep])
        pa, pb = lam[keep] @ wa[keep], lam[keep] @ wb[keep]
        dist = float(np.linalg.norm(v))
        if dist <= 1e-12 or len(sa) == 4:
            return 0.0, pa, pb
        ia, ib = int(np.argmax(a @ -v)), int(np.argmax(b @ v))
        lower = float((a[ia] - b[ib]) @ v) / dist
        if dist - lower <= tol:
            return dist, pa, pb
        if dist >= last:  # no progress: the gap left is rounding (near-parallel faces)
            return dist, pa, pb
        last = dist
        sa.append(a[ia])
        sb.append(b[ib])
    raise RuntimeError("gjk_distance did not converge")  # pragma: no cover
