"""Cheap lower bounds for culling the certified fcl world's exact queries.

Each link's bounding capsule (:attr:`LinkShapes.cap`) gives a lower bound of its distance
to an obstacle part (the part's face planes, or a sphere's or capsule's core segment) and to
another link (capsule against capsule). :class:`~baornn_cli.geometry.collision.CollisionWorld`
queries exactly only what these bounds cannot rule out; :data:`BOUND_EPS` covers their
rounding.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from baornn_cli.geometry.collision_shapes import LinkShapes, ObstacleParts
from baornn_cli.geometry.convex import segment_segment_distance

#: Margin for floating-point rounding in bounds [m] (far above their ~1e-15 m error).
BOUND_EPS = 1e-9


def obstacle_lower_bounds(
    links: LinkShapes, parts: ObstacleParts, T_links_batch: np.ndarray
) -> np.ndarray:
    """Lower bounds of every link's distance to the obstacles, for many configurations at once.

    Each link's bounding capsule is tested against each obstacle's face planes
    (``dist(x, P) >= a·x - b`` for every face plane) or, for spheres and capsules, against
    their core segment. Valid lower bounds where positive; a value ``<= 0`` means contact
    cannot be excluded.

    Args:
        links: The link shapes.
        parts: The obstacle parts at their current poses.
        T_links_batch: Link poses in the world, shape (N, L, 4, 4) or (L, 4, 4).

    Returns:
        Lower bounds [m], shape (N, L) (or (L,)); +inf for an empty scene.
    """
    T = np.asarray(T_links_batch, dtype=float)
    single = T.ndim == 3
    T = T[None] if single else T
    ends = links.cap @ np.swapaxes(T[..., :3, :3], -1, -2) + T[:, :, None, :3, 3]
    out = np.full(T.shape[:2], np.inf)
    for core, hull, r in zip(parts.core, parts.hull, parts.radius, strict=True):
        if hull is None:
            c0, c1 = core[0], core[-1]
            lb = segment_segment_distance(ends[:, :, 0], ends[:, :, 1], c0, c1) - r
        else:
            s = (ends.reshape(-1, 3) @ hull.normals.T).reshape(*ends.shape[:3], -1)
            lb = np.maximum((s - hull.offsets).min(axis=2).max(axis=2), 0.0)  # (N, L)
        np.minimum(out, lb - links.cap_r, out=out)
    return out[0] if single else out


def pair_lower_bounds(
    links: LinkShapes, T_links: np.ndarray, pairs: Sequence[tuple[int, int]]
) -> np.ndarray:
    """Lower bounds of each link pair's distance from the bounding capsules [m], shape (P,).

    Args:
        links: The link shapes.
        T_links: World poses of the links, shape (L, 4, 4).
        pairs: Link index pairs ``(a, b)``.
    """
    T = np.asarray(T_links, float)
    ends = links.cap @ np.swapaxes(T[:, :3, :3], -1, -2) + T[:, None, :3, 3]  # (L, 2, 3)
    a = np.array([p for p, _ in pairs], dtype=np.intp)
    b = np.array([q for _, q in pairs], dtype=np.intp)
    d = segment_segment_distance(ends[a, 0], ends[a, 1], ends[b, 0], ends[b, 1])
    return np.asarray(d - links.cap_r[a] - links.cap_r[b])
