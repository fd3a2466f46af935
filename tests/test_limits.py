"""Joint velocity and acceleration limits: enforced on the executed step, and measured.

The speeds are recomputed here from the logged ``q`` with the mcap reader and the step
schema alone (not the project's reader or report code): ``(q_k - q_{k-1}) / Ts`` with the
start pose before step 0.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from test_log_golden import log_digest

from baornn_cli.control.limits import Limits, StepLimiter
from baornn_cli.inputs.config import load_run_config
from baornn_cli.robot.loader import load_robot
from baornn_cli.runlog.proto import STEP_TOPIC, step_message_class
from baornn_cli.sim.loop import prepare
from baornn_cli.sim.runner import record_run

ROOT = Path(__file__).resolve().parents[1]
IIWA = ROOT / "meshes" / "iiwa14" / "iiwa14.urdf"
TS = 0.001


def logged_q(path: Path) -> tuple[np.ndarray, np.ndarray, dict]:
    """``(q with the start pose as row 0, qdot field or empty, run metadata)`` of a log."""
    cls = step_message_class()
    qs, qdots, meta = [], [], {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for _s, _c, m in reader.iter_messages(topics=[STEP_TOPIC], log_time_order=False):
            msg = cls.FromString(m.data)
            qs.append(list(msg.q))
            qdots.append(list(msg.qdot))
        for rec in reader.iter_metadata():
            if rec.name == "baornn.run":
                meta = {k: json.loads(v) if k == "q0" else v for k, v in rec.metadata.items()}
    q = np.array([meta["q0"], *qs])
    return q, np.array(qdots), meta


def run(tmp_path: Path, name: str, **values: object) -> Path:
    cfg = {"traj": "circle", "lambda": 0.005, "seed": 0, **values}
    out = tmp_path / f"{name}.mcap"
    record_run(prepare(load_run_config(None, cfg)), out, command_line=["baornn"])
    return out


@pytest.mark.parametrize("traj", ["circle", "rectangle"])
def test_default_run_never_exceeds_the_urdf_velocity_limits(traj: str, tmp_path: Path) -> None:
    """Default options, 8 s of the paper's path: every joint's peak speed is at most its URDF
    limit (to 1e-12 rad/s), the start is limited (peaks reach the limits), the path converges
    (error below 3 mm from 5 s on), and the logged qdot is the difference of q."""
    robot = load_robot()
    q, qdot, _ = logged_q(run(tmp_path, traj, traj=traj, duration=8.0))
    speed = np.abs(np.diff(q, axis=0)) / TS
    assert (speed.max(axis=0) <= robot.velocity + 1e-12).all(), speed.max(axis=0) - robot.velocity
    assert (speed.max(axis=0) >= 0.999 * robot.velocity).sum() >= 3  # the limits bind
    np.testing.assert_allclose(qdot, np.diff(q, axis=0) / TS, rtol=0, atol=1e-9)
    from baornn_cli.runlog.reader import read_run

    err = read_run(tmp_path / f"{traj}.mcap").steps["error"].to_numpy()
    assert err[5000:].max() < 0.003


def test_velocity_scale_halves_the_peaks(tmp_path: Path) -> None:
    """--velocity-scale 0.5: every joint's peak speed is at most half its URDF limit, and the
    start runs at that bound (the scale, not the path, sets the peak)."""
    robot = load_robot()
    q, _, _ = logged_q(run(tmp_path, "half", duration=1.0, velocity_scale=0.5))
    peak = (np.abs(np.diff(q, axis=0)) / TS).max(axis=0)
    assert (peak <= 0.5 * robot.velocity + 1e-12).all()
    assert (peak >= 0.499 * robot.velocity).sum() >= 3


def test_no_velocity_limits_writes_no_qdot_and_exceeds_them(tmp_path: Path) -> None:
    """--no-velocity-limits is the paper's setting: no qdot field (the old log), and the start
    runs at more than twice the URDF's limits."""
    robot = load_robot()
    q, qdot, _ = logged_q(run(tmp_path, "off", duration=1.0, velocity_limits=False))
    assert qdot.size == 0 or all(len(row) == 0 for row in qdot)
    peak = (np.abs(np.diff(q, axis=0)) / TS).max(axis=0)
    assert (peak / robot.velocity).max() > 2.0


def unlimited_urdf(tmp_path: Path) -> Path:
    """The shipped iiwa without any <limit velocity> (meshes by absolute path)."""
    text = re.sub(r'\s*velocity="[^"]*"', "", IIWA.read_text())
    text = re.sub(r'filename="([^"/]+)"', lambda m: f'filename="{IIWA.parent / m[1]}"', text)
    path = tmp_path / "iiwa_nolimits.urdf"
    path.write_text(text)
    return path


def test_an_arm_without_velocity_limits_runs_unchanged_with_a_warning(tmp_path: Path) -> None:
    """A URDF without velocity limits: the run warns that its joints are unlimited, and its
    log's messages are the ones velocity limits off writes, to the bit (nothing is clipped,
    so no qdot field either)."""
    urdf = unlimited_urdf(tmp_path)
    exp = prepare(load_run_config(None, {"traj": "circle", "urdf": urdf, "duration": 0.3}))
    assert any("no <limit velocity>" in w and "joint_1" in w for w in exp.warnings)
    on = log_digest(run(tmp_path, "on", urdf=urdf, duration=0.3))
    off = log_digest(run(tmp_path, "off", urdf=urdf, duration=0.3, velocity_limits=False))
    assert on["messages"] == off["messages"] and on["counts"] == off["counts"]
    proc = baornn_cli("inspect", "--urdf", str(urdf))
    assert proc.returncode == 0, proc.stderr
    assert "velocity unlimited (no <limit velocity> in the URDF): joint_1" in proc.stdout


@pytest.mark.parametrize("controller", ["baornn", "jmpi", "qp"])
def test_accel_limit_bounds_the_second_difference(controller: str, tmp_path: Path) -> None:
    """--accel-limit A: |q_k+1 - 2 q_k + q_k-1| <= A Ts² at every step (the arm at rest before
    step 0), for BAORNN and the baselines; without it the same start breaks the bound."""
    accel = 20.0
    kw = {"duration": 0.5, "controller": controller}
    q, _, _ = logged_q(run(tmp_path, "acc", accel_limits=accel, **kw))
    q = np.vstack([q[:1], q])  # at rest before step 0
    d2 = np.abs(q[2:] - 2 * q[1:-1] + q[:-2])
    assert d2.max() <= accel * TS**2 * (1 + 1e-9), d2.max() / TS**2
    q_free, _, _ = logged_q(run(tmp_path, "free", **kw))
    q_free = np.vstack([q_free[:1], q_free])
    assert np.abs(q_free[2:] - 2 * q_free[1:-1] + q_free[:-2]).max() > 2 * accel * TS**2


def test_box_is_the_intersection_of_the_velocity_and_acceleration_bounds() -> None:
    """Limits.box, against the bounds written out for random states: the clipped point is the
    nearest point of the box (per joint), and position limits win where the box leaves them."""
    rng = np.random.default_rng(1)
    m = 5
    lower, upper = -np.ones(m), np.ones(m)
    v, a = rng.uniform(0.5, 2.0, m), rng.uniform(10, 50, m)
    lim = Limits(lower, upper, TS, v, a)
    for _ in range(200):
        q = rng.uniform(-1, 1, m)
        dq = rng.uniform(-1, 1, m) * v * TS
        lo, hi = lim.box(q, dq)
        np.testing.assert_allclose(lo, np.maximum(q - v * TS, q + dq - a * TS**2))
        np.testing.assert_allclose(hi, np.minimum(q + v * TS, q + dq + a * TS**2))
        target = q + rng.normal(0, 0.01, m)
        clipped = lim.clip(target.copy(), (lo, hi))
        want = np.clip(np.clip(target, lo, hi), lower, upper)
        np.testing.assert_array_equal(clipped, want)
    limiter = StepLimiter(lim)
    q0 = np.zeros(m)
    lo, hi = limiter.start(q0)  # at rest: |q_1 - q_0| <= A Ts²
    np.testing.assert_allclose(hi - q0, np.minimum(v * TS, a * TS**2))


def baornn_cli(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "250"}  # the summary's rows on one line each
    return subprocess.run(
        [sys.executable, "-m", "baornn_cli", *args],
        capture_output=True, text=True, check=False, env=env,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("args", "option", "allowed"),
    [
        (["--velocity-scale", "0"], "--velocity-scale", "(0, 1]"),
        (["--velocity-scale", "-0.5"], "--velocity-scale", "(0, 1]"),
        (["--velocity-scale", "nan"], "--velocity-scale", "(0, 1]"),
        (["--accel-limit", "-3"], "--accel-limit", "numbers > 0"),
        (["--accel-limit", "nan"], "--accel-limit", "numbers > 0"),
        (["--accel-limit", "10,20,30"], "--accel-limit", "7 values, one per joint"),
        (
            ["--accel-limit", "10", "--controller", "examples/greedy_baornn.py:GreedyBaornn"],
            "--accel-limit",
            "applies_limits = True",
        ),
    ],
)
def test_bad_limit_options_are_one_line_exit_2_nothing_written(
    args: list[str], option: str, allowed: str, tmp_path: Path
) -> None:
    """Bad limit input: exit 2, one line naming the option and the allowed values, no log."""
    out = tmp_path / "x.mcap"
    proc = subprocess.run(
        [sys.executable, "-m", "baornn_cli", "run", "--traj", "circle", "--duration", "0.1",
         "--out", str(out), *args],
        capture_output=True, text=True, check=False, cwd=ROOT,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert option in lines[0] and allowed in lines[0], lines[0]
    assert not out.exists()


def test_run_file_keys_and_sweeps_take_the_limit_options(tmp_path: Path) -> None:
    """velocity_limits, velocity_scale and accel_limits are run-file keys (a list per joint
    too), recorded in the config; a bad one in a run file names the file and the key."""
    from baornn_cli.errors import ConfigError

    f = tmp_path / "run.yaml"
    f.write_text("traj: circle\nvelocity_scale: 0.8\naccel_limits: [5, 5, 5, 5, 5, 5, 5]\n")
    cfg = load_run_config(f, {})
    assert cfg.velocity_scale == 0.8 and cfg.accel_limits == (5.0,) * 7 and cfg.velocity_limits
    assert cfg.to_dict()["accel_limits"] == [5.0] * 7
    f.write_text("traj: circle\nvelocity_scale: 2\n")
    with pytest.raises(ConfigError, match=r"run.yaml: velocity_scale: .*\(0, 1\]"):
        load_run_config(f, {})
    from baornn_cli.sweep.spec import expand, load_sweep

    sweep = tmp_path / "s.yaml"
    sweep.write_text(
        f"out: {tmp_path / 'runs'}\nbase: {{traj: circle, duration: 0.1}}\n"
        "grid: {velocity_scale: [0.5, 1.0], velocity_limits: [true, false]}\n"
    )
    points = expand(load_sweep(sweep))
    got = [(p.config.velocity_scale, p.config.velocity_limits) for p in points if p.config]
    assert got == [(0.5, True), (0.5, False), (1.0, True), (1.0, False)]


def test_report_and_summary_measure_the_motion(tmp_path: Path) -> None:
    """The report's motion keys match the speeds recomputed here; the run summary's verdict
    says yes with limits on and names the worst joint and time with them off."""
    from baornn_cli.analysis.metrics import report_table
    from baornn_cli.runlog.reader import read_run

    robot = load_robot()
    paths = [run(tmp_path, "on", duration=1.0), run(tmp_path, "off", duration=1.0,
                                                     velocity_limits=False)]  # fmt: skip
    table = report_table([read_run(p) for p in paths], ["on", "off"])
    for row, path in zip(table.iter_rows(named=True), paths, strict=True):
        q, _, _ = logged_q(path)
        speed = np.abs(np.diff(q, axis=0)) / TS
        ratio = speed.max(axis=0) / robot.velocity
        assert math.isclose(row["qdot_max_ratio"], ratio.max(), rel_tol=1e-12)
        assert row["qdot_ratio_joint"] == f"joint_{int(np.argmax(ratio)) + 1}"
        over = (speed > robot.velocity * (1 + 1e-9)).any(axis=1).sum() * TS
        assert math.isclose(row["time_over_velocity_limit_s"], over, abs_tol=1e-12)
        assert row["executable"] is bool(over == 0)
        n = 10
        q2 = np.vstack([q[:1], q])
        d2 = q2[2 * n :] - 2 * q2[n:-n] + q2[: -2 * n]
        assert math.isclose(row["qddot_10ms_max_rad_s2"], np.abs(d2).max() / (n * TS) ** 2)
    proc = baornn_cli("run", "--traj", "circle", "--duration", "1", "--no-velocity-limits",
                      "--out", str(tmp_path / "cli.mcap"))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    text = " ".join(proc.stdout.split())
    assert re.search(r"no \(joint_\d at \d\.\d× its velocity limit at t = [\d.]+ s", text), text
