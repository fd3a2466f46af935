"""Collision world against independent references: analytic formulas and brute force."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import default_world
from scipy.optimize import linprog
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from baornn_cli.geometry.collision import CollisionWorld
from baornn_cli.inputs.scene import Obstacle, Scene

CUBE = np.array(list(itertools.product((-0.5, 0.5), repeat=3)), dtype=float)
TOL = 2e-6


# ---------------------------------------------------------------- references
def _pt_seg(p, a, b):
    d = b - a
    t = np.clip(np.einsum("...i,...i", p - a, d) / np.einsum("...i,...i", d, d), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * d), axis=-1)


def _pt_tri(p, a, b, c):
    """Point–triangle distance: plane distance if the projection is inside, else edges."""
    n = np.cross(b - a, c - a)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    h = np.einsum("...i,...i", p - a, n)
    x = p - h[..., None] * n
    inside = np.ones(np.broadcast(p[..., 0], a[..., 0]).shape, bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("...i,...i", np.cross(v - u, x - u), n) >= 0
    edge = np.minimum(np.minimum(_pt_seg(p, a, b), _pt_seg(p, b, c)), _pt_seg(p, c, a))
    return np.where(inside, np.abs(h), edge)


def _seg_seg(p1, q1, p2, q2):
    """Segment–segment distance: the interior stationary point if valid, else endpoint cases."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, b, e = (np.einsum("...i,...i", x, y) for x, y in ((d1, d1), (d1, d2), (d2, d2)))
    c, f = np.einsum("...i,...i", d1, r), np.einsum("...i,...i", d2, r)
    den = a * e - b * b
    ok = den > 1e-12 * a * e
    safe = np.where(ok, den, 1.0)
    s, t = (b * f - c * e) / safe, (a * f - b * c) / safe
    inner = np.linalg.norm(r + s[..., None] * d1 - t[..., None] * d2, axis=-1)
    inner = np.where(ok & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1), inner, np.inf)
    ends = np.minimum.reduce(
        [_pt_seg(p1, p2, q2), _pt_seg(q1, p2, q2), _pt_seg(p2, p1, q1), _pt_seg(q2, p1, q1)]
    )
    return np.minimum(inner, ends)


def _features(points):
    """(vertices, triangles, edges) of the hull of 1, 2 or >= 4 points."""
    if len(points) <= 2:
        return points, np.zeros((0, 3), int), np.array([[0, 1]]) if len(points) == 2 else None
    tri = ConvexHull(points).simplices
    edges = np.unique(
        np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1), axis=0
    )
    return points, tri, edges


def brute_distance(A, B):
    """Exact distance between disjoint hulls: min of vertex–triangle and edge–edge pairs."""
    (va, ta, ea), (vb, tb, eb) = _features(A), _features(B)
    d = [np.inf]
    if len(tb):
        d.append(_pt_tri(va[:, None], vb[tb[:, 0]], vb[tb[:, 1]], vb[tb[:, 2]]).min())
    if len(ta):
        d.append(_pt_tri(vb[:, None], va[ta[:, 0]], va[ta[:, 1]], va[ta[:, 2]]).min())
    if ea is not None and eb is not None:
        d.append(
            _seg_seg(va[ea[:, 0]][:, None], va[ea[:, 1]][:, None], vb[eb[:, 0]], vb[eb[:, 1]]).min()
        )
    if len(va) == 1 and len(vb) <= 2:
        d.append(_pt_seg(va[0], vb[0], vb[-1]))
    return float(min(d))


def intersects(A, B):
    """Whether conv(A) and conv(B) share a point (LP feasibility)."""
    na, nb = len(A), len(B)
    eq = np.zeros((5, na + nb))
    eq[:3, :na], eq[:3, na:], eq[3, :na], eq[4, na:] = A.T, -B.T, 1, 1
    res = linprog(
        np.zeros(na + nb), A_eq=eq, b_eq=[0, 0, 0, 1, 1], bounds=(0, None), method="highs"
    )
    return res.status == 0


def obstacle(kind, core, radius=0.0):
    core = np.asarray(core, float).reshape(-1, 3)
    return Obstacle(kind, kind, np.eye(4), core, np.zeros((0, 3), int), core, radius)


def pose(R=None, t=(0, 0, 0)):
    T = np.eye(4)
    T[:3, :3] = np.eye(3) if R is None else R
    T[:3, 3] = t
    return T


def random_points(rng, n):
    return rng.normal(size=(n, 3)) * rng.uniform(0.05, 0.25, 3)


# ----------------------------------------------------------- analytic cases
def test_convex_vs_box_bug_case_is_exact():
    """The case fcl gets wrong for Convex vs Box (2.449) gives 2.0 here: boxes are 8 corners."""
    world = CollisionWorld([CUBE], Scene((obstacle("box", CUBE + np.array([3, 0, 0])),)))
    assert world.link_distances(pose()[None])[0] == pytest.approx(2.0, abs=1e-9)


def test_axis_aligned_ties_match_analytic_box_and_sphere_distances(monkeypatch):
    """Unit-cube link vs box and sphere on a grid of aligned offsets (fcl's GJK stops early there,
    e.g. 1.658 for a point 2 m from a face centre) equals the analytic AABB formulas; the
    certificate catches those cases and the numpy GJK fallback is exercised."""
    import baornn_cli.geometry.collision_certify as certify

    calls = []
    real = certify.gjk_distance
    monkeypatch.setattr(certify, "gjk_distance", lambda *a, **k: calls.append(1) or real(*a, **k))
    box = CollisionWorld([CUBE], Scene((obstacle("box", CUBE * [1, 2, 0.5]),)))
    ball = CollisionWorld([CUBE], Scene((obstacle("sphere", [0, 0, 0], 0.25),)))
    Q = Rotation.from_euler("xyz", [0.3, -0.7, 1.1]).as_matrix()
    for off in itertools.product((-2, -1.5, -1.25, 0, 1.25, 1.5, 2), repeat=3):
        off = np.array(off, float)
        gap = np.maximum(np.abs(off) - [1.0, 1.5, 0.75], 0)
        if gap.any():
            assert box.link_distances(pose(t=-off)[None])[0] == pytest.approx(
                np.linalg.norm(gap), abs=TOL
            )
        gap = np.maximum(np.abs(off) - 0.5, 0)
        expected = np.linalg.norm(gap) - 0.25
        if expected > 0:
            assert ball.link_distances(pose(t=off)[None])[0] == pytest.approx(expected, abs=TOL)
            # a rigid motion of the link alone changes the answer only by geometry
            got = ball.link_distances(pose(Q, Q @ off)[None])[0]
            p = CUBE @ Q.T + Q @ off
            assert got == pytest.approx(brute_distance(p, np.zeros((1, 3))) - 0.25, abs=TOL)
    assert calls, "no fcl answer needed the fallback: the tie cases did not test it"


def test_capsule_matches_analytic_segment_box_distance():
    """A z-capsule beside an axis-aligned cube: distance = AABB gap of the segment minus radius."""
    world = CollisionWorld([CUBE], Scene((obstacle("capsule", [[0, 0, -0.3], [0, 0, 0.3]], 0.1),)))
    for off in [(1.2, 0, 0), (1.2, 0.9, 0), (0, 0, 1.5), (0.8, 0.8, 1.1), (-2, 0.3, -0.2)]:
        off = np.array(off, float)
        seg_box = np.array([[off[0], off[0]], [off[1], off[1]], [off[2] - 0.3, off[2] + 0.3]])
        gap = np.maximum(np.maximum(seg_box[:, 0] - 0.5, -0.5 - seg_box[:, 1]), 0)
        got = world.link_distances(pose(t=-off)[None])[0]
        assert got == pytest.approx(np.linalg.norm(gap) - 0.1, abs=TOL)


# --------------------------------------------------------------- brute force
@pytest.mark.parametrize("kind", ["mesh", "sphere", "capsule"])
def test_random_hulls_and_poses_match_brute_force(kind):
    """Random convex links vs random obstacles (polytope, point+r, segment+r) under random poses
    equal the brute-force distance, and the witness points are world-frame and consistent."""
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(60):
        link = random_points(rng, int(rng.integers(4, 30)))
        radius = 0.0 if kind == "mesh" else float(rng.uniform(0.01, 0.1))
        core = {
            "mesh": random_points(rng, int(rng.integers(4, 30))) + rng.uniform(-0.3, 0.3, 3),
            "sphere": rng.uniform(-0.3, 0.3, (1, 3)),
            "capsule": rng.uniform(-0.3, 0.3, (2, 3)),
        }[kind]
        world = CollisionWorld([link], Scene((obstacle(kind, core, radius),)))
        R, t = Rotation.random(random_state=rng).as_matrix(), rng.uniform(-0.4, 0.4, 3)
        p = link @ R.T + t
        if intersects(p, core):
            continue
        expected = brute_distance(p, core) - radius
        T = pose(R, t)[None]
        assert world.link_distances(T)[0] == pytest.approx(expected, abs=TOL)
        p_link, p_obs, d = world.closest_points(T, 0)
        assert d == pytest.approx(expected, abs=TOL)
        if d > 0:
            assert np.linalg.norm(p_link - p_obs) == pytest.approx(d, abs=TOL)
        assert brute_distance(p, p_link[None]) < TOL or intersects(p, p_link[None])
        core_dist = (
            np.linalg.norm(p_obs - core[0])
            if kind == "sphere"
            else _pt_seg(p_obs, core[0], core[1])
            if kind == "capsule"
            else 0.0
            if intersects(core, p_obs[None])
            else brute_distance(core, p_obs[None])
        )
        if d > 0:
            assert core_dist == pytest.approx(radius, abs=TOL)
        checked += 1
    assert checked > 20


def test_segment_distance_helper_handles_points_and_segments():
    """convex.segment_segment_distance (used by the bounds) matches the reference, points too."""
    from baornn_cli.geometry.convex import segment_segment_distance

    rng = np.random.default_rng(5)
    p1, q1, p2, q2 = rng.normal(size=(4, 200, 3))
    assert np.allclose(segment_segment_distance(p1, q1, p2, q2), _seg_seg(p1, q1, p2, q2))
    assert np.allclose(segment_segment_distance(p1, q1, p2, p2), _pt_seg(p2, p1, q1))
    assert np.allclose(segment_segment_distance(p2, p2, p1, q1), _pt_seg(p2, p1, q1))
    assert np.allclose(segment_segment_distance(p1, p1, p2, p2), np.linalg.norm(p1 - p2, axis=1))


def test_penetration_is_never_positive_and_boxes_give_their_depth():
    """Overlapping hulls report d <= 0; for aligned boxes -d is the analytic overlap depth."""
    rng = np.random.default_rng(3)
    for _ in range(60):
        off = rng.uniform(-0.95, 0.95, 3)
        Q = Rotation.random(random_state=rng).as_matrix()
        world = CollisionWorld([CUBE], Scene((obstacle("box", CUBE @ Q.T),)))
        d = world.link_distances(pose(Q, Q @ off)[None])[0]
        assert d <= 0
        assert d == pytest.approx(-np.min(1 - np.abs(off)), abs=1e-6)
    for kind, core, r in (
        ("sphere", [[0.3, 0.1, 0]], 0.2),
        ("capsule", [[0, 0, 0], [2, 0, 0]], 0.1),
        ("mesh", CUBE * 0.1 + 0.45, 0.0),
    ):
        world = CollisionWorld([CUBE], Scene((obstacle(kind, core, r),)))
        assert world.link_distances(pose()[None])[0] <= 0
        assert world.min_distance(pose()[None])[0] <= 0


def test_touching_boxes_give_zero():
    """Face contact is distance 0 (within the certificate tolerance), not positive."""
    world = CollisionWorld([CUBE], Scene((obstacle("box", CUBE + np.array([1, 0.2, 0.1])),)))
    assert abs(world.link_distances(pose()[None])[0]) <= 1e-6


# ------------------------------------------------------- bounds and min_distance
def _random_world(rng):
    links = [
        random_points(rng, int(rng.integers(8, 40))) + np.array([0, 0, 0.1 * i]) for i in range(5)
    ]
    obs = (
        obstacle("mesh", random_points(rng, 30) + np.array([0.3, 0.2, 0.3])),
        obstacle("sphere", [[-0.3, 0.1, 0.2]], 0.05),
        obstacle("capsule", [[0.1, -0.3, 0.0], [0.1, -0.3, 0.4]], 0.04),
    )
    return CollisionWorld(links, Scene(obs))


def test_lower_bounds_never_exceed_exact_distances_and_min_matches():
    """On random poses lower_bounds <= link_distances (and <= 0 in contact), and min_distance
    equals min(link_distances) with the right link."""
    rng = np.random.default_rng(11)
    world = _random_world(rng)
    T = np.stack(
        [
            np.stack(
                [
                    pose(Rotation.random(random_state=rng).as_matrix(), rng.uniform(-0.35, 0.35, 3))
                    for _ in range(5)
                ]
            )
            for _ in range(40)
        ]
    )
    lb = world.lower_bounds(T)
    assert lb.shape == (40, 5)
    for n in range(40):
        d = world.link_distances(T[n])
        assert np.all(lb[n] <= np.maximum(d, 0) + 1e-12)
        assert np.array_equal(world.lower_bounds(T[n]), lb[n])
        dmin, link = world.min_distance(T[n])
        assert dmin == pytest.approx(d.min(), abs=1e-12)
        assert d[link] == pytest.approx(d.min(), abs=1e-12)


def test_empty_scene_is_infinitely_far():
    """No obstacles: every distance and bound is +inf, min_distance is (inf, -1)."""
    world = CollisionWorld([CUBE, CUBE], Scene(()))
    T = np.stack([pose(), pose(t=(1, 0, 0))])
    assert np.all(np.isinf(world.link_distances(T)))
    assert world.min_distance(T) == (float("inf"), -1)
    assert np.all(np.isinf(world.lower_bounds(T[None])))
    assert world.closest_points(T, 1)[2] == float("inf")


def test_hulls_are_exposed_in_link_and_world_frames():
    """link_hulls are link-frame hull vertices; obstacle_hulls world-frame."""
    pts = np.vstack([CUBE, [[0, 0, 0], [0.1, 0.1, 0.1]]])  # interior points are dropped
    world = CollisionWorld([pts], Scene((obstacle("box", CUBE + 5),)))
    assert len(world.link_hulls[0]) == 8 and world.n_links == 1
    assert np.allclose(np.sort(world.obstacle_hulls[0], axis=0), np.sort(CUBE + 5, axis=0))


def test_flat_link_is_rejected():
    """A link whose points span no volume gets a clear error naming the link."""
    with pytest.raises(ValueError, match="collision link 0"):
        CollisionWorld([np.c_[np.eye(3)[:, :2], np.zeros(3)]], Scene(()))


def test_iiwa14_home_is_clear_of_the_default_obstacle():
    """The shipped iiwa14 at home does not touch the default rock."""
    robot, world = default_world()
    T = robot.fk(robot.home)[0][robot.collision_frames]
    d, _ = world.min_distance(T)
    assert d > 0.05
    assert d == pytest.approx(world.link_distances(T).min(), abs=1e-12)


def test_nearest_point_of_a_simplex_matches_a_qp_solver():
    """GJK's subalgorithm (every face tried, Cramer's rule) against scipy's SLSQP on the weights,
    including degenerate simplices (collinear, coplanar, repeated points)."""
    from scipy.optimize import minimize

    from baornn_cli.geometry.convex import _nearest_on_simplex

    rng = np.random.default_rng(7)
    for k in range(300):
        n = int(rng.integers(1, 5))
        w = rng.normal(size=(n, 3)) * rng.choice([1e-3, 1.0, 10.0]) + rng.normal(size=3)
        if n >= 3 and k % 5 == 0:
            w[2] = w[0] + 0.3 * (w[1] - w[0])  # collinear (or coplanar for n = 4)
        if n >= 2 and k % 7 == 0:
            w[1] = w[0]  # a repeated point
        lam, v = _nearest_on_simplex(w)
        assert lam.min() >= -1e-12 and abs(lam.sum() - 1) < 1e-12
        assert np.allclose(lam @ w, v)
        ref = minimize(
            lambda x, w=w: float((x @ w) @ (x @ w)),
            np.full(n, 1 / n),
            jac=lambda x, w=w: 2 * w @ (x @ w),
            bounds=[(0, 1)] * n,
            constraints=[{"type": "eq", "fun": lambda x: x.sum() - 1}],
            method="SLSQP",
            options={"ftol": 1e-16, "maxiter": 500},
        )
        scale = np.abs(w).max()
        assert np.linalg.norm(v) <= np.linalg.norm(ref.x @ w) + 1e-9 * scale, k
