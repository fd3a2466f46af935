"""Sweeps: grid expansion, resume, failures as rows, process pool vs Dask, summary, plot."""

from __future__ import annotations

import math
import os
from pathlib import Path

import polars as pl
import pytest
import yaml
from polars.testing import assert_frame_equal

from baornn_cli.errors import ConfigError
from baornn_cli.sweep.plot import plot_tradeoff
from baornn_cli.sweep.pool import run_sweep
from baornn_cli.sweep.spec import expand, load_sweep, parse_sweep, run_name
from baornn_cli.sweep.table import TIMING_COLUMNS, results_table, summarize

DURATION = 0.1  # s of sim time per run: ~100 steps


def _sweep(tmp: Path, name: str, grid: dict, seeds: object = 2, **base: object) -> Path:
    doc = {
        "name": name,
        "out": f"out-{name}",
        "base": {"traj": "circle", "duration": DURATION, **base},
        "grid": grid,
        "seeds": seeds,
    }
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def test_expansion_is_the_grid_product_times_seeds(tmp_path: Path) -> None:
    """3 x 2 grid cells x 4 seeds give 24 runs with unique, filesystem-safe names, every seed
    in every cell, outputs in the sweep's out directory (relative to the sweep file)."""
    spec = parse_sweep(
        {
            "out": "res",
            "grid": {"lambda": [0.0005, 0.002, 0.005], "traj": ["circle", "rectangle"]},
            "seeds": 4,
            "base": {"dmin": 0.01},
        },
        tmp_path / "s.yaml",
    )
    points = expand(spec)
    assert len(points) == 24
    names = [p.name for p in points]
    assert len(set(names)) == 24
    assert all(c.isalnum() or c in "._+-" for n in names for c in n)
    assert [p.values["seed"] for p in points[:4]] == [0, 1, 2, 3]
    assert {(p.values["lambda"], p.values["traj"]) for p in points} == {
        (lam, t) for lam in (0.0005, 0.002, 0.005) for t in ("circle", "rectangle")
    }
    assert all(p.out == tmp_path.resolve() / "res" / f"{p.name}.mcap" for p in points)
    assert all(p.config is not None and p.config.out == p.out for p in points)
    assert points[0].config is not None and points[0].config.params.dmin == 0.01
    assert names[0] == "circle-baornn-lambda0.0005-dmin0.01-seed0"


def test_a_grid_key_the_controller_ignores_runs_its_cell_once_with_a_warning(
    tmp_path: Path,
) -> None:
    """lambda x [baornn, qp] x 2 seeds: BAORNN runs every lambda, qp (which does not read
    lambda) only the first, once per seed; one warning names the key and the controller."""
    from baornn_cli.sweep.spec import ignored_warnings

    spec = parse_sweep(
        {"out": "o", "base": {"traj": "circle"}, "seeds": 2,
         "grid": {"lambda": [0.0005, 0.005], "controller": ["baornn", "qp"]}},
        tmp_path / "s.yaml",
    )  # fmt: skip
    runs = [(p.values["controller"], p.values["lambda"], p.values["seed"]) for p in expand(spec)]
    assert sorted(runs) == sorted(
        [("baornn", lam, s) for lam in (0.0005, 0.005) for s in (0, 1)]
        + [("qp", 0.0005, 0), ("qp", 0.0005, 1)]
    )
    (line,) = ignored_warnings(spec)
    assert line.startswith(f"{spec.path}: grid.lambda: controller qp does not read lambda")
    assert "once, with lambda = 0.0005" in line
    one = parse_sweep({"out": "o", "base": {"traj": "circle"}, "grid": {"lambda": [0.1]}},
                      tmp_path / "t.yaml")  # fmt: skip
    assert ignored_warnings(one) == []


def test_run_names_are_stable_and_name_extra_grid_keys() -> None:
    """A name depends only on the values: traj, controller, Lambda, d_min, other grid keys, seed."""
    values = {
        "traj": "/x/paths/figure8.yaml",
        "controller": "baornn",
        "lambda": 0.005,
        "dmin": 0.02,
        "beta": 2,
        "seed": 3,
    }
    assert run_name(values, ["lambda", "beta"]) == "figure8-baornn-lambda0.005-dmin0.02-beta2-seed3"
    assert run_name(values, ["lambda", "beta"]) == run_name(dict(values), ("lambda", "beta"))


def test_seeds_as_list_and_bad_sweep_files(tmp_path: Path) -> None:
    """Seeds may be a list; unknown keys, seed in the grid and empty lists are one-line errors."""
    spec = parse_sweep(
        {"out": "o", "grid": {"traj": ["circle"]}, "seeds": [7, 11]}, tmp_path / "s.yaml"
    )
    assert [p.values["seed"] for p in expand(spec)] == [7, 11]
    for doc, field in [
        ({"out": "o", "gird": {}}, "gird"),
        ({"out": "o", "grid": {"seed": [1, 2]}}, "grid.seed"),
        ({"out": "o", "grid": {"lambda": []}}, "grid.lambda"),
        ({"grid": {"lambda": [0.1]}}, "out"),
        ({"out": "o", "grid": {"lambda": [0.1]}}, "traj"),
        ({"out": "o", "base": {"traj": "circle"}, "seeds": 0}, "seeds"),
    ]:
        with pytest.raises(ConfigError, match=field) as exc:
            parse_sweep(doc, tmp_path / "s.yaml")
        assert "\n" not in str(exc.value)


def test_invalid_grid_cell_becomes_a_failed_point(tmp_path: Path) -> None:
    """A grid value outside its range does not stop the expansion: its points carry the error."""
    spec = parse_sweep(
        {"out": "o", "base": {"traj": "circle"}, "grid": {"lambda": [0.005, -1.0]}},
        tmp_path / "s.yaml",
    )
    good, bad = expand(spec)
    assert good.config is not None and good.error is None
    assert bad.config is None and bad.error is not None and "lambda" in bad.error


def test_resume_skips_complete_runs_and_redoes_broken_ones(tmp_path: Path) -> None:
    """A second run of the same sweep reuses every complete MCAP (files untouched, same
    table); a truncated file, or one recorded with another config, is run again."""
    path = _sweep(tmp_path, "resume", {"lambda": [0.005]}, seeds=3)
    first = run_sweep(path, workers=0)
    assert (first.ran, first.resumed, first.failed) == (3, 0, 0)
    files = sorted(first.spec.out.glob("*.mcap"))
    mtimes = [f.stat().st_mtime_ns for f in files]
    second = run_sweep(path, workers=0)
    assert (second.ran, second.resumed) == (0, 3)
    assert [f.stat().st_mtime_ns for f in files] == mtimes
    assert_frame_equal(first.results, second.results)
    # Tear one file (as a SIGKILLed run leaves it): only that run is redone.
    data = files[1].read_bytes()
    files[1].write_bytes(data[: len(data) // 2])
    third = run_sweep(path, workers=0)
    assert (third.ran, third.resumed) == (1, 2)
    assert_frame_equal(first.results.drop(TIMING_COLUMNS), third.results.drop(TIMING_COLUMNS))
    # Same names, other config (c2 is not in the name): every run is redone.
    fourth = run_sweep(_sweep(tmp_path, "resume", {"lambda": [0.005]}, seeds=3, c2=1.5), workers=0)
    assert (fourth.ran, fourth.resumed) == (3, 0)
    assert set(fourth.results["c2"].to_list()) == {1.5}


def test_failing_runs_are_recorded_and_the_rest_finish(tmp_path: Path) -> None:
    """On the process pool, a bad value and an unreachable path give failed rows with their
    one-line error; the valid run completes and the tables are written."""
    far = tmp_path / "far.yaml"
    far.write_text(
        yaml.safe_dump(
            {"type": "waypoints", "times": [0.0, 1.0], "points": [[0.0, 0.6, 0.5], [5.0, 0.6, 0.5]]}
        )
    )
    path = _sweep(
        tmp_path, "fail", {"traj": ["circle", "far.yaml"], "lambda": [0.005, -1.0]}, seeds=1
    )
    calls: list[tuple[int, int, str, str]] = []
    res = run_sweep(path, workers=2, progress=lambda *a: calls.append(a))
    rows = {r["run"]: r for r in res.results.iter_rows(named=True)}
    assert len(rows) == 4 and res.failed == 3
    ok = rows["circle-baornn-lambda0.005-dmin0.02-seed0"]
    assert ok["status"] == "complete" and ok["error"] is None and ok["steps"] > 0
    assert "lambda" in rows["circle-baornn-lambda-1-dmin0.02-seed0"]["error"]
    unreachable = rows["far-baornn-lambda0.005-dmin0.02-seed0"]
    assert unreachable["status"] == "failed" and "far.yaml" in unreachable["error"]
    assert all("\n" not in (r["error"] or "") for r in rows.values())
    assert sorted(c[0] for c in calls) == [1, 2, 3, 4] and all(c[1] == 4 for c in calls)
    for name in ("results.parquet", "results.csv", "summary.parquet", "summary.csv"):
        assert (res.spec.out / name).is_file()
    assert_frame_equal(pl.read_parquet(res.spec.out / "results.parquet"), res.results)


def test_dask_cluster_gives_the_process_pool_table(tmp_path: Path) -> None:
    """The same sweep and seeds on a Dask LocalCluster (2 worker processes) and on the local
    process pool give identical results and summary tables, except the timing columns."""
    distributed = pytest.importorskip("distributed")
    grid = {"lambda": [0.0005, 0.005]}
    pool = run_sweep(_sweep(tmp_path, "pool", grid), workers=2)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        dask = run_sweep(_sweep(tmp_path, "dask", grid), scheduler=cluster.scheduler_address)
    assert dask.executor.startswith("dask") and dask.ran == 4 and dask.failed == 0
    assert len(list(dask.spec.out.glob("*.mcap"))) == 4
    assert_frame_equal(pool.results.drop(TIMING_COLUMNS), dask.results.drop(TIMING_COLUMNS))
    timing = [c for c in pool.summary.columns if c.startswith(TIMING_COLUMNS)]
    assert_frame_equal(pool.summary.drop(timing), dask.summary.drop(timing))
    # Different seeds really differ (the equality above is not vacuous).
    q = pool.results["error_final_m"].to_list()
    assert q[0] != q[1]


def test_unreachable_scheduler_is_a_one_line_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A scheduler address nobody listens on gives a ConfigError naming --scheduler."""
    pytest.importorskip("distributed")
    monkeypatch.setattr("baornn_cli.sweep.pool.CONNECT_TIMEOUT", "1s")
    path = _sweep(tmp_path, "nosched", {"lambda": [0.005]}, seeds=1)
    with pytest.raises(ConfigError, match="--scheduler") as exc:
        run_sweep(path, scheduler="tcp://127.0.0.1:9")
    assert "\n" not in str(exc.value)


def _synthetic_results(tmp_path: Path) -> pl.DataFrame:
    spec = load_sweep(_sweep(tmp_path, "syn", {"lambda": [0.0005, 0.005]}, seeds=3))
    rows = []
    for p in expand(spec):
        lam, seed = p.values["lambda"], p.values["seed"]
        rows.append(
            {
                "index": p.index,
                "run": p.name,
                "trajectory": "circle",
                "Lambda": lam,
                "d_min": 0.02,
                "seed": seed,
                "status": "complete",
                "min_distance_m": 0.03 + 4 * lam + 0.001 * seed,
                "settled_error_rms_m": 2e-4 + 0.1 * lam + 1e-5 * seed,
                "wall_s": 1.0,
            }
        )
    rows[-1] = {**rows[-1], "status": "failed", "min_distance_m": None, "error": "boom"}
    return results_table(rows, spec)


def test_summary_mean_std_and_t_interval_over_seeds(tmp_path: Path) -> None:
    """The summary's mean, sample std and 95 % t interval match a direct computation, over
    complete runs only (a failed seed is counted but not averaged)."""
    s = summarize(_synthetic_results(tmp_path))
    assert s.height == 2
    first = s.row(0, named=True)
    x = [0.03 + 4 * 0.0005 + 0.001 * k for k in range(3)]
    mean = sum(x) / 3
    std = math.sqrt(sum((v - mean) ** 2 for v in x) / 2)
    half = 4.302652729911275 * std / math.sqrt(3)  # t(0.975, 2)
    assert first["n_runs"] == 3 and first["n_complete"] == 3
    assert first["min_distance_m_mean"] == pytest.approx(mean)
    assert first["min_distance_m_std"] == pytest.approx(std)
    assert first["min_distance_m_ci95_low"] == pytest.approx(mean - half)
    assert first["min_distance_m_ci95_high"] == pytest.approx(mean + half)
    second = s.row(1, named=True)
    assert (second["n_runs"], second["n_complete"], second["n_failed"]) == (3, 2, 1)


def test_tradeoff_plot_is_written(tmp_path: Path) -> None:
    """The trade-off figure is a non-trivial PNG with one panel per trajectory."""
    out = plot_tradeoff(_synthetic_results(tmp_path), tmp_path / "fig" / "tradeoff.png")
    assert out.is_file() and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert os.path.getsize(out) > 20_000


def test_tradeoff_warns_of_unconverged_runs_and_minima_at_the_start(tmp_path: Path) -> None:
    """Most runs never converged (no settled error): a warning says the x axis is then the
    whole-run median; most minima at t = 0: a warning says they are the start pose's. A
    sweep where every run converged and its minimum came later warns of nothing."""
    from baornn_cli.sweep.plot import tradeoff_warnings

    good = _synthetic_results(tmp_path).with_columns(t_min_distance_s=pl.lit(12.5))
    assert tradeoff_warnings(good) == []
    settled = pl.col("settled_error_rms_m")
    bad = good.with_columns(
        settled_error_rms_m=pl.when(pl.col("seed") > 0).then(None).otherwise(settled),
        error_median_m=pl.lit(0.13),
        t_min_distance_s=pl.lit(0.0),
    )  # fmt: skip
    never, start = tradeoff_warnings(bad)
    assert never.startswith("3 of 5 complete runs never converged: the trade-off's x axis is")
    assert start.startswith("the minimum distance of 5 of 5 complete runs is at t = 0")
    out = plot_tradeoff(bad, tmp_path / "bad.png")
    assert out.is_file()


def test_shipped_sweeps_expand() -> None:
    """sweeps/lambda.yaml is the full-length Lambda sweep over both paper paths with 5 seeds;
    sweeps/tiny.yaml is a few short runs."""
    root = Path(__file__).resolve().parents[1] / "sweeps"
    points = expand(load_sweep(root / "lambda.yaml"))
    assert {p.values["traj"] for p in points} == {"rectangle", "circle"}
    assert {p.values["seed"] for p in points} == {0, 1, 2, 3, 4}
    assert len({p.values["lambda"] for p in points}) >= 3
    assert all(p.config is not None and p.config.duration is None for p in points)
    tiny = expand(load_sweep(root / "tiny.yaml"))
    assert 1 < len(tiny) <= 8
    assert all(p.config is not None and (p.config.duration or 99) <= 1.0 for p in tiny)


def test_sweep_command_prints_the_table_and_failures_and_exits_1(tmp_path: Path) -> None:
    """`baornn sweep` ends with a table per grid cell; each failed run is one stderr line with
    its error, and the command exits 1 if any run failed (0 when none did)."""
    import subprocess
    import sys

    path = _sweep(tmp_path, "cli", {"lambda": [0.005, -1.0]}, seeds=1, duration=0.05)
    cmd = [sys.executable, "-m", "baornn_cli", "sweep", str(path), "--workers", "0"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 1, proc.stderr
    assert "sweep summary" in proc.stdout and "Traceback" not in proc.stderr
    lines = [line.split() for line in proc.stdout.splitlines()]
    assert ["lambda", "complete"] in [words[:2] for words in lines]  # the grid key as typed
    rows = {words[0]: words[1] for words in lines if words and words[0] in ("0.005", "-1")}
    assert rows == {"0.005": "1/1", "-1": "0/1"}  # complete / runs per grid cell
    failed = [line for line in proc.stderr.splitlines() if line.startswith("failed: ")]
    assert failed == [
        f"failed: circle-baornn-lambda-1-dmin0.02-seed0: {path.resolve()} [lambda=-1.0, seed=0]: "
        "lambda: -1.0 out of range (allowed: Lambda ≥ 0, penalty weight)"
    ]
    assert proc.stderr.splitlines()[-1].startswith(f"error: {path.resolve()}: 1 of 2 runs failed")
    ok = _sweep(tmp_path, "cliok", {"lambda": [0.005]}, seeds=1, duration=0.05)
    cmd = [sys.executable, "-m", "baornn_cli", "sweep", str(ok), "-w", "0", "-q"]
    assert subprocess.run(cmd, capture_output=True, timeout=120, check=False).returncode == 0


def test_grid_keys_keep_their_names_in_tables_and_report(tmp_path: Path) -> None:
    """A grid key is a column under the name the sweep file gives it (`lambda`, not `Lambda`,
    in results and summary), and `baornn report --group-by lambda` groups the sweep's logs by
    it, as it does any other run-file key (`beta`)."""
    import json

    from baornn_cli.analysis.report import render_report

    res = run_sweep(_sweep(tmp_path, "names", {"lambda": [0.0005, 0.005]}, seeds=2), workers=0)
    for table in (res.results, res.summary, pl.read_csv(res.spec.out / "results.csv")):
        assert "lambda" in table.columns and "Lambda" not in table.columns
    assert res.summary["lambda"].to_list() == [0.0005, 0.005]
    logs = sorted(res.spec.out.glob("*.mcap"))
    doc = json.loads(render_report(logs, "json", group_by="lambda"))
    assert doc["group_by"] == ["lambda"]
    assert [(g["lambda"], g["n_runs"]) for g in doc["groups"]] == [(0.0005, 2), (0.005, 2)]
    assert "lambda=0.005 (n=2)" in render_report(logs, "markdown", group_by="lambda")
    by_beta = json.loads(render_report(logs, "json", group_by="beta"))
    assert [(g["beta"], g["n_runs"]) for g in by_beta["groups"]] == [(1.0, 4)]
    with pytest.raises(ConfigError, match=r"--group-by: 'lamda'.*run-file key: .*lambda"):
        render_report(logs, "json", group_by="lamda")


def test_a_sweep_run_records_the_baornn_run_that_redoes_it(tmp_path: Path) -> None:
    """Each sweep log's command_line is a `baornn run` (sweep has no option to redo one
    point); run as recorded, it gives the same steps."""
    import subprocess
    import sys

    from baornn_cli.runlog.reader import read_run

    path = _sweep(tmp_path, "cmd", {"lambda": [0.002]}, seeds=[3], duration=0.05, c2=2.5)
    res = run_sweep(path, workers=0)
    (log_path,) = sorted(res.spec.out.glob("*.mcap"))
    log = read_run(log_path)
    argv = log.meta["command_line"]
    assert argv[:2] == ["baornn", "run"] and "--run" not in argv
    assert {"--lambda", "--seed", "--c2", "--duration", "--out"} <= set(argv)
    again = tmp_path / "again.mcap"
    argv[argv.index("--out") + 1] = str(again)
    cmd = [sys.executable, "-m", "baornn_cli", *argv[1:], "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert read_run(again).steps["q"].to_list() == log.steps["q"].to_list()
