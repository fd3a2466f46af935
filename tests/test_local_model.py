"""Local models (the first tier of the optimised path): bounds hold against exact values."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import MemorySink, short_experiment

from baornn_cli.local_model import D_CAP, local_columns, remainder_forms
from baornn_cli.objective import Objective, State
from baornn_cli.robot import load_robot
from baornn_cli.simulate import simulate

DATA = Path(__file__).parent / "data"


def _configs(exp, n, seed, spread=0.4):
    r = exp.robot
    rng = np.random.default_rng(seed)
    return np.clip(r.home + rng.normal(0, spread, (n, len(r.home))), r.lower, r.upper)


def _unit(rng, m):
    b = rng.normal(size=m)
    return b / np.linalg.norm(b)


def test_joint_reach_bounds_the_distance_from_every_moving_joint():
    """|o_f - o_j| <= reach[f, j] in random configurations, and it is attained (straight arm)."""
    exp = short_experiment()
    ch = exp.robot.chain
    reach = ch.joint_reach()
    worst = np.zeros_like(reach)
    for q in _configs(exp, 200, seed=0, spread=1.5):
        P = ch.fk(q)
        _, o = ch.joint_axes(P)
        dist = np.linalg.norm(P[:, None, :3, 3] - o[None], axis=2)  # (F, m)
        assert np.all(dist[ch.ancestors] <= reach[ch.ancestors] + 1e-12)
        worst = np.maximum(worst, np.where(ch.ancestors, dist, 0.0))
    P = ch.fk(exp.robot.home)  # the iiwa's home is straight up: every bound is tight
    _, o = ch.joint_axes(P)
    dist = np.linalg.norm(P[:, None, :3, 3] - o[None], axis=2)
    assert np.allclose(dist[ch.ancestors], reach[ch.ancestors], atol=1e-12)


def test_joint_reach_refuses_prismatic_chains():
    """A prismatic offset is unbounded: no reach, and the objective has no local models."""
    robot = load_robot(DATA / "mixed.urdf", None, ())
    assert not robot.chain.revolute_only
    with pytest.raises(ValueError, match="revolute"):
        robot.chain.joint_reach()


def test_second_order_remainder_bounds_point_motion():
    """|p(q+Δ) - p(q) - J Δ| <= |Δ|^T W |Δ| for the end effector and hull vertices."""
    exp = short_experiment()
    r = exp.robot
    ch, frames = r.chain, r.collision_frames
    rng = np.random.default_rng(1)
    reach, moves = ch.joint_reach(), ch.ancestors
    W_ee = remainder_forms(reach[[r.ee_frame]], moves[[r.ee_frame]], np.zeros(1))[0]
    W_links = remainder_forms(reach[frames], moves[frames], exp.world.link_radius)
    ratios = []
    for q in _configs(exp, 40, seed=2):
        P0 = ch.fk(q)
        for size in (1e-3, 1e-2, 0.1):
            dq = size * _unit(rng, len(q))
            a = np.abs(dq)
            P1 = ch.fk(q + dq)
            x0, x1 = P0[r.ee_frame, :3, 3], P1[r.ee_frame, :3, 3]
            J = ch.point_jacobian(P0, r.ee_frame, x0)
            err, bound = np.linalg.norm(x1 - x0 - J @ dq), a @ W_ee @ a
            assert err <= bound
            ratios.append(err / bound)
            i = int(rng.integers(len(frames)))
            v = exp.world.link_hulls[i][int(rng.integers(len(exp.world.link_hulls[i])))]
            T0, T1 = P0[frames[i]], P1[frames[i]]
            p0, p1 = T0[:3, :3] @ v + T0[:3, 3], T1[:3, :3] @ v + T1[:3, 3]
            Jv = ch.point_jacobian(P0, frames[i], p0)
            assert np.linalg.norm(p1 - p0 - Jv @ dq) <= a @ W_links[i] @ a
    assert max(ratios) > 0.05  # a real bound, not a vacuous one


def _exact(exp, q, x_ref):
    P, x = exp.robot.fk(q)
    d = exp.world.link_distances(P[exp.robot.collision_frames]).min()
    s = State(q, P, x, 0.0, -1, 0.0, True)
    return Objective.tracking(s, x_ref), d


@pytest.mark.parametrize("size", [1e-4, 6e-4, 1.1e-3])
def test_local_columns_enclose_the_computed_tracking_and_distance(size):
    """Every interval holds the exact (computed) value at the bounded configuration, tightly."""
    exp = short_experiment()
    obj = exp.objective(True)
    r = exp.robot
    rng = np.random.default_rng(3)
    widths = []
    for q in _configs(exp, 30, seed=4):
        base = obj.exact_state(q)
        if not (base.link_distances > 0).all():
            continue
        model = obj.local_model(base)
        assert model is not None and model.n_contenders >= 1
        B = np.array([_unit(rng, len(q)) for _ in range(2)])  # two groups (directions)
        steps = np.array([size, -size, -2 * size, 2 * size])
        assert 2 * size * np.abs(B).sum(axis=1).max() <= D_CAP
        Q = np.clip(
            q + (steps[None, :, None] * B[:, None, :]).reshape(-1, len(q)), r.lower, r.upper
        )
        cols = local_columns(model, Q, np.abs(B), np.abs(np.tile(steps, 2)))
        x_ref = base.x_ee + rng.normal(0, 2e-3, 3)
        for n in range(len(Q)):
            e_lo, e_hi, d_lo, d_hi = cols.bounds(n, x_ref.tolist())
            e, d = _exact(exp, Q[n], x_ref)
            assert e_lo <= e <= e_hi, (n, e_lo, e, e_hi)
            assert d_lo <= d <= d_hi, (n, d_lo, d, d_hi)
            widths.append((e_hi - e_lo, d_hi - d_lo))
    w = np.array(widths)
    # Tight enough to decide BAORNN's comparisons (objective differences ~1e-4).
    assert np.median(w[:, 0]) < 2e3 * size**2 + 1e-8
    assert np.median(w[:, 1]) < 3e-5


def test_near_states_equal_the_plain_states():
    """Exact states from the contender links alone are the plain path's states, bit for bit."""
    exp = short_experiment()
    fast, plain = exp.objective(True), exp.objective(False)
    rng = np.random.default_rng(5)
    r = exp.robot
    for q in _configs(exp, 10, seed=6):
        base = fast.exact_state(q)
        Q = np.clip(q + rng.normal(0, 3e-4, (3, len(q))), r.lower, r.upper)
        for s, ref in zip(fast.near_states(base, Q), plain.states(Q), strict=True):
            assert s.min_distance == ref.min_distance and s.penalty == ref.penalty
            assert s.feasible == ref.feasible and np.array_equal(s.x_ee, ref.x_ee)


def test_no_local_model_for_prismatic_joints_or_without_a_plain_obstacle(tmp_path):
    """Out of scope the objective has no model (the controller then uses exact FK)."""
    exp = short_experiment()
    base = exp.objective(True).exact_state(exp.q0)
    assert exp.objective(True).local_model(base) is not None
    assert exp.objective(False).local_model(base) is None
    scene = tmp_path / "two.yaml"
    scene.write_text(
        "obstacles:\n"
        "  - {name: a, box: {size: [0.1, 0.1, 0.1]}, position: [0.5, 0.5, 0.5]}\n"
        "  - {name: b, sphere: {radius: 0.05}, position: [-0.5, 0.5, 0.5]}\n"
    )
    exp2 = short_experiment(scene=str(scene))
    obj2 = exp2.objective(True)
    assert obj2.local_model(obj2.exact_state(exp2.q0)) is None
    robot = load_robot(DATA / "mixed.urdf", None, ())
    assert not robot.chain.revolute_only


def test_optimised_run_decides_most_steps_without_fk():
    """While tracking, the local models decide nearly every step: FK only for new states."""
    exp = short_experiment(traj="circle", duration=6.0)
    chain = type(exp.robot.chain)
    sink = MemorySink()
    late = 3000  # after convergence (where antennae are long and exact FK bounds them)
    calls = {"fk": 0, "fk_batch": 0}
    saved = {k: chain.__dict__[k] for k in calls}

    def counting(name):
        def f(self, *a, **kw):
            calls[name] += len(sink.rows) >= late
            return saved[name](self, *a, **kw)

        return f

    try:
        for k in calls:
            setattr(chain, k, counting(k))  # every exact state or batch of states needs one
        simulate(exp, sink)
    finally:
        for k, f in saved.items():
            setattr(chain, k, f)
    steps = len(sink.rows) - late
    accepted = int(sink.column("accepted")[late:].sum())
    assert 0.1 * steps < accepted < 0.5 * steps
    assert calls["fk"] <= 1.05 * accepted  # the accepted states (and few others)
    assert calls["fk_batch"] < 0.2 * steps  # exact antennae, bursts of accepted steps
