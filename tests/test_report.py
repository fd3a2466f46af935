"""Report metrics against values computed independently with numpy on synthetic logs."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl
import pytest
from synthetic_run import write_run

from baornn_cli.analysis import metrics as report
from baornn_cli.analysis.report import render_report, render_tables
from baornn_cli.analysis.report_keys import JSON_KEYS, json_keys_markdown
from baornn_cli.errors import ConfigError, RunLogError

TS = 1e-3
N = 5000
TOL = 0.003
JOINTS = [f"joint_{i}" for i in range(1, 8)]
LINKS = ["link_1", "link_2", "link_3"]
LOWER = np.array([-2.9, -2.0, -2.9, -2.0, -2.9, -2.0, -3.0])
UPPER = -LOWER


@dataclass(frozen=True)
class FakeLog:
    meta: dict[str, Any]
    result: dict[str, Any] | None
    status: str
    steps: pl.DataFrame


def synthetic(
    n: int = N, seed: int = 0, lam: float = 0.005, status: str = "complete"
) -> tuple[FakeLog, dict[str, np.ndarray]]:
    """A log with error 0.05·exp(−t) along x plus a 0.5 mm ripple along y, and a known
    collision pattern: episodes at steps 100–109, 200 and 300–349 on link_2."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * TS
    x_ref = np.c_[0.2 * np.cos(t), 0.6 + 0 * t, 0.5 + 0.2 * np.sin(t)]
    comp = np.c_[0.05 * np.exp(-t), 5e-4 * np.sin(2 * np.pi * 3 * t), np.zeros(n)]
    x_ee = x_ref - comp
    error = np.linalg.norm(comp, axis=1)
    ld = np.c_[0.3 + 0.01 * np.sin(t), 0.1 + 0.05 * np.cos(t), 0.2 + 0 * t]
    ld[1000:1100, 1] = 0.015  # below d_min = 0.02, not a collision
    for sl in (slice(100, 110), slice(200, 201), slice(300, 350)):
        ld[sl, 1] = -0.001
    ld[320, 1] = -0.004  # deepest penetration at step 320
    q = rng.uniform(-1.0, 1.0, size=(n, 7))
    q[700, 2] = UPPER[2] - 0.01  # closest approach to a limit: joint_3 at step 700
    accepted = rng.random(n) < 0.4
    compute = rng.gamma(2.0, 20.0, size=n)
    steps = pl.DataFrame(
        {
            "step": np.arange(n),
            "t": t,
            "q": q.tolist(),
            "x_ref": x_ref.tolist(),
            "x_ee": x_ee.tolist(),
            "error": error,
            "min_distance": ld.min(axis=1),
            "link_distances": ld.tolist(),
            "objective": error,
            "accepted": accepted,
            "antenna_length": error,
            "step_size": error,
            "compute_us": compute,
        }
    )
    meta = {
        "config": {
            "traj": "trajectories/circle.yaml",
            "controller": "baornn",
            "lambda": lam,
            "dmin": 0.02,
            "c1": 0.002,
            "c2": 2.0,
            "ts": TS,
            "seed": seed,
        },
        "trajectory": "circle",
        "joint_names": JOINTS,
        "link_names": LINKS,
        "ee_link": "flange",
        "joint_lower": LOWER.tolist(),
        "joint_upper": UPPER.tolist(),
    }
    arrays = {
        "t": t,
        "comp": comp,
        "error": error,
        "ld": ld,
        "q": q,
        "accepted": accepted,
        "compute": compute,
    }
    return FakeLog(meta, {"status": status}, status, steps), arrays


def first_settled(error: np.ndarray, tol: float) -> int | None:
    """Independent: the smallest k with all(error[k:] <= tol)."""
    ok_tail = np.logical_and.accumulate((error <= tol)[::-1])[::-1]
    idx = np.flatnonzero(ok_tail)
    return int(idx[0]) if idx.size else None


def test_tracking_metrics_match_numpy() -> None:
    """Every tracking number equals its numpy definition on the exp-decay-plus-ripple log."""
    log, a = synthetic()
    m = report.tracking_metrics(log, TOL)
    e, comp, t = a["error"], a["comp"], a["t"]
    assert m["error_rms_m"] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-12)
    assert m["error_mean_m"] == pytest.approx(e.mean(), rel=1e-12)
    assert m["error_median_m"] == pytest.approx(np.median(e), rel=1e-12)
    assert m["error_max_m"] == pytest.approx(0.05, rel=1e-12)
    assert m["error_final_m"] == pytest.approx(e[-1], rel=1e-12)
    for i, ax in enumerate("xyz"):
        assert m[f"error_rms_{ax}_m"] == pytest.approx(
            np.sqrt(np.mean(comp[:, i] ** 2)), rel=1e-9, abs=1e-15
        )
    k = first_settled(e, TOL)
    assert k is not None
    # 0.05·exp(−t) (plus ripple) leaves the 3 mm band near t = ln(0.05/0.003) ≈ 2.81 s
    assert abs(t[k] - np.log(0.05 / TOL)) < 0.01
    assert m["t_converge_s"] == pytest.approx(t[k])
    assert m["settled_steps"] == N - k
    tail, ctail = e[k:], comp[k:]
    assert m["settled_error_rms_m"] == pytest.approx(np.sqrt(np.mean(tail**2)), rel=1e-12)
    assert m["settled_error_mean_m"] == pytest.approx(tail.mean(), rel=1e-12)
    assert m["settled_error_median_m"] == pytest.approx(np.median(tail), rel=1e-12)
    # the 99th percentile by hand (linear between order statistics), not the max, which sits
    # at the band's edge where the error enters it and is the same for every run
    srt, r = np.sort(tail), 0.99 * (tail.size - 1)
    p99 = srt[int(r)] + (r - int(r)) * (srt[int(r) + 1] - srt[int(r)])
    assert m["settled_error_p99_m"] == pytest.approx(p99, rel=1e-12)
    assert "settled_error_max_m" not in m and p99 < tail.max()
    assert m["settled_error_rms_y_m"] == pytest.approx(np.sqrt(np.mean(ctail[:, 1] ** 2)))
    late = e[t >= t[-1] / 2]
    assert m["late_error_rms_m"] == pytest.approx(np.sqrt(np.mean(late**2)), rel=1e-12)
    assert m["late_error_max_m"] == pytest.approx(late.max(), rel=1e-12)


def test_settle_time_exact_and_never() -> None:
    """Settling starts right after the last excursion; a run ending outside the band never
    settles; a run always inside settles at its first step."""
    e = np.full(3000, 0.001)
    e[:1000] = 0.01
    e[1500] = 0.0031  # one late excursion: settled from step 1501
    assert report.settle_index(e, TOL) == 1501
    e[1500] = TOL  # exactly on the band counts as inside
    assert report.settle_index(e, TOL) == 1000
    e[-1] = 0.004
    assert report.settle_index(e, TOL) is None
    assert report.settle_index(np.full(10, 1e-4), TOL) == 0
    log, _ = synthetic()
    m = report.tracking_metrics(log, settle_tol=1e-5)  # the 0.5 mm ripple never settles
    assert m["t_converge_s"] is None and m["settled_steps"] == 0
    assert m["settled_error_rms_m"] is None


def test_distance_metrics_match_known_pattern() -> None:
    """Collision steps, episodes, time below d_min, global minimum, its link and time, and
    the joint-limit margin are those built into the synthetic log."""
    log, a = synthetic()
    m = report.distance_metrics(log)
    d = a["ld"].min(axis=1)
    assert m["min_distance_m"] == pytest.approx(-0.004)
    assert m["t_min_distance_s"] == pytest.approx(a["t"][320])
    assert m["min_distance_link"] == "link_2"
    assert m["collision_steps"] == 61 == int((d <= 0).sum())
    assert m["collision_episodes"] == 3
    assert m["time_in_collision_s"] == pytest.approx(61 * TS)
    assert m["fraction_in_collision"] == pytest.approx(61 / N)
    below = int((d < 0.02).sum())
    assert below == 61 + 100
    assert m["steps_below_dmin"] == below
    assert m["time_below_dmin_s"] == pytest.approx(below * TS)
    assert m["fraction_below_dmin"] == pytest.approx(below / N)
    margin = np.minimum(a["q"] - LOWER, UPPER - a["q"])
    assert m["joint_limit_margin"] == pytest.approx(margin.min()) and margin.min() == (
        pytest.approx(0.01)
    )
    assert m["joint_limit_joint"] == "joint_3"
    assert m["t_joint_limit_s"] == pytest.approx(a["t"][700])
    links = report.link_table([log], ["r"])
    assert links["link"].to_list() == LINKS
    np.testing.assert_allclose(links["min_distance_m"].to_numpy(), a["ld"].min(axis=0))


def test_episodes_counts_maximal_runs() -> None:
    """Episodes are maximal runs of True, including runs touching either end."""
    assert report.episodes(np.array([1, 1, 0, 1, 0, 0, 1, 1], bool)) == 3
    assert report.episodes(np.zeros(5, bool)) == 0
    assert report.episodes(np.ones(5, bool)) == 1


def test_missing_joint_limits_give_nulls() -> None:
    """Without joint_lower/joint_upper in the metadata the margin is null, not an error."""
    log, _ = synthetic()
    meta = {k: v for k, v in log.meta.items() if k not in ("joint_lower", "joint_upper")}
    m = report.distance_metrics(FakeLog(meta, None, "complete", log.steps))
    assert m["joint_limit_margin"] is None and m["joint_limit_joint"] is None


def test_run_metrics_and_params() -> None:
    """Run columns: parameters from the config, acceptance, compute median and p99."""
    log, a = synthetic(seed=4, status="truncated")
    table = report.report_table([log], ["r"])
    assert table.columns == list(JSON_KEYS)
    row = table.row(0, named=True)
    assert row["trajectory"] == "circle" and row["controller"] == "baornn"
    assert (row["Lambda"], row["d_min"], row["c1"], row["c2"], row["Ts"], row["seed"]) == (
        0.005,
        0.02,
        0.002,
        2.0,
        TS,
        4,
    )
    assert row["status"] == "truncated" and row["steps"] == N
    assert row["accepted_fraction"] == pytest.approx(a["accepted"].mean())
    assert row["compute_us_median"] == pytest.approx(np.median(a["compute"]))
    assert row["compute_us_p99"] == pytest.approx(np.percentile(a["compute"], 99))
    with np.errstate(divide="ignore"):  # g recomputed: +inf in contact (d <= 0)
        d = a["ld"].min(axis=1)
        g = np.where(d > 0, a["error"] + 0.005 / np.where(d > 0, d, 1.0), np.inf)
    assert row["objective_increases"] == int((g[1:] > g[:-1] + 1e-9).sum())


def _objective_log(
    error: np.ndarray, d: np.ndarray, config: dict[str, Any], objective: np.ndarray | None = None
) -> FakeLog:
    """A log of ``error`` and ``min_distance`` = ``d``; ``objective`` defaults to ``error``."""
    steps = pl.DataFrame({
        "t": np.arange(error.size) * TS,
        "error": error,
        "min_distance": d,
        "objective": error if objective is None else objective,
    })  # fmt: skip
    return FakeLog({"config": config}, None, "complete", steps)


def test_objective_increases_recomputes_g_not_the_logged_field() -> None:
    """Theorem 1 is judged on g = error + Lambda / d^beta recomputed from the log: a controller
    whose logged `objective` falls at every step while the arm closes in on the obstacle
    (the penalty rises faster than the error falls) has an increase at every step."""
    k = np.arange(100)
    error, d = 0.05 - 1e-4 * k, 0.1 - 9e-4 * k
    log = _objective_log(error, d, {"lambda": 0.005, "beta": 1.0})
    assert (np.diff(log.steps["objective"].to_numpy()) < 0).all()  # the field is monotone
    g = error + 0.005 / d
    assert (np.diff(g) > 0).all()
    assert report.objective_values(log) == pytest.approx(g, rel=1e-15)
    assert report.objective_increases(log) == 99
    # Lambda = 0: g is the error alone, which falls.
    assert report.objective_increases(_objective_log(error, d, {"lambda": 0.0})) == 0


def test_objective_increases_uses_beta_tolerance_and_contact() -> None:
    """beta comes from the run's config; rises within 1e-9·max(1, |g|) do not count; entering
    contact (d <= 0, g = +inf) counts once, staying in it does not; no Lambda: null."""
    rng = np.random.default_rng(3)
    error, d = rng.uniform(0.01, 0.02, 200), rng.uniform(0.05, 0.2, 200)
    log = _objective_log(error, d, {"lambda": 0.001, "beta": 2.0})
    g = error + 0.001 / d**2
    expected = int((np.diff(g) > 1e-9 * np.maximum(1.0, np.abs(g[:-1]))).sum())
    assert 0 < expected < 199 and report.objective_increases(log) == expected
    flat = np.full(6, 0.01)
    wobble = flat + np.array([0, 1e-12, 0, 5e-10, 0, 2e-9])  # only the last rise is > 1e-9
    assert report.objective_increases(_objective_log(wobble, 1 + 0 * flat, {"lambda": 0.0})) == 1
    d_contact = np.array([0.05, 0.04, 0.0, -0.001, 0.03, 0.02])
    contact = _objective_log(flat, d_contact, {"lambda": 0.005})  # beta: default 1
    g_contact = report.objective_values(contact)
    assert g_contact is not None and np.isinf(g_contact[2:4]).all()
    # 0.05 -> 0.04 and 0.03 -> 0.02 raise the penalty; 0.04 -> 0 enters contact.
    assert report.objective_increases(contact) == 3
    assert report.objective_increases(_objective_log(flat, d_contact, {})) is None


def test_group_by_seed_mean_std() -> None:
    """Grouping runs of one config over seeds gives mean and sample std of each column."""
    logs = [synthetic(seed=s)[0] for s in range(3)] + [synthetic(seed=9, lam=0.0)[0]]
    table = report.report_table(logs, ["a", "b", "c", "d"])
    g = report.group_runs(table, "config")
    assert g.height == 2 and g["n_runs"].to_list() == [3, 1]
    acc = table["accepted_fraction"].to_numpy()[:3]
    assert g["accepted_fraction_mean"][0] == pytest.approx(acc.mean())
    assert g["accepted_fraction_std"][0] == pytest.approx(acc.std(ddof=1))
    g2 = report.group_runs(table, "Lambda")
    assert sorted(g2["Lambda"].to_list()) == [0.0, 0.005]
    with pytest.raises(KeyError):
        report.group_runs(table, "nope")


def test_render_formats() -> None:
    """Table/markdown show lengths in mm; CSV has one row per run; JSON has the documented
    keys, finite numbers only and the per-link minima."""
    logs = [synthetic(seed=s)[0] for s in range(2)]
    table = report.report_table(logs, ["a", "b"], TOL)
    links = report.link_table(logs, ["a", "b"])
    text = render_tables(table, links, "table", TOL)
    assert "Tracking error" in text and "error rms [mm]" in text and "link_2" in text
    md = render_tables(table, links, "markdown", TOL)
    assert "| metric | a | b |" in md
    csv = pl.read_csv(render_tables(table, links, "csv", TOL).encode())
    assert csv.height == 2 and csv.columns == list(JSON_KEYS)
    doc = json.loads(render_tables(table, links, "json", TOL))
    assert doc["schema"] == "baornn.report/2" and len(doc["runs"]) == 2
    run = doc["runs"][0]
    assert set(run) == {*JSON_KEYS, "link_min_distance", "obstacle_min_distance"}
    assert [x["link"] for x in run["link_min_distance"]] == LINKS
    g = report.group_runs(table, "config")
    gdoc = json.loads(render_tables(g, links, "json", TOL, ["trajectory"]))
    assert gdoc["groups"][0]["n_runs"] == 2
    assert "±" in render_tables(g, links, "table", TOL, ["trajectory"])


# --- Through real files: the Recorder writes, runlog.read_run reads -------------------------


def test_report_from_recorded_file_matches_arrays(tmp_path: Path) -> None:
    """A log written by the real Recorder reports the numbers of the arrays it was built
    from, and its JSON names the run after the file."""
    arrays = write_run(tmp_path / "run-a.mcap", n=1500)
    text = render_report([tmp_path / "run-a.mcap"], "json", settle_tol=TOL)
    run = json.loads(text)["runs"][0]
    e, ld = arrays["error"], arrays["ld"]
    assert run["run"] == "run-a" and run["status"] == "complete" and run["steps"] == 1500
    assert run["error_rms_m"] == pytest.approx(np.sqrt(np.mean(e**2)))
    k = first_settled(e, TOL)
    assert k is not None and run["t_converge_s"] == pytest.approx(arrays["t"][k])
    assert run["min_distance_m"] == pytest.approx(ld.min())
    assert run["collision_episodes"] == 2 and run["collision_steps"] == 30
    assert run["min_distance_link"] == "link_3"
    lower = np.array(arrays["robot"].lower)
    upper = np.array(arrays["robot"].upper)
    margin = np.minimum(arrays["q"] - lower, upper - arrays["q"]).min()
    assert run["joint_limit_margin"] == pytest.approx(margin)


def test_truncated_file_reported_as_truncated(tmp_path: Path) -> None:
    """A log cut at an arbitrary byte is still reported, with fewer steps, as truncated."""
    src = tmp_path / "full.mcap"
    write_run(src, n=3000, flush_interval_s=0.0)
    data = src.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.7) + 13])
    doc = json.loads(render_report([cut], "json"))
    run = doc["runs"][0]
    assert run["status"] == "truncated"
    assert 0 <= run["steps"] < 3000
    assert "truncated" in render_report([cut], "table")


def test_not_mcap_is_a_runlog_error(tmp_path: Path) -> None:
    """A file that is not MCAP gives RunLogError (exit code 2) with a one-line message."""
    bad = tmp_path / "notes.mcap"
    bad.write_text("hello\n")
    with pytest.raises(RunLogError) as exc:
        render_report([bad])
    assert exc.value.exit_code == 2 and "\n" not in str(exc.value)


def test_bad_format_and_group_by_are_config_errors(tmp_path: Path) -> None:
    """An unknown --format or --group-by column is a one-line ConfigError naming the
    allowed values."""
    write_run(tmp_path / "r.mcap", n=200)
    with pytest.raises(ConfigError, match="allowed: table, markdown, csv, json"):
        render_report([tmp_path / "r.mcap"], "xml")
    with pytest.raises(ConfigError, match="allowed: config"):
        render_report([tmp_path / "r.mcap"], "table", group_by="colour")
    out = render_report([tmp_path / "r.mcap"], "markdown", group_by="Lambda")
    assert "n runs" in out and "±" in out


def test_readme_documents_every_json_key():
    """The README's JSON key table is exactly the one generated from JSON_KEYS."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    start = readme.index("<!-- json-keys:start")
    block = readme[readme.index("\n", start) + 1 : readme.index("<!-- json-keys:end -->")]
    assert block.strip() == json_keys_markdown().strip()


def test_a_run_without_obstacles_has_no_closest_approach(tmp_path: Path) -> None:
    """Every distance is +inf without obstacles: no minimum, time or link (null, not inf)."""
    import baornn_cli
    from baornn_cli.runlog.reader import read_run

    scene = tmp_path / "empty.yaml"
    scene.write_text("obstacles: []\n")
    out = baornn_cli.run(traj="circle", duration=0.05, scene=str(scene), out=tmp_path / "e.mcap")
    row = report.report_table([read_run(out.path)], ["e"]).row(0, named=True)
    assert row["min_distance_m"] is None
    assert row["t_min_distance_s"] is None
    assert row["min_distance_link"] is None
