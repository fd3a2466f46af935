"""The tool-down claim of ``make beyond``: verdict logic on synthetic tables, and the hand's
orientation range on a synthetic log with a known turn."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import polars as pl
import pytest

from baornn_cli.analysis.beyond_orientation import hand_range_deg, oriented_claim
from baornn_cli.analysis.paper import NOT_REPRODUCED, NOT_TESTED, REPRODUCED


def _table(**overrides: dict[str, Any]) -> pl.DataFrame:
    base = {"status": "complete", "d_min": 0.02, "settled_error_p99_m": 2.5e-3,
            "steps_below_dmin": 0, "min_distance_m": 0.06}  # fmt: skip
    rows = {
        "down-circle": {**base, "t_converge_s": 11.0, "settled_error_rms_m": 4e-4,
                        "settled_orientation_error_rms_deg": 0.09, "hand_range_deg": 1.5},
        "down-circle-lambda0": {**base, "t_converge_s": None, "settled_error_rms_m": None,
                                "settled_orientation_error_rms_deg": None,
                                "hand_range_deg": 3.0, "min_distance_m": -0.014},
        "default-circle": {**base, "t_converge_s": 3.2, "settled_error_rms_m": 2e-4,
                           "settled_orientation_error_rms_deg": None, "hand_range_deg": 60.0},
    }  # fmt: skip
    for run, kw in overrides.items():
        rows[run] = {**rows[run], **kw}
    return pl.DataFrame([{"run": r, **v} for r, v in rows.items()])


def test_tool_down_claim_reproduced_with_its_numbers() -> None:
    """Converged by 15 s, 0.4 mm and 0.09 degrees RMS, clear of the rock; Lambda = 0 hits it;
    the position-only hand turns through 60 degrees against 1.5: reproduced."""
    claim = oriented_claim(_table())
    assert claim.verdict == REPRODUCED
    assert any("0.090°" in e for e in claim.evidence)
    assert any("-14.00 mm (collides)" in e for e in claim.evidence)
    assert any("60.0°" in e and "1.5°" in e for e in claim.evidence)


@pytest.mark.parametrize(
    "overrides",
    [
        {"down-circle": {"t_converge_s": 16.0}},  # converged too late
        {"down-circle": {"t_converge_s": None}},
        {"down-circle": {"settled_error_rms_m": 2e-3}},  # position not held
        {"down-circle": {"settled_orientation_error_rms_deg": 1.5}},  # orientation not held
        {"down-circle": {"steps_below_dmin": 4}},
        {"down-circle": {"status": "interrupted"}},
        {"down-circle-lambda0": {"min_distance_m": 0.03}},  # Lambda = 0 clear of the rock
        {"default-circle": {"hand_range_deg": 1.0}},  # position-only does not drift more
    ],
)
def test_tool_down_claim_fails_on_each_counterexample(overrides: dict[str, Any]) -> None:
    """Each number that contradicts the claim makes it 'NOT reproduced'."""
    assert oriented_claim(_table(**overrides)).verdict == NOT_REPRODUCED


@pytest.mark.parametrize("drop", ["down-circle", "down-circle-lambda0", "default-circle"])
def test_tool_down_claim_needs_its_three_runs(drop: str) -> None:
    """Without any one of its runs the claim is not tested."""
    table = _table().filter(pl.col("run") != drop)
    assert oriented_claim(table).verdict == NOT_TESTED


def test_hand_range_is_the_largest_turn_between_two_samples() -> None:
    """The last joint of the iiwa turns the hand about its own axis: turning it through
    0 .. 0.8 rad after the warm-up gives a range of 0.8 rad; earlier steps do not count."""
    t = np.arange(0, 20.0, 0.5)
    q = np.tile([0.3, 0.5, -0.2, -1.2, 0.3, 0.8, 0.0], (len(t), 1))
    q[:, 6] = np.where(t >= 15.0, np.linspace(0.0, 0.8, len(t)), -2.0)
    q[t >= 15.0, 6] = np.linspace(0.0, 0.8, int((t >= 15.0).sum()))
    log = SimpleNamespace(steps=pl.DataFrame({"t": t, "q": q.tolist()}), meta={"config": {}})
    assert hand_range_deg(log, after_s=15.0, stride=1) == pytest.approx(np.degrees(0.8))


def test_hand_range_is_none_for_runs_of_several_robots_or_tasks() -> None:
    """The beyond table measures one hand's orientation range: a two-arm log (15 joints of a
    composed robot) has no one frame to measure, and must not be read as the run's single
    robot (whose chain has fewer joints)."""
    q = np.zeros((3, 15))
    steps = pl.DataFrame({"t": [0.0, 15.0, 30.0], "q": q.tolist()})
    for key in ("robots", "tasks"):
        log = SimpleNamespace(steps=steps, meta={"config": {key: [{"name": "a"}]}})
        assert hand_range_deg(log) is None
