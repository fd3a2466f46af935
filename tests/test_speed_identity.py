"""The optimised control path gives the same results as the plain one, and its shortcuts hold."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import MemorySink, short_experiment

from baornn_cli.convex import EXACT_TOL, gjk_distance
from baornn_cli.nearby import computed_bounds, distance_intervals, witness_bounds
from baornn_cli.simulate import REFERENCE_CHUNK, simulate
from baornn_cli.trajectory import load_trajectory

CASES = {
    "circle-lambda0.005": {"traj": "circle", "lambda": 0.005, "duration": 1.5},
    "rectangle-dmin-active": {"traj": "rectangle", "lambda": 0.002, "dmin": 0.2, "duration": 1.0},
    "circle-small-antennae": {"traj": "circle", "lambda": 0.005, "c1": 0.0005, "duration": 1.5},
    "figure8-beta2-tracking-antennae": {
        "traj": "figure8",
        "lambda": 0.003,
        "beta": 2.0,
        "c1": 0.001,
        "antenna_from_tracking": True,
        "duration": 1.0,
    },
    "point-at-joint-limit-small-antennae": {  # plans whose points are clipped
        "traj": "point",
        "c1": 0.0005,
        "q0": [0.0, 0.0, 0.0, 0.0, 0.0, 2.0939, 0.0],
        "duration": 1.0,
    },
    "circle-two-iterations": {"traj": "circle", "iterations": 2, "duration": 1.0},
    "circle-lambda0-unconstrained": {
        "traj": "circle",
        "lambda": 0.0,
        "dmin_constraint": False,
        "duration": 1.0,
    },
}
FIELDS = ("q", "accepted", "objective", "min_distance", "link_distances", "x_ee", "error")


def _run(overrides: dict, optimised: bool) -> MemorySink:
    sink = MemorySink()
    simulate(short_experiment(**overrides), sink, optimised=optimised)
    return sink


@pytest.mark.parametrize("case", list(CASES))
def test_optimised_and_plain_paths_are_bit_identical(case):
    """Same seed: every step's q, accepted flag, objective and logged distances are equal bits."""
    fast, plain = _run(CASES[case], True), _run(CASES[case], False)
    assert len(fast.rows) == len(plain.rows) > 900
    for name in FIELDS:
        assert np.array_equal(fast.column(name), plain.column(name)), name
    if case == "rectangle-dmin-active":  # the constraint really decided steps
        assert 0.2 < plain.column("min_distance").min() < 0.2001
        assert plain.column("accepted").mean() < 0.9


def test_logged_link_distances_are_exact_to_the_certificate():
    """Logged per-link distances equal an independent tight GJK within EXACT_TOL (1 µm)."""
    exp = short_experiment(traj="circle", duration=0.3)
    sink = MemorySink()
    simulate(exp, sink)
    world, robot = exp.world, exp.robot
    core = exp.world.obstacle_hulls[0]
    for k in range(0, len(sink.rows), 15):
        row = sink.rows[k]
        T = robot.fk(row["q"])[0][robot.collision_frames]
        for i, d in enumerate(row["link_distances"]):
            pts = world.link_hulls[i] @ T[i, :3, :3].T + T[i, :3, 3]
            ref = gjk_distance(pts, core, tol=1e-10)[0]
            assert abs(d - ref) <= EXACT_TOL + 1e-10, (k, i, d, ref)
        assert row["min_distance"] == row["link_distances"].min()


def _random_link_poses(exp, n, seed=0, spread=0.4):
    rng = np.random.default_rng(seed)
    r = exp.robot
    Q = np.clip(r.home + rng.normal(0, spread, (n, len(r.home))), r.lower, r.upper)
    return Q, r.fk_batch(Q)[0][:, r.collision_frames]


def test_pair_distances_do_not_depend_on_the_batch():
    """A link's exact distance is the same bits alone, in any batch, and in link_distances."""
    exp = short_experiment()
    w = exp.world
    _, T = _random_link_poses(exp, 12)
    R, t = T[..., :3, :3].reshape(-1, 3, 3), T[..., :3, 3].reshape(-1, 3)
    links = np.tile(np.arange(w.n_links), len(T))
    together = w.pair_distances(R, t, links)
    alone = np.array(
        [
            w.pair_distances(R[i : i + 1], t[i : i + 1], links[i : i + 1])[0]
            for i in range(len(links))
        ]
    )
    assert np.array_equal(together, alone)
    per_config = np.concatenate([w.link_distances(Ti) for Ti in T])
    assert np.array_equal(together, per_config)
    mins = [w.min_distance(Ti)[0] for Ti in T]
    assert np.array_equal(mins, together.reshape(len(T), -1).min(axis=1))


def test_fk_batch_rows_equal_fk_bit_for_bit():
    """Batched FK (any N) gives each configuration exactly the poses of a single fk call."""
    exp = short_experiment()
    r = exp.robot
    Q, _ = _random_link_poses(exp, 40, seed=1)
    for n in (1, 2, 4, 7):
        P, X = r.fk_batch(Q[:n])
        for i in range(n):
            Pi, Xi = r.fk(Q[i])
            assert np.array_equal(P[i], Pi) and np.array_equal(X[i], Xi)


def test_distance_intervals_contain_the_exact_distances_nearby():
    """Intervals from a base state's exact distances hold the exact distances of nearby poses."""
    exp = short_experiment()
    r, w = exp.robot, exp.world
    rng = np.random.default_rng(2)
    Q, T = _random_link_poses(exp, 10, seed=3, spread=0.3)
    for q, Tb in zip(Q, T, strict=True):
        d_base = w.link_distances(Tb)
        Qn = np.clip(q + rng.normal(0, 2e-3, (6, len(q))), r.lower, r.upper)
        Tn = r.fk_batch(Qn)[0][:, r.collision_frames]
        lo, hi = distance_intervals(d_base, Tb, Tn, w.link_radius)
        exact = np.array([w.link_distances(Ti) for Ti in Tn])
        assert np.all(lo <= exact) and np.all(exact <= hi)
        assert np.all(hi - lo < 0.05)  # and they are tight enough to prune


@pytest.mark.parametrize("name", ["circle", "rectangle", "figure8", "zigzag"])
def test_reference_sampled_in_chunks_equals_sampling_at_once(name):
    """The loop samples the reference in chunks; every point equals whole-path sampling."""
    traj = load_trajectory(name)
    t = np.arange(3 * REFERENCE_CHUNK + 17) * (traj.duration / (3 * REFERENCE_CHUNK))
    whole, vel = traj.sample(t), traj.velocity(t)
    for c in range(0, len(t), REFERENCE_CHUNK):
        part = t[c : c + REFERENCE_CHUNK]
        assert np.array_equal(traj.sample(part), whole[c : c + REFERENCE_CHUNK])
        assert np.array_equal(traj.velocity(part), vel[c : c + REFERENCE_CHUNK])


def test_witness_bounds_contain_the_exact_distances_nearby():
    """Bounds from a base state's witnesses hold the exact distances of nearby poses, tightly."""
    exp = short_experiment()
    r, w = exp.robot, exp.world
    rng = np.random.default_rng(4)
    Q, T = _random_link_poses(exp, 10, seed=5, spread=0.3)
    links = np.arange(w.n_links)
    for q, Tb in zip(Q, T, strict=True):
        base = w.pair_witnesses(Tb[:, :3, :3], Tb[:, :3, 3], links)
        Qn = np.clip(q + rng.normal(0, 1e-3, (6, len(q))), r.lower, r.upper)
        Tn = r.fk_batch(Qn)[0][:, r.collision_frames]
        bounds = witness_bounds(w, Tb, base, Tn)
        assert bounds is not None
        lo, hi = computed_bounds(*bounds)
        exact = np.array([w.link_distances(Ti) for Ti in Tn])
        assert np.all(lo <= exact) and np.all(exact <= hi)
        ok = base.d > 0
        assert np.median((hi - lo)[:, ok]) < 1e-3  # far tighter than the displacement bound


class _FrameSink:
    """Asks for a frame every step and keeps the poses and closest points."""

    def __init__(self) -> None:
        self.rows: list[tuple[np.ndarray, ...]] = []

    def frame_due(self, t: float) -> bool:
        return True

    def write_step(self, **fields) -> None:
        p_link, p_obs = fields["closest"]
        self.rows.append((p_link.copy(), p_obs.copy(), fields["poses"].copy()))


def test_frames_are_identical_on_both_paths():
    """The poses and closest-point segment of every frame are the same bits on both paths."""
    out = []
    for optimised in (True, False):
        sink = _FrameSink()
        simulate(short_experiment(duration=0.3), sink, optimised=optimised)
        out.append(sink.rows)
    assert len(out[0]) == len(out[1]) > 250
    for a, b in zip(*out, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
