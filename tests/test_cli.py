"""End to end: the real `baornn` command in a subprocess, as users type it."""

from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import BAORNN, baornn, default_world, one_line_error, write_file
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from baornn_cli.runlog.reader import read_run


def test_help_lists_commands():
    """`baornn --help` names every command; `--version` prints the version."""
    proc = baornn("--help")
    assert proc.returncode == 0
    for cmd in ("run", "report", "plot", "inspect", "repair", "sweep"):
        assert cmd in proc.stdout
    assert baornn("--version").stdout.startswith("baornn ")


@pytest.fixture(scope="module")
def short_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run") / "circle.mcap"
    proc = baornn(
        "run",
        "--traj",
        "circle",
        "--lambda",
        "0.005",
        "--duration",
        "0.3",
        "--seed",
        "3",
        "--out",
        str(out),
    )
    assert proc.returncode == 0, proc.stderr
    assert "RMS error after convergence" in proc.stdout
    return out


def test_run_log_is_consistent_with_the_robot(short_run: Path):
    """Every decoded /baornn/step: x_ee = f(q), error = ||x_ref - x_ee||, min = min(links)."""
    robot, world = default_world()
    rows = []
    with short_run.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, _channel, message, proto in reader.iter_decoded_messages(topics=["/baornn/step"]):
            rows.append((message.log_time, proto))
    assert len(rows) == 301
    t0 = rows[0][0]
    for k, (log_time, m) in enumerate(rows[::20]):
        q = np.array(m.q)
        poses, x_ee = robot.fk(q)
        np.testing.assert_allclose(m.x_ee, x_ee, atol=1e-12)
        assert m.error == pytest.approx(np.linalg.norm(np.array(m.x_ref) - x_ee), abs=1e-12)
        d = world.link_distances(poses[robot.collision_frames])
        np.testing.assert_allclose(m.link_distances, d, atol=1e-9)
        assert m.min_distance == pytest.approx(min(m.link_distances), abs=1e-15)
        assert log_time - t0 == round(k * 20 * 1e-3 * 1e9)
        assert np.all(q >= robot.lower) and np.all(q <= robot.upper)


def test_existing_output_needs_force(short_run: Path):
    """A second run onto the same file fails (exit 2, one line) and leaves the file intact."""
    before = short_run.read_bytes()
    line = one_line_error(
        baornn("run", "--traj", "circle", "--duration", "0.05", "--out", str(short_run), "--quiet")
    )
    assert str(short_run) in line and "--force" in line
    assert short_run.read_bytes() == before


def test_existing_output_is_refused_before_the_model_loads(short_run: Path, tmp_path: Path):
    """An existing --out is refused first: with a URDF that cannot load, the one line (and
    nothing else: no progress line, no warning) is the --out refusal, not the model error."""
    bad = write_file(tmp_path, "broken.urdf", "<robot name='x'><link")
    proc = baornn("run", "--traj", "circle", "--duration", "0.05", "--urdf", str(bad),
                  "--out", str(short_run))  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [one_line_error(proc)]
    assert "exists already" in proc.stderr and "sim" not in proc.stderr


def test_report_json_and_plot(short_run: Path, tmp_path: Path):
    """`report --format json` parses and names the run; `plot` writes a PNG."""
    proc = baornn("report", str(short_run), "--format", "json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["runs"][0]["steps"] == 301 and data["runs"][0]["status"] == "complete"
    png = tmp_path / "p.png"
    proc = baornn("plot", str(short_run), "-o", str(png))
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("make_args", "needle"),
    [
        (lambda tp: ["run", "--traj", "nosuchpath"], "nosuchpath"),
        (
            lambda tp: [
                "run",
                "--traj",
                str(write_file(tp, "t.yaml", "type: circle\nradius: -1\n")),
            ],
            "t.yaml",
        ),
        (
            lambda tp: [
                "run",
                "--traj",
                str(write_file(tp, "far.csv", "t,x,y,z\n0,0,0,3\n1,0,0,3\n")),
            ],
            "far.csv",
        ),
        (lambda tp: ["run", "--traj", "circle", "--lambda", "-1"], "lambda"),
        (lambda tp: ["run", "--traj", "circle", "--q0", "1,2"], "q0"),
        (lambda tp: ["run", "--traj", "circle", "--controller", "pid"], "controller"),
        (
            lambda tp: [
                "run",
                "--traj",
                "circle",
                "--urdf",
                str(write_file(tp, "r.urdf", "<robot")),
            ],
            "r.urdf",
        ),
        (
            lambda tp: [
                "run",
                "--traj",
                "circle",
                "--scene",
                str(write_file(tp, "s.yaml", "- box: {size: [1, 1]}\n")),
            ],
            "s.yaml",
        ),
        (
            lambda tp: [
                "run",
                "--traj",
                "circle",
                "--scene",
                str(
                    write_file(tp, "hit.yaml", "- sphere: {radius: 0.2}\n  position: [0, 0, 0.8]\n")
                ),
            ],
            "hit.yaml",
        ),
        (lambda tp: ["run", "--traj", "circle", "--dmin", "0.5"], "dmin"),
        (lambda tp: ["report", str(write_file(tp, "x.mcap", "not an mcap"))], "x.mcap"),
        (lambda tp: ["inspect", "--q", "0,0"], "--q"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path: Path, make_args, needle: str):
    """Each bad file or value: exit 2, one stderr line naming the file or field, no traceback."""
    line = one_line_error(baornn(*make_args(tmp_path), cwd=tmp_path))
    assert needle in line
    assert not list(tmp_path.glob("runs/*.mcap"))


def test_inspect_json_keys():
    """`inspect --json` has the documented keys; home flange at z = 1.306 m; distances match."""
    proc = baornn("inspect", "--json", "--geometry")
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    for key in (
        "joints",
        "links",
        "ee_link",
        "q",
        "ee_position",
        "link_poses",
        "link_distances",
        "min_distance",
        "obstacles",
        "link_hulls",
        "obstacle_hulls",
    ):
        assert key in info
    assert info["ee_position"] == pytest.approx([0, 0, 1.306], abs=1e-12)
    assert info["min_distance"] == pytest.approx(min(info["link_distances"].values()))
    assert len(info["joints"]) == 7 and info["joints"][1]["upper"] == pytest.approx(np.radians(120))


def test_inspect_third_party_urdf_with_package_paths():
    """A URDF with package:// OBJ meshes loads via --package-path, in an empty scene."""
    data = Path(__file__).parent / "data"
    urdf = data / "mypkg" / "urdf" / "arm.urdf"
    empty = data / "empty_scene.yaml"
    proc = baornn(
        "inspect", "--urdf", str(urdf), "--scene", str(empty), "--json", "--package-path", str(data)
    )
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["links"] and info["obstacles"] == [] and info["min_distance"] is None


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_mid_run_gives_valid_interrupted_log(tmp_path: Path, sig: int):
    """Ctrl-C or SIGTERM mid-run: exit 130 and a valid indexed log with status interrupted."""
    out = tmp_path / "int.mcap"
    proc = subprocess.Popen(  # 500,001 steps (~20 s): still running at the signal
        [*BAORNN, "run", "--traj", "circle", "--ts", "0.0001", "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_for_steps_on_disk(out, proc)  # the handlers are installed before the log opens
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    log = read_run(out)
    assert log.status == "interrupted"
    assert 0 < len(log.steps) < 500_001
    with out.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics.message_count > 0


def _wait_for_steps_on_disk(out: Path, proc: subprocess.Popen, flushes: int = 1) -> None:
    """Return once ``flushes`` writes of steps have reached ``out`` (its size grew that many
    times after the first step was readable); fail if the run ends or 60 s pass first."""
    deadline, seen, size = time.monotonic() + 60, 0, -1
    while seen < flushes:
        assert proc.poll() is None and time.monotonic() < deadline, "no steps on disk"
        now = out.stat().st_size if out.exists() else -1
        if now != size and now > 0 and (seen or read_run(out).steps.height > 0):
            seen, size = seen + 1, now
        time.sleep(0.01)


def test_sigkill_then_repair(tmp_path: Path):
    """A SIGKILLed run's torn log reads (truncated) and `repair` indexes exactly its steps;
    the last flush before the kill was at most about 1 s earlier (the file's own time), so
    at most about a second of steps is lost. (test_recording measures it on the writer's
    clock.)"""
    out = tmp_path / "killed.mcap"
    proc = subprocess.Popen(
        # 500,001 steps (~20 s): still running when it is killed.
        [*BAORNN, "run", "--traj", "circle", "--ts", "0.0001", "--out", str(out), "--quiet"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    _wait_for_steps_on_disk(out, proc, flushes=3)  # a few flushes: the periodic one runs
    t_kill = time.time()
    proc.kill()
    proc.wait(timeout=30)
    since_flush = t_kill - out.stat().st_mtime
    assert since_flush <= 1.0 + 0.5, since_flush  # the flush interval, plus scheduling slack
    torn = read_run(out)
    fixed = tmp_path / "fixed.mcap"
    proc2 = baornn("repair", str(out), "--out", str(fixed))
    assert proc2.returncode == 0, proc2.stderr
    log = read_run(fixed)
    assert log.status == "truncated" and torn.status == "truncated"
    assert len(log.steps) > 0 and log.steps.equals(torn.steps)  # every torn step, no more
    assert baornn("report", str(out)).returncode == 0  # the torn file reads too


def test_start_in_collision_is_an_error_even_without_the_constraint(tmp_path: Path):
    """An obstacle touching the arm at the start names the link, also with --no-dmin-constraint."""
    scene = write_file(tmp_path, "hit.yaml", "- sphere: {radius: 0.2}\n  position: [0, 0, 0.8]\n")
    line = one_line_error(
        baornn(
            "run",
            "--traj",
            "circle",
            "--lambda",
            "0",
            "--no-dmin-constraint",
            "--scene",
            str(scene),
            cwd=tmp_path,
        )
    )
    assert "hit.yaml" in line and "link_" in line and "collides" in line


@pytest.mark.parametrize("where", ["/proc/baornn-test/run.mcap", "FILE/run.mcap"])
def test_out_that_cannot_be_written_fails_before_the_run(tmp_path: Path, where: str):
    """--out under /proc or under a regular file is one line naming --out, exit 2, and
    nothing is run (no progress bar, no summary)."""
    (tmp_path / "FILE").write_text("not a directory\n")
    proc = baornn("run", "--traj", "circle", "--duration", "0.1", "--out", where, cwd=tmp_path)
    line = one_line_error(proc)
    assert line.startswith(f"error: command line: --out: {where}: cannot "), line
    assert proc.stdout == ""


def test_inspect_at_a_time_with_self_collision():
    """inspect --t S --self-collision: the JSON has the time and the self pairs; the tables
    list every pair with its distance; a negative --t is one line naming --t."""
    proc = baornn("inspect", "--t", "2", "--self-collision", "--json")
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["time"] == 2.0 and info["self_collision"] is True
    pairs = info["self_pairs"]
    assert pairs and len(info["self_distances"]) == len(pairs)
    text = baornn("inspect", "--self-collision").stdout
    assert f"self-collision pairs ({len(pairs)})" in text
    a, b = pairs[0]
    assert any(a in line and b in line for line in text.splitlines())
    assert "self-collision pairs" not in baornn("inspect").stdout
    assert one_line_error(baornn("inspect", "--t", "-1")).startswith("error: --t: -1.0 ")


def test_sweep_progress_keeps_the_run_name_and_eta_at_80_columns():
    """The sweep's progress display at 80 columns shows the last run's whole name and the
    bar's count and ETA (a long name wraps onto its own line, it is not cut)."""
    import io

    from rich.console import Console

    from baornn_cli.cli.sweep_cmd import sweep_progress_bar

    name = "circle-baornn-lambda0.0005-dmin0.02-iterations4-antennafromtrackingtrue-seed12"
    for width in (80, 120):
        console = Console(file=io.StringIO(), width=width, force_terminal=False)
        bar = sweep_progress_bar(console, auto_refresh=False)
        task = bar.add_task("sweep", total=50)
        bar.update(task, completed=13)
        bar.last = f"last run: {name} (complete)"
        for renderable in bar.get_renderables():
            console.print(renderable)
        text = console.file.getvalue()  # type: ignore[attr-defined]
        lines = text.splitlines()
        assert all(len(line) <= width for line in lines), text
        assert "13/50" in lines[0] and "ETA" in lines[0] and "…" not in text, text
        assert name in "".join(lines[1:]), text


@pytest.mark.parametrize("columns", ["80", "120"])
def test_every_help_reads_whole_at_80_and_120_columns(columns: str):
    """Each command's --help fits the width and shows no typer type labels (<list[Path]>,
    <float>, ...): every value has a metavar saying what it looks like."""
    import os

    env = {**os.environ, "COLUMNS": columns}
    commands = ["", "run", "report", "plot", "sweep", "inspect", "repair", "layout"]
    for command in commands:
        args = [*BAORNN, *command.split(), "--help"]
        proc = subprocess.run(args, capture_output=True, text=True, env=env, check=False)
        assert proc.returncode == 0, proc.stderr
        lines = proc.stdout.splitlines()
        assert all(len(line) <= int(columns) for line in lines), (command, proc.stdout)
        assert "<list" not in proc.stdout and "<float>" not in proc.stdout, proc.stdout
        assert "<int>" not in proc.stdout and "<str>" not in proc.stdout, proc.stdout


def test_run_progress_bar_fits_80_columns():
    """The run's progress bar at 80 columns keeps the path name, sim time, rate and ETA."""
    import io

    from rich.console import Console
    from rich.progress import Progress

    from baornn_cli.cli.run_cmd import progress_columns

    console = Console(file=io.StringIO(), width=80, force_terminal=False)
    bar = Progress(*progress_columns(), console=console, auto_refresh=False)
    task = bar.add_task("rectangle", total=50_000, sim=12.5, rate=41_000.0)
    bar.update(task, completed=12_500)
    console.print(bar.make_tasks_table(bar.tasks))
    (line,) = console.file.getvalue().splitlines()  # type: ignore[attr-defined]
    assert len(line) <= 80 and "…" not in line, line
    for part in ("rectangle", "sim  12.50 s", "41,000 steps/s", "ETA"):
        assert part in line, line
