"""The paper reproduction report: claim verdicts on synthetic tables, and REPORT.md from logs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from baornn_cli.analysis.paper import (
    NOT_REPRODUCED,
    NOT_TESTED,
    REPRODUCED,
    check_claims,
    paper_report,
)


def _row(run: str, traj: str, lam: float, dmin: float, constraint: bool, **kw: Any) -> dict:
    row = {
        "run": run,
        "trajectory": traj,
        "Lambda": lam,
        "d_min": dmin,
        "dmin_constraint": constraint,
        "collision_steps": 0,
        "collision_episodes": 0,
        "min_distance_m": 0.03,
        "t_converge_s": 4.0,
        "settled_error_rms_m": 3e-4,
        "settled_error_p99_m": 2e-3,
        "steps_below_dmin": 0,
        "joint_limit_margin": 0.1,
        "joint_limit_joint": "joint_2",
        "objective_increases": 120,
        "steps": 50001,
        "error_final_m": 2e-4,
    }
    row.update(kw)
    return row


def _paper_like(**overrides: dict) -> pl.DataFrame:
    rows = {
        "fig3-rectangle": _row(
            "fig3-rectangle",
            "rectangle",
            0.0,
            0.02,
            False,
            collision_steps=900,
            collision_episodes=2,
            min_distance_m=-0.01,
        ),
        "fig3-circle": _row(
            "fig3-circle",
            "circle",
            0.0,
            0.02,
            False,
            collision_steps=50,
            collision_episodes=1,
            min_distance_m=-0.002,
        ),
        "fig4-rect-a": _row("fig4-rect-a", "rectangle", 0.002, 0.02, True, min_distance_m=0.04),
        "fig4-rect-f": _row("fig4-rect-f", "rectangle", 0.0002, 0.002, True, min_distance_m=0.01),
        "fig5-circle-a": _row("fig5-circle-a", "circle", 0.005, 0.02, True, min_distance_m=0.05),
        "fig5-circle-f": _row("fig5-circle-f", "circle", 0.0005, 0.002, True, min_distance_m=0.02),
        "theorem1-point": _row(
            "theorem1-point", "point", 0.005, 0.02, True, objective_increases=0, t_converge_s=None
        ),
    }
    for run, kw in overrides.items():
        rows[run] = {**rows[run], **kw}
    return pl.DataFrame(list(rows.values()))


def test_all_claims_reproduced_on_a_paper_like_table() -> None:
    """Collisions at Lambda = 0, clearance growing with Lambda, convergence, respected
    constraints and a monotone g on the fixed reference give five 'reproduced' verdicts,
    with the runs' numbers as evidence; the fixed-reference run is judged by Theorem 1 only."""
    claims = check_claims(_paper_like())
    assert [c.verdict for c in claims] == [REPRODUCED] * 5
    assert "0 of 50001 steps" in claims[4].evidence[0]
    assert any("fig3-circle" in e and "-2.00 mm" in e for e in claims[0].evidence)
    assert len(claims[1].evidence) == 2  # 4a vs 4f, 5a vs 5f
    assert any("40.00 mm > 10.00 mm" in e for e in claims[1].evidence)


def test_each_claim_fails_on_its_counterexample() -> None:
    """Each claim turns 'NOT reproduced' on the one run that contradicts it."""
    cases = [
        ({"fig3-circle": {"collision_steps": 0}}, 0),
        ({"fig5-circle-f": {"min_distance_m": 0.06}}, 1),
        ({"fig4-rect-a": {"t_converge_s": 12.0}}, 2),
        ({"fig4-rect-f": {"t_converge_s": None}}, 2),
        ({"fig5-circle-a": {"settled_error_rms_m": 0.002}}, 2),
        ({"fig4-rect-a": {"steps_below_dmin": 3}}, 3),
        ({"fig3-rectangle": {"joint_limit_margin": -0.001}}, 3),
        ({"theorem1-point": {"objective_increases": 1}}, 4),
    ]
    for overrides, index in cases:
        verdicts = [c.verdict for c in check_claims(_paper_like(**overrides))]
        expected = [REPRODUCED] * 5
        expected[index] = NOT_REPRODUCED
        assert verdicts == expected, overrides


def test_claims_without_runs_are_not_tested() -> None:
    """Without Lambda = 0 runs, or one Lambda per path, those claims say 'not tested'; a
    d_min violation with the constraint off is not a violation."""
    t = _paper_like().filter(pl.col("Lambda") > 0.001)
    verdicts = [c.verdict for c in check_claims(t)]
    assert verdicts[:2] == [NOT_TESTED, NOT_TESTED]
    off = _paper_like(**{"fig3-circle": {"steps_below_dmin": 500}})
    assert check_claims(off)[3].verdict == REPRODUCED


def test_paper_report_writes_claims_and_tables(tmp_path: Path) -> None:
    """paper_report on two short real runs writes REPORT.md with the claims and the report
    tables, one column per run."""
    from baornn_cli.inputs.config import RunConfig
    from baornn_cli.sim.loop import prepare
    from baornn_cli.sim.runner import record_run

    mcaps = []
    for name, lam in (("a", 0.005), ("f", 0.0005)):
        out = tmp_path / f"fig5-circle-{name}.mcap"
        cfg = RunConfig.from_dict({"traj": "circle", "lambda": lam, "duration": 0.05})
        record_run(prepare(cfg), out, command_line=["test"])
        mcaps.append(out)
    claims = paper_report(mcaps, tmp_path / "paper" / "REPORT.md")
    text = (tmp_path / "paper" / "REPORT.md").read_text()
    assert "## Claims of the paper" in text and "### Tracking error" in text
    assert "fig5-circle-a" in text and "fig5-circle-f" in text
    assert claims[0].verdict == NOT_TESTED  # no Lambda = 0 run given
    assert claims[2].verdict == NOT_REPRODUCED  # 50 ms from home cannot converge


def test_theorem1_verdict_recomputes_g_from_the_log(tmp_path: Path) -> None:
    """A fixed-reference log whose `objective` field never rises but whose g recomputed from
    `error` and the distances (Lambda, beta from the metadata) does, fails Theorem 1; the
    same log with distances that keep g monotone passes."""
    from baornn_cli.analysis.paper import paper_table
    from baornn_cli.runlog.writer import Recorder, StaticScene

    def write(name: str, d: np.ndarray) -> Path:
        path = tmp_path / f"{name}.mcap"
        config = {"traj": "point", "lambda": 0.005, "beta": 1.0, "dmin": 0.001, "ts": 1e-3}
        meta = {"config": config, "trajectory": "point", "ts": 1e-3, "link_names": ["l1"]}
        with Recorder(path, meta, StaticScene(frame_names=())) as rec:
            for k in range(d.size):
                error = 0.05 - 1e-4 * k
                rec.write_step(
                    step=k, t=k * 1e-3, q=np.zeros(2), x_ref=np.zeros(3), x_ee=(error, 0, 0),
                    error=error, min_distance=float(d[k]), link_distances=d[k : k + 1],
                    objective=error, accepted=True, antenna_length=0.0, step_size=0.0,
                    compute_us=1.0,
                )  # fmt: skip
        return path

    k = np.arange(50)
    closing, opening = write("closing", 0.1 - 1.5e-3 * k), write("opening", 0.05 + 1e-3 * k)
    table, _ = paper_table([closing, opening])
    assert table["objective_increases"].to_list() == [49, 0]
    assert check_claims(table.filter(pl.col("run") == "closing"))[4].verdict == NOT_REPRODUCED
    assert check_claims(table.filter(pl.col("run") == "opening"))[4].verdict == REPRODUCED
