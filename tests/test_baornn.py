"""BAORNN controller: the algorithm of eqs. 14–23 on analytic objectives and on the real arm."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import MemorySink, StubState, short_experiment

from baornn_cli.control.baornn import Baornn, BaornnGains
from baornn_cli.errors import ConfigError
from baornn_cli.runlog.reader import read_run
from baornn_cli.runlog.runparams import run_config
from baornn_cli.sim.loop import simulate
from baornn_cli.sim.runner import record_run


class QuadraticObjective:
    """g(q) = ||q[:3] - x_ref|| with an infeasible half-space q[0] > limit (stands in for d_min)."""

    def __init__(self, m: int = 5, infeasible_above: float = math.inf) -> None:
        self.lower = -np.ones(m) * 2
        self.upper = np.ones(m) * 2
        self.infeasible_above = infeasible_above
        self.evaluated: list[np.ndarray] = []

    def state(self, q: np.ndarray) -> StubState:
        self.evaluated.append(q.copy())
        return StubState(q.copy(), q[:3].copy(), 0.0, bool(q[0] <= self.infeasible_above))

    def states(self, Q: np.ndarray) -> list[StubState]:
        return [self.state(q) for q in Q]

    @staticmethod
    def tracking(state: StubState, x_ref: np.ndarray) -> float:
        return float(np.linalg.norm(x_ref - state.x_ee))

    def value(self, state: StubState, x_ref: np.ndarray) -> float:
        return self.tracking(state, x_ref) + state.penalty


_GAINS = BaornnGains(c1=0.05, c2=2.0)


def _run(obj, steps, x_ref, gains=_GAINS, seed=0, q0=None):
    ctrl = Baornn(obj, gains, np.random.default_rng(seed))  # type: ignore[arg-type]
    q = np.zeros(len(obj.lower)) if q0 is None else q0
    out = []
    for _ in range(steps):
        res = ctrl.step(q, x_ref, np.zeros(3))
        q = res.q
        out.append(res)
    return q, out


def test_converges_on_a_quadratic_bowl():
    """On g = ||q[:3] - x*||, BAORNN drives g from 0.87 to below 1e-3 (the search works at all)."""
    x = np.array([0.5, -0.5, 0.5])
    q, _ = _run(QuadraticObjective(), 4000, x)
    assert np.linalg.norm(q[:3] - x) < 1e-3


def test_objective_monotone_and_antenna_law():
    """Fixed reference: g never increases (Theorem 1); lambda = c1 sqrt(g_k), delta = c2 lambda."""
    x = np.array([0.3, 0.2, -0.4])
    gains = BaornnGains(c1=0.05, c2=1.5)
    obj = QuadraticObjective()
    q = np.zeros(5)
    ctrl = Baornn(obj, gains, np.random.default_rng(3))  # type: ignore[arg-type]
    g_k = float(np.linalg.norm(q[:3] - x))
    for _ in range(500):
        res = ctrl.step(q, x, np.zeros(3))
        g_next = float(np.linalg.norm(res.q[:3] - x))  # recomputed, not res.objective
        assert g_next <= g_k
        assert res.antenna_length == pytest.approx(0.05 * math.sqrt(g_k))
        assert res.step_size == pytest.approx(1.5 * res.antenna_length)
        assert res.accepted == (res.q is not q)
        g_k, q = g_next, res.q


def test_steps_against_the_worse_antenna():
    """With one joint, the candidate moves away from the antenna with the larger g (eq. 18)."""
    obj = QuadraticObjective(m=3)
    x = np.array([1.0, 0.0, 0.0])
    q0 = np.zeros(3)
    ctrl = Baornn(obj, BaornnGains(c1=0.1, c2=2.0), np.random.default_rng(0))  # type: ignore[arg-type]
    res = ctrl.step(q0, x, np.zeros(3))
    b = obj.evaluated[1] - q0  # first antenna: q + lambda b
    lam = res.antenna_length
    worse_is_left = obj.value(obj.state(q0 + b), x) > obj.value(obj.state(q0 - b), x)
    expected = q0 - 2.0 * lam * (1 if worse_is_left else -1) * b / np.linalg.norm(b)
    assert res.accepted
    np.testing.assert_allclose(res.q, expected, atol=1e-15)


def test_infeasible_points_are_never_accepted():
    """Projection (eq. 16): a candidate in the infeasible set collapses to q_k, never accepted."""
    obj = QuadraticObjective(infeasible_above=0.1)
    q, outs = _run(obj, 3000, np.array([1.0, 0.0, 0.0]))
    assert q[0] <= 0.1
    assert all(o.q[0] <= 0.1 for o in outs)
    assert q[0] > 0.09  # it still went as far as allowed


def test_joint_limits_respected():
    """Every accepted configuration is inside the joint limits, even with the target outside."""
    obj = QuadraticObjective()
    q, outs = _run(obj, 3000, np.array([3.0, -3.0, 0.0]))
    assert all(np.all(o.q >= obj.lower) and np.all(o.q <= obj.upper) for o in outs)
    assert q[0] == pytest.approx(2.0, abs=0.02)


def test_gains_validated():
    """Non-positive gains are rejected with the field name."""
    with pytest.raises(ConfigError, match="c1"):
        BaornnGains(c1=0.0)
    with pytest.raises(ConfigError, match="iterations"):
        BaornnGains(iterations=0)


def test_same_seed_same_q_different_seed_differs():
    """Same seed and config give identical q sequences; another seed gives a different one."""
    runs = []
    for seed in (4, 4, 5):
        sink = MemorySink()
        simulate(short_experiment(seed=seed, duration=0.1), sink)
        runs.append(sink.column("q"))
    assert np.array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def test_theorem1_monotone_on_the_arm_with_fixed_reference(tmp_path: Path):
    """Theorem 1 on the iiwa14 (shipped `point` path, penalty and d_min on): g recomputed from
    the log's `error` and `link_distances` as error + Lambda / (min_i d_i)^beta never
    increases, and it does decrease (the arm moves). The controller's own `objective` field
    is not used: a controller that logged a monotone number while moving uphill fails here."""
    exp = short_experiment(traj="point", duration=0.5, **{"lambda": 0.005, "beta": 1.0})
    log = tmp_path / "point.mcap"
    record_run(exp, log, command_line=["test"])
    run = read_run(log)
    cfg = run_config(run.meta)
    Lambda, beta = float(cfg["lambda"]), float(cfg["beta"])
    error = run.steps["error"].to_numpy()
    d = np.array(run.steps["link_distances"].to_list()).min(axis=1)
    assert Lambda > 0 and (d > 0).all()
    g = error + Lambda / d**beta
    # The log's distances are queried apart from the controller's: they may differ from the
    # ones it compared in the last bits (coal's warm start, <= 1e-12 m), i.e. ~1e-11 in g.
    assert np.diff(g).max() <= 1e-9
    assert g[-1] < g[0] - 1e-3


def test_dmin_and_limits_hold_on_the_default_scene():
    """With d_min active (0.2 m, 2.5 mm below the start clearance) no step gets closer."""
    exp = short_experiment(traj="rectangle", **{"lambda": 0.002, "duration": 1.0, "dmin": 0.2})
    sink = MemorySink()
    simulate(exp, sink)
    d = sink.column("min_distance")
    assert d.min() > 0.2
    assert d.min() < 0.2005  # the constraint was active: the arm pressed against it
    q = sink.column("q")
    assert np.all(q >= exp.robot.lower) and np.all(q <= exp.robot.upper)
    np.testing.assert_allclose(sink.column("min_distance"), sink.column("link_distances").min(1))
