"""The beyond-the-paper report: verdicts on synthetic tables, the pack's configs,
self distances recomputed from a log, and REPORT.md from short real runs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import polars as pl
import pytest

from baornn_cli.analysis.beyond import beyond_report
from baornn_cli.analysis.beyond_arms import ARM_COLUMNS, _recoveries
from baornn_cli.analysis.beyond_claims import BLOCKED_ERROR_MIN_M, DEFAULT_RUN, RUNS, check_claims
from baornn_cli.analysis.beyond_data import check_cost, self_distance_series
from baornn_cli.analysis.paper import NOT_REPRODUCED, NOT_TESTED, REPRODUCED

PACK = Path(__file__).resolve().parent.parent / "experiments" / "beyond"


def _row(run: str, **kw: Any) -> dict[str, Any]:
    row: dict[str, Any] = {
        "run": run,
        "status": "complete",
        "steps": 30001,
        "Lambda": 0.005,
        "d_min": 0.02,
        "dmin_constraint": True,
        "t_converge_s": 4.0,
        "settled_error_rms_m": 4e-4,
        "settled_error_p99_m": 2.9e-3,
        "min_distance_m": 0.05,
        "steps_below_dmin": 0,
        "error_max_late_m": 2.5e-3,
        "time_blocked_s": 0.0,
        "self_collision": False,
        "dself_min": 0.005,
        "self_min_distance_m": 0.016,
        "self_min_logged_m": None,
        "self_pair": "link_5|link_7",
        "t_self_min_s": 0.0,
        "error_at_self_min_m": 1e-3,
        "self_at_fold_m": None,
        "error_at_fold_m": None,
        "compute_us_mean": 150.0,
        "compute_us_mean_unpreempted": 30.0,
        "compute_us_median": 28.0,
        **dict.fromkeys(ARM_COLUMNS),
    }
    row.update(kw)
    return row


def _table(**overrides: dict[str, Any]) -> pl.DataFrame:
    off = {"Lambda": 0.0, "dmin_constraint": False, "steps_below_dmin": 9000}
    rows = {
        "default-circle": _row("default-circle", compute_us_mean_unpreempted=27.0),
        "ball-baornn": _row("ball-baornn", t_converge_s=21.0, compute_us_mean_unpreempted=36.0),
        "ball-lambda0": _row("ball-lambda0", **off, min_distance_m=-0.1),
        "arch-hull": _row(
            "arch-hull",
            t_converge_s=None,
            settled_error_rms_m=None,
            settled_error_p99_m=None,
            error_max_late_m=0.276,
            time_blocked_s=18.0,
            min_distance_m=0.044,
        ),
        "arch-decomposed": _row("arch-decomposed", compute_us_mean_unpreempted=40.0),
        "two-obstacles": _row("two-obstacles", min_distance_m=0.037),
        "two-obstacles-lambda0": _row("two-obstacles-lambda0", **off, min_distance_m=-0.027),
        "fold-free": _row(
            "fold-free",
            self_min_distance_m=-0.035,
            self_pair="link_0|link_7",
            t_self_min_s=19.5,
            self_at_fold_m=-0.035,
            error_at_fold_m=1e-5,
        ),
        "fold-self-collision": _row(
            "fold-self-collision",
            self_collision=True,
            self_min_distance_m=0.005,
            self_min_logged_m=0.005,
            self_at_fold_m=0.005,
            error_at_fold_m=0.033,
            compute_us_mean_unpreempted=45.0,
        ),
        "two-iiwa": _row(
            "two-iiwa",
            arm_min_m=0.031,
            min_distance_m=0.046,
            conflict_s=6.2,
            outside_tracked_fraction=0.97,
            inside_error_max_m=0.085,
            recovery_s=2.7,
            tasks=2,
        ),
        "two-iiwa-lambda0": _row("two-iiwa-lambda0", **off, arm_min_m=-0.06, tasks=2),
        "dual-arm": _row(
            "dual-arm", tasks=2, tasks_converge_s=6.5, tasks_late_rms_m=4e-4, waist_range_rad=0.2
        ),
    }
    for run, kw in overrides.items():
        rows[run] = {**rows[run], **kw}
    return pl.DataFrame(list(rows.values()))


def _obstacles(**overrides: float) -> pl.DataFrame:
    d = {
        ("default-circle", "rock"): 0.051,
        ("ball-baornn", "ball"): 0.062,
        ("ball-lambda0", "ball"): -0.105,
        ("arch-hull", "arch"): 0.044,
        ("arch-decomposed", "arch"): 0.064,
        ("two-obstacles", "sphere"): 0.037,
        ("two-obstacles", "box"): 0.0372,
        ("two-obstacles-lambda0", "sphere"): -0.0036,
        ("two-obstacles-lambda0", "box"): -0.027,
    }
    for key, v in overrides.items():
        run, _, obstacle = key.partition(":")
        d[(run, obstacle)] = v
    rows = [
        {"run": r, "obstacle": o, "min_distance_m": v, "t_s": 12.0, "link": "link_4"}
        for (r, o), v in d.items()
    ]
    return pl.DataFrame(rows)


def test_all_claims_reproduced_on_a_beyond_like_table() -> None:
    """The ball kept at d_min and hit with Lambda = 0, the hull blocking and the parts
    tracking, both obstacles kept and both hit with Lambda = 0, the fold intersecting without
    and staying apart with self-collision: four 'reproduced', with the numbers as evidence;
    the hull run says how it is blocked (the penalty, or the d_min constraint when its
    closest approach is near d_min; not the start check)."""
    claims = check_claims(_table(), _obstacles())
    assert [c.verdict for c in claims] == [REPRODUCED] * 6
    assert any("62.00 mm" in e and "≥ d_min" in e for e in claims[0].evidence)
    assert any("-105.00 mm" in e and "hit" in e for e in claims[0].evidence)
    assert any("obstacle penalty Lambda/d^beta holds the arm" in e for e in claims[1].evidence)
    at_dmin = check_claims(_table(**{"arch-hull": {"min_distance_m": 0.021}}), _obstacles())[1]
    assert at_dmin.verdict == REPRODUCED
    assert "the d_min constraint holds the arm out" in at_dmin.evidence[0]
    assert any("sphere 37.00 mm" in e and "box 37.20 mm" in e for e in claims[2].evidence)
    assert any("-35.00 mm (link_0|link_7" in e for e in claims[3].evidence)
    assert any("links 5.00 mm apart, tracking error 33.00 mm" in e for e in claims[3].evidence)
    assert any("-60.00 mm (the arms collide)" in e for e in claims[4].evidence)
    assert any(
        "97.0 %" in e and "85.00 mm" in e and "within 2.70 s" in e for e in claims[4].evidence
    )
    assert "0.200 rad" in claims[5].evidence[0]


@pytest.mark.parametrize(
    ("table", "obstacles", "index"),
    [
        ({}, {"ball-baornn:ball": 0.019}, 0),  # BAORNN closer than d_min to the ball
        ({}, {"ball-lambda0:ball": 0.03}, 0),  # Lambda = 0 never near the ball
        ({"ball-baornn": {"status": "failed"}}, {}, 0),
        ({"arch-hull": {"error_max_late_m": BLOCKED_ERROR_MIN_M / 2}}, {}, 1),  # not blocked
        ({"arch-hull": {"steps_below_dmin": 3}}, {}, 1),  # "blocked" by going through
        ({"arch-decomposed": {"t_converge_s": None}}, {}, 1),
        ({"arch-decomposed": {"settled_error_rms_m": 0.002}}, {}, 1),
        ({"arch-decomposed": {"steps_below_dmin": 1}}, {}, 1),
        ({}, {"two-obstacles:box": 0.015}, 2),  # one of the two too close
        ({"two-obstacles": {"t_converge_s": 12.0}}, {}, 2),  # not tracked
        ({}, {"two-obstacles-lambda0:box": 0.05}, 2),  # the box is not in the way
        ({"fold-free": {"self_min_distance_m": 0.001}}, {}, 3),  # no intersection
        ({"fold-self-collision": {"self_min_distance_m": 0.004}}, {}, 3),  # below dself_min
        ({"fold-self-collision": {"self_collision": False}}, {}, 3),  # the flag is not on
        ({"fold-free": {"self_min_distance_m": None}}, {}, 3),  # not measured
        ({"two-iiwa-lambda0": {"arm_min_m": 0.01}}, {}, 4),  # the free arms never touch
        ({"two-iiwa": {"arm_min_m": 0.015}}, {}, 4),  # the arms closer than d_min
        ({"two-iiwa": {"min_distance_m": 0.015}}, {}, 4),  # the rock closer than d_min
        ({"two-iiwa": {"outside_tracked_fraction": 0.5}}, {}, 4),  # not tracked between
        ({"two-iiwa": {"recovery_s": 12.0}}, {}, 4),  # slower back than from home
        ({"two-iiwa": {"recovery_s": None}}, {}, 4),  # a hand never back in the band
        ({"dual-arm": {"tasks_converge_s": None}}, {}, 5),  # a hand never settles
        ({"dual-arm": {"tasks_late_rms_m": 0.002}}, {}, 5),
        ({"dual-arm": {"waist_range_rad": 0.0}}, {}, 5),  # the waist does not serve them
        ({"dual-arm": {"tasks": 1}}, {}, 5),
    ],
)
def test_each_claim_fails_on_its_counterexample(
    table: dict[str, dict[str, Any]], obstacles: dict[str, float], index: int
) -> None:
    """Each claim turns 'NOT reproduced' on the one number that contradicts it."""
    verdicts = [c.verdict for c in check_claims(_table(**table), _obstacles(**obstacles))]
    expected = [REPRODUCED] * 6
    expected[index] = NOT_REPRODUCED
    assert verdicts == expected


def test_hull_refused_at_the_start_counts_as_blocked() -> None:
    """A hull run that never got past its start check (failed, no steps) is 'blocked' and
    says so."""
    t = _table(**{"arch-hull": {"status": "failed", "steps": 0, "error_max_late_m": None}})
    claim = check_claims(t, _obstacles())[1]
    assert claim.verdict == REPRODUCED
    assert "start check" in claim.evidence[0]


def test_claims_without_their_runs_are_not_tested() -> None:
    """A claim lacking either of its runs says 'not tested' (the two-obstacles contrast run
    is optional); an empty table tests nothing."""
    for drop, index in (
        ("ball-lambda0", 0),
        ("arch-decomposed", 1),
        ("two-obstacles", 2),
        ("fold-self-collision", 3),
        ("two-iiwa-lambda0", 4),
        ("dual-arm", 5),
    ):
        t = _table().filter(pl.col("run") != drop)
        assert check_claims(t, _obstacles())[index].verdict == NOT_TESTED, drop
    t = _table().filter(pl.col("run") != "two-obstacles-lambda0")
    assert check_claims(t, _obstacles())[2].verdict == REPRODUCED
    assert {c.verdict for c in check_claims(_table().clear(), _obstacles().clear())} == {NOT_TESTED}


def test_cost_ratios_against_the_default_run() -> None:
    """Ratios of the unpreempted means to the default run; 1.5× for obstacle worlds, 2× with
    self-collision and for the two-arm worlds; no default run: not tested."""
    claim, cost = check_cost(_table())
    assert claim.verdict == REPRODUCED
    row = cost.filter(pl.col("run") == "fold-self-collision").row(0, named=True)
    assert row["ratio"] == pytest.approx(45.0 / 27.0) and row["limit"] == 2.0
    assert DEFAULT_RUN not in cost["run"].to_list()
    slow = _table(**{"arch-decomposed": {"compute_us_mean_unpreempted": 41.0}})
    claim, cost = check_cost(slow)  # 41 / 27 = 1.52 > 1.5
    assert claim.verdict == NOT_REPRODUCED
    assert any("arch-decomposed" in e and "1.52×" in e for e in claim.evidence)
    self_ok = _table(**{"fold-self-collision": {"compute_us_mean_unpreempted": 53.0}})
    assert check_cost(self_ok)[0].verdict == REPRODUCED  # 1.96× ≤ 2×
    no_ref = _table().filter(pl.col("run") != DEFAULT_RUN)
    assert check_cost(no_ref)[0].verdict == NOT_TESTED
    arms = _table(**{"two-iiwa": {"compute_us_mean_unpreempted": 53.0}})
    claim, cost = check_cost(arms)  # two arms: 53 / 27 = 1.96 ≤ 2
    assert claim.verdict == REPRODUCED
    assert cost.filter(pl.col("run") == "two-iiwa")["limit"].item() == 2.0


def test_every_pack_config_loads_and_prepares() -> None:
    """experiments/beyond/ holds exactly the runs the report knows; each config loads, and its
    robot, scene (with its motion or convex parts), path and start pose pass ``prepare``."""
    from baornn_cli.inputs.config import load_run_config
    from baornn_cli.sim.loop import prepare

    configs = sorted(PACK.glob("*.yaml"))
    assert sorted(p.stem for p in configs) == sorted(RUNS)
    for path in configs:
        cfg = load_run_config(path, {})
        exp = prepare(cfg)
        assert exp is not None, path
        if path.stem.startswith("fold-"):
            assert cfg.self_collision == (path.stem == "fold-self-collision")
        if path.stem.endswith("lambda0"):
            assert cfg.params.Lambda == 0.0 and not cfg.params.dmin_constraint


def _short_run(tmp_path: Path, name: str, **config: Any) -> Path:
    from baornn_cli.inputs.config import RunConfig
    from baornn_cli.sim.loop import prepare
    from baornn_cli.sim.runner import record_run

    out = tmp_path / f"{name}.mcap"
    record_run(prepare(RunConfig.from_dict(config)), out, command_line=["test"])
    return out


def test_self_distances_recomputed_from_the_log_equal_the_engines(tmp_path: Path) -> None:
    """The self distances recomputed from a logged q (coal, the run's engine) equal the fcl
    engine's self pairs on the same q, and the logged self_distance of a self-collision run."""
    from baornn_cli.geometry.engines import make_engine
    from baornn_cli.inputs.scene import Scene
    from baornn_cli.robot.loader import load_robot
    from baornn_cli.runlog.reader import read_run

    mcap = _short_run(
        tmp_path, "fold", traj="circle", duration=0.05, self_collision=True, dself_min=0.005
    )
    log = read_run(mcap)
    s = self_distance_series(log, stride=7)
    assert len(s.pairs) > 0 and s.t[-1] == log.steps["t"][-1]
    fcl = make_engine("fcl", load_robot(), Scene(()), self_collision=True)
    q = np.asarray(log.steps["q"].to_list())
    steps = np.searchsorted(log.steps["t"].to_numpy(), s.t)
    expect = np.array([fcl.self_distances(q[i]).min() for i in steps])
    np.testing.assert_allclose(s.d, expect, atol=1e-6)
    logged = log.steps["self_distance"].to_numpy()[steps]
    np.testing.assert_allclose(s.d, logged, atol=1e-6)


def test_beyond_report_writes_claims_cost_and_tables(tmp_path: Path) -> None:
    """beyond_report on two short real runs writes REPORT.md with the claims, the cost
    table against the default run, the obstacle and self tables, the report tables, and the
    fold figure; claims without their runs are not tested."""
    mcaps = [
        _short_run(tmp_path, "default-circle", traj="circle", duration=0.05),
        _short_run(tmp_path, "fold-free", traj="circle", duration=0.05),
    ]
    claims = beyond_report(mcaps, tmp_path / "beyond" / "REPORT.md")
    text = (tmp_path / "beyond" / "REPORT.md").read_text()
    for heading in ("## Claims", "## Cost of a control step", "## Distance to each obstacle",
                    "## Self distance", "### Tracking error"):  # fmt: skip
        assert heading in text, heading
    assert "| default-circle |" in text and "reference" in text
    assert [c.verdict for c in claims[:4]] == [NOT_TESTED] * 4
    assert (tmp_path / "beyond" / "beyond-fold.png").stat().st_size > 0


def _limits_table(**overrides: dict[str, Any]) -> pl.DataFrame:
    """Claim 5's three runs: limits on (default), off, and with an acceleration limit."""
    base = {"status": "complete", "t_converge_s": 3.5, "settled_error_rms_m": 2.2e-4,
            "min_distance_m": 0.054, "steps_below_dmin": 0, "qdot_max_ratio": 1.0,
            "qdot_ratio_joint": "joint_4", "time_over_velocity_limit_s": 0.0,
            "qddot_max_rad_s2": 4712.0, "qddot_10ms_max_rad_s2": 221.0}  # fmt: skip
    rows = {
        "default-circle": {"run": "default-circle", **base},
        "limits-off": {
            **base,
            "run": "limits-off",
            "qdot_max_ratio": 2.8,
            "time_over_velocity_limit_s": 1.38,
        },
        "limits-accel": {
            **base,
            "run": "limits-accel",
            "qdot_max_ratio": 0.84,
            "qddot_max_rad_s2": 50.0,
            "qddot_10ms_max_rad_s2": 42.0,
        },
    }
    for run, kw in overrides.items():
        rows[run] = {**rows[run], **kw}
    return pl.DataFrame(list(rows.values()))


def test_limits_claim_reproduced_with_its_numbers() -> None:
    """Claim 5: limits on and with the acceleration limit executable, tracked and clear;
    limits off above them: reproduced, each run's peak ratio and tracking in the evidence."""
    from baornn_cli.analysis.beyond_limits import limits_claim

    claim = limits_claim(_limits_table(), 50.0)
    assert claim.verdict == REPRODUCED
    assert "1.00× its limit (joint_4)" in claim.evidence[0]
    assert "converged at t = 3.50 s, RMS after 0.22 mm" in claim.evidence[0]
    assert "2.80× its limit" in claim.evidence[1] and "1.380 s above" in claim.evidence[1]
    assert (
        "A = 50 rad/s²" in claim.evidence[2] and "peak acceleration 50 rad/s²" in claim.evidence[2]
    )


@pytest.mark.parametrize(
    ("overrides", "accel"),
    [
        ({"default-circle": {"qdot_max_ratio": 1.01}}, 50.0),  # limits on, yet above them
        ({"default-circle": {"t_converge_s": None}}, 50.0),  # not tracked
        ({"default-circle": {"steps_below_dmin": 3}}, 50.0),  # closer than d_min
        ({"limits-off": {"qdot_max_ratio": 0.9}}, 50.0),  # the limits never bind: vacuous
        ({"limits-accel": {"qddot_max_rad_s2": 50.1}}, 50.0),  # the acceleration bound broken
        ({"limits-accel": {"settled_error_rms_m": 2e-3}}, 50.0),  # accel run not tracked
        ({}, None),  # the accel run's limit unknown
        ({"limits-accel": {"status": "interrupted"}}, 50.0),
    ],
)
def test_limits_claim_not_reproduced_when_a_check_fails(overrides: dict, accel: Any) -> None:
    """Each check of claim 5 can fail it on its own."""
    from baornn_cli.analysis.beyond_limits import limits_claim

    assert limits_claim(_limits_table(**overrides), accel).verdict == NOT_REPRODUCED


def test_limits_claim_not_tested_without_its_runs() -> None:
    """Without the run with limits or the one without, claim 5 is not tested."""
    from baornn_cli.analysis.beyond_limits import limits_claim

    table = _limits_table().filter(pl.col("run") != "limits-off")
    assert limits_claim(table, 50.0).verdict == NOT_TESTED


def test_hold_off_is_where_the_penalty_pulls_as_hard_as_tracking() -> None:
    """The conflict distance of the two-iiwa claim: where the penalty's slope
    beta Lambda / d^(beta+1) is 1 (checked by a finite difference of Lambda / d^beta), or
    d_min when that is larger, or d_min without a penalty."""
    from baornn_cli.analysis.beyond_arms import hold_off

    for lam, beta in ((0.005, 1.0), (0.002, 2.0)):
        d = hold_off(lam, beta, 0.001)
        h = 1e-7
        slope = (lam / (d - h) ** beta - lam / (d + h) ** beta) / (2 * h)
        assert slope == pytest.approx(1.0, rel=1e-6)
    assert hold_off(0.005, 1.0, 0.1) == 0.1
    assert hold_off(0.0, 1.0, 0.02) == 0.02


def test_recoveries_follow_each_conflict_window() -> None:
    """After each conflict window a task out of the band is 'recovering' until it is first
    back in it; the longest recovery is measured; a task never back gives None."""
    t = np.arange(12) * 0.5
    conflict = np.array([0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0], dtype=bool)
    out = np.array([[0, 0], [0, 0], [1, 0], [1, 0], [1, 0], [1, 0], [0, 0], [0, 0],
                    [0, 0], [0, 1], [0, 1], [0, 0]], dtype=bool)  # fmt: skip
    recovering, longest = _recoveries(t, conflict, out)
    assert np.flatnonzero(recovering[:, 0]).tolist() == [4, 5]  # back at step 6
    assert np.flatnonzero(recovering[:, 1]).tolist() == [9, 10]  # back at step 11
    assert longest == pytest.approx(1.0)
    out[11, 1] = True  # task 1 never back after the second window
    assert _recoveries(t, conflict, out)[1] is None
