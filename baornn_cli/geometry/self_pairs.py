"""Self-collision pairs of a robot and a bound on how far its links move.

A self pair is two collision links that are not adjacent in the kinematic tree
(:func:`adjacent_links`), not disabled by the robot's SRDF (:func:`disabled_links`), and do
not touch at home (checked by the engines). The engines
use :func:`pair_bounds` to skip pairs that cannot be the closest one: when every joint moves
by ``|dq|`` from a configuration whose pair distances ``D`` are known, each pair's distance is
at least ``D - B @ |dq|``.
"""

from __future__ import annotations

import numpy as np

from baornn_cli.robot.model import Robot


def adjacent_links(robot: Robot) -> set[tuple[int, int]]:
    """Pairs ``(a, b)``, ``a < b``, of collision links adjacent in the kinematic tree.

    Frames joined by fixed (or held) joints form one rigid body. Two collision links are
    adjacent when they are on one body (their distance never changes), or when one's body is
    the nearest ancestor body carrying collision geometry of the other's (bodies without
    collision geometry in between are skipped): a parent and its child.
    """
    links = robot.chain.links()
    parent = {f: p for f, p, _, _ in links}
    joint = {f: j for f, _, j, _ in links}

    def body(f: int) -> int:  # the frame heading f's rigid body
        while f in parent and joint[f] < 0:
            f = parent[f]
        return f

    members: dict[int, list[int]] = {}
    for i, f in enumerate(robot.collision_frames.tolist()):
        members.setdefault(body(f), []).append(i)
    pairs: set[tuple[int, int]] = set()
    for b, own in members.items():
        pairs.update((x, y) for x in own for y in own if x < y)
        a = b
        while a in parent:  # up to the nearest body with collision geometry
            a = body(parent[a])
            if a in members:
                pairs.update((min(x, y), max(x, y)) for x in own for y in members[a])
                break
    return pairs


def disabled_links(robot: Robot) -> set[tuple[int, int]]:
    """Pairs ``(a, b)``, ``a < b``, of collision links whose collisions the SRDF disables."""
    index = {g.name: i for i, g in enumerate(robot.collision_links)}
    pairs = set()
    for x, y in robot.disabled_pairs:
        if x in index and y in index:
            a, b = sorted((index[x], index[y]))
            pairs.add((a, b))
    return pairs


def displacement_bounds(robot: Robot) -> np.ndarray:
    """How far each collision link's points can move per unit joint motion, shape (L, m).

    ``A[l, j]`` bounds the speed of every point of collision link l per unit of joint j
    (m/rad or m/m): for a revolute joint upstream of the link, the largest distance of a
    link point from the joint's axis over all configurations (bounded by the lengths of the
    frame offsets between them, prismatic extents and the link's radius about its frame); 1
    for an upstream prismatic joint; 0 for a joint not upstream. So a point moves by at most
    ``A[l] @ |q - q_ref|`` [m] between ``q_ref`` and ``q`` (one joint at a time, each an arc
    of radius at most ``A[l, j]``).
    """
    return _bounds(robot)[0]


def pair_bounds(robot: Robot, pairs: list[tuple[int, int]]) -> np.ndarray:
    """Rate at which each pair's distance can shrink per unit joint motion, shape (P, m).

    ``B[p] = A[a] + A[b]`` (:func:`displacement_bounds`) except for joints upstream of both
    links: those move the two rigidly together and leave the distance unchanged (zero). So
    ``d_p(q) >= d_p(q_ref) - B[p] @ |q - q_ref|``.
    """
    A, upstream = _bounds(robot)
    rows = [(A[a] + A[b]) * ~(upstream[a] & upstream[b]) for a, b in pairs]
    return np.array(rows, dtype=float).reshape(len(pairs), robot.n_joints)


def _bounds(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """:func:`displacement_bounds` and whether each joint is upstream of each link, (L, m)."""
    chain = robot.chain
    links = chain.links()
    parent = {f: p for f, p, _, _ in links}
    joint = {f: j for f, _, j, _ in links}
    offset = {f: float(np.linalg.norm(T[:3, 3])) for f, _, _, T in links}
    extent = {  # how far a prismatic joint can push its frame's origin
        f: max(abs(float(robot.lower[j])), abs(float(robot.upper[j])))
        if j >= 0 and chain.prismatic[j]
        else 0.0
        for f, _, j, _ in links
    }
    A = np.zeros((len(robot.collision_links), robot.n_joints))
    upstream = np.zeros(A.shape, dtype=bool)
    for li, (g, f) in enumerate(
        zip(robot.collision_links, robot.collision_frames.tolist(), strict=True)
    ):
        reach = float(np.linalg.norm(np.asarray(g.hull, float), axis=1).max())
        while f in parent:  # up to the root; reach = bound on |point - origin of f|
            j = joint[f]
            if j >= 0:
                A[li, j] = 1.0 if chain.prismatic[j] else reach
                upstream[li, j] = True
            reach += offset[f] + extent[f]
            f = parent[f]
    return A, upstream
