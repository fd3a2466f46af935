"""End-of-run summary statistics, streamed in constant memory, against numpy definitions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baornn_cli.analysis.metrics import episodes, settle_index
from baornn_cli.sim.runstats import RunStats


def test_streamed_summary_matches_the_report_definitions():
    """Settle time, steady RMS/max, min distance, collision episodes and step-time quantiles
    equal what the report computes from the whole arrays (quantiles to the 1 % bins)."""
    rng = np.random.default_rng(1)
    n = 5000
    t = np.arange(n) * 1e-3
    e = 0.05 * np.exp(-3 * t) + 1e-3 * rng.random(n)
    e[3000] = 0.004  # a late excursion restarts the settled part
    d = 0.05 + 0.02 * np.sin(t * 7)
    d[[100, 101, 102, 900, 4000]] = -0.001  # three episodes
    cu = rng.gamma(4.0, 20.0, n)
    acc = rng.random(n) < 0.3
    s = RunStats(settle_tol=0.003)
    for k in range(n):
        s.add(t[k], e[k], d[k], k % 7, bool(acc[k]), cu[k])
    k = settle_index(e, 0.003)
    assert k == 3001 and s.settle_time == pytest.approx(t[k])
    assert s.steady_rms == pytest.approx(math.sqrt(np.mean(e[k:] ** 2)))
    assert s.steady_max == pytest.approx(e[k:].max())
    assert s.min_distance == d.min() and s.min_distance_time == t[100]
    assert s.collision_steps == 5 and s.collision_episodes == episodes(d <= 0) == 3
    assert s.acceptance == pytest.approx(acc.mean())
    for p in (0.5, 0.99):
        assert s.compute_quantile(p) == pytest.approx(np.quantile(cu, p), rel=0.015)
    assert s.last_error == e[-1]


def test_never_settling_run():
    """A run that ends outside the band has no settle time and nan steady statistics."""
    s = RunStats(settle_tol=0.003)
    for k in range(10):
        s.add(k * 1e-3, 0.01, 0.1, 0, False, 10.0)
    assert not s.converged and math.isnan(s.steady_rms) and math.isnan(s.settle_time)


def test_self_min_distance():
    """The smallest self distance seen; +inf (self-collision off) leaves it +inf."""
    s = RunStats()
    for k in range(5):
        s.add(k * 1e-3, 0.01, 0.1, 0, True, 10.0)
    assert s.self_min_distance == math.inf
    for d in (0.3, 0.02, 0.05):
        s.add(0.01, 0.01, 0.1, 0, True, 10.0, d)
    assert s.self_min_distance == 0.02
