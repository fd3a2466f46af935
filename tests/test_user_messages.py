"""Messages for the first hour with your own robot: units, help, output names."""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import baornn, one_line_error, short_experiment

from baornn_cli.control.registry import GAIN_NAMES
from baornn_cli.errors import InfeasibleError
from baornn_cli.inputs.config import RUN_DEFAULTS, load_run_config
from baornn_cli.inputs.resources import builtin_trajectories, default_scene, default_urdf
from baornn_cli.sim.loop import prepare
from baornn_cli.sim.runner import default_output

DATA = Path(__file__).parent / "data"


def test_dmin_typed_in_mm_names_the_option_unit_and_likely_value(tmp_path: Path) -> None:
    """`--dmin 20` with the start 0.21 m from the rock is reported as the option's fault, in
    metres, with the likely slip (20 mm = 0.02 m), not as a scene-file problem."""
    line = one_line_error(baornn("run", "--traj", "circle", "--dmin", "20", cwd=tmp_path))
    assert line.startswith("error: command line: --dmin: 20 m is larger than the arm's reach"), line
    assert "dmin is in metres, did you mean 20 mm = 0.02 m?" in line
    assert "allowed: dmin < 0.2" in line
    run = tmp_path / "exp.yaml"
    run.write_text("traj: circle\ndmin: 20\n")
    with pytest.raises(InfeasibleError, match=rf"^{re.escape(str(run))}: dmin: 20 m is larger"):
        prepare(load_run_config(run, {}))


def test_dmin_too_large_for_the_start_names_the_option() -> None:
    """A plausible dmin the start does not satisfy names --dmin, its unit and the bound."""
    with pytest.raises(InfeasibleError) as info:
        short_experiment(dmin=0.5)
    msg = str(info.value)
    assert msg.startswith("command line: --dmin: 0.5 m is more than the start's clearance: link")
    assert re.search(r"allowed: dmin < 0\.\d{4} m; or move the obstacle, or set --q0", msg), msg


def test_dmin_slip_far_from_obstacles_is_a_warning() -> None:
    """With no obstacle near, dmin = 20 m does not stop the run but is warned about."""
    exp = short_experiment(dmin=20.0, scene=DATA / "empty_scene.yaml", duration=0.0)
    assert exp.warnings == (
        "command line: --dmin: 20 m is larger than the arm's reach (1.149 m): dmin is in "
        "metres, did you mean 20 mm = 0.02 m?",
    )


@pytest.mark.parametrize("ts", [1.0, 1e-6])
def test_ts_outside_the_design_range_warns_in_seconds(ts: float) -> None:
    """Ts = 1 s (1 ms typed as 1) or 1 µs runs, with a warning that names --ts and its unit."""
    (warning,) = short_experiment(ts=ts, duration=0.0).warnings
    assert warning.startswith(f"command line: --ts: Ts = {ts:g} s is outside 1e-05 to 0.05 s")
    assert warning.endswith("Ts is in seconds: 1 ms = 0.001")


def test_the_defaults_give_no_warning() -> None:
    """The shipped defaults (Ts = 1 ms, dmin = 0.02 m, a duration within the path) warn of
    nothing."""
    assert short_experiment().warnings == ()


def test_duration_past_the_path_warns_and_the_reference_holds_its_end() -> None:
    """A duration longer than the path runs, with a warning that says what happens after the
    path's end (the reference holds the end point, as the help says)."""
    exp = short_experiment(duration=60.0, ts=0.01)
    (warning,) = exp.warnings
    assert warning.startswith(
        "command line: --duration: 60 s is longer than the path (circle: 50 s); after t = 50 s "
        "the reference holds the path's end point ["
    )
    assert warning.endswith("for the remaining 10 s")
    end = exp.trajectory.sample(50.0)
    np.testing.assert_array_equal(exp.trajectory.sample(np.array([55.0, 60.0])), [end, end])


def test_run_prints_the_warnings_and_goes_ahead(tmp_path: Path) -> None:
    """`baornn run --ts 1 --duration 60` completes (exit 0) and prints both warnings on stderr."""
    proc = baornn(
        "run", "--traj", "circle", "--ts", "1", "--duration", "60", "-q", "-o", str(tmp_path / "r")
    )
    assert proc.returncode == 0, proc.stderr
    warnings = [line for line in proc.stderr.splitlines() if line.startswith("warning: ")]
    assert [w.split(": ")[1:3] for w in warnings] == [
        ["command line", "--ts"],
        ["command line", "--duration"],
    ]


def test_default_output_names_robot_and_scene_unless_shipped() -> None:
    """The default log name adds the URDF and scene stems when they are not the shipped ones,
    so runs of a second robot or scene do not collide with the iiwa's; the iiwa's stay put."""
    exp = short_experiment()
    assert default_output(exp) == Path("runs/circle-lambda0.005-seed0.mcap")

    def named(**changes: object) -> Path:
        config = dataclasses.replace(exp.config, **changes)  # type: ignore[arg-type]
        return default_output(dataclasses.replace(exp, config=config))

    shipped = named(urdf=default_urdf(), scene=default_scene())
    assert shipped == Path("runs/circle-lambda0.005-seed0.mcap")
    assert named(urdf=Path("robots/ur5 e.urdf")) == Path("runs/circle-ur5_e-lambda0.005-seed0.mcap")
    assert named(urdf=Path("ur5.urdf"), scene=Path("scenes/table.yaml"), controller="qp") == Path(
        "runs/circle-ur5-table-qp-lambda0.005-seed0.mcap"
    )


@pytest.mark.parametrize(
    "spec",
    [
        "examples/greedy_baornn.py:GreedyBaornn",
        str(Path("examples/greedy_baornn.py").resolve()) + ":GreedyBaornn",
        "my_plugins.greedy:GreedyBaornn",
    ],
)
def test_default_output_names_a_plugin_class_by_its_class(spec: str) -> None:
    """A ``FILE.py:CLASS`` or ``MODULE:CLASS`` controller is named by its class in the
    default log name, not by the mangled spec (``examples_greedy_baornn.py_GreedyBaornn``)."""
    exp = short_experiment()
    config = dataclasses.replace(exp.config, controller=spec)
    out = default_output(dataclasses.replace(exp, config=config))
    assert out == Path("runs/circle-GreedyBaornn-lambda0.005-seed0.mcap")


def _help_entries(text: str) -> dict[str, str]:
    """Option -> its help text (one line), from click's help layout."""
    entries: dict[str, str] = {}
    key = ""
    for line in text.splitlines():
        m = re.match(r"^  (-\w, )?(--[\w-]+)", line)
        if m:
            key = m.group(2)
            entries[key] = line[m.end() :]
        elif key and line.startswith("    "):  # a word broken at its hyphen joins up again
            entries[key] += ("" if entries[key].endswith("-") else " ") + line.strip()
    return {k: " ".join(v.split()) for k, v in entries.items()}


def test_help_is_complete_and_not_cut_off() -> None:
    """`baornn --help` shows each command's description whole (no '...'); `run --help` marks
    --traj required unless --config sets it, lists every built-in trajectory and every
    baseline's gain names, and shows the default of each option from config.py."""
    env = {**os.environ, "COLUMNS": "80"}

    def helptext(*args: str) -> str:
        cmd = [sys.executable, "-m", "baornn_cli", *args, "--help"]
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
        assert proc.returncode == 0, proc.stderr
        return proc.stdout

    top = helptext()
    commands = top.split("Commands:")[1].splitlines()[1:]
    assert len([c for c in commands if c.strip()]) >= 7
    assert not any("..." in c or "…" in c for c in commands), commands
    run = _help_entries(helptext("run"))
    assert "[required unless --config sets traj]" in run["--traj"]
    for name in builtin_trajectories():
        assert name in run["--traj"]
    for controller, gains in GAIN_NAMES.items():
        assert controller in run["--gain"]
        for gain in gains:
            assert gain in run["--gain"]
    for key in ("lambda", "dmin", "beta", "c1", "c2", "ts", "seed", "iterations", "controller"):
        assert f"[default: {RUN_DEFAULTS[key]}]" in run["--" + key], run["--" + key]
    undocumented = [k for k, v in run.items() if "default" not in v and "required" not in v]
    assert undocumented == ["--config", "--force", "--quiet", "--help"], undocumented


@pytest.mark.parametrize(("lam", "side"), [(5.0, "far above"), (1e-7, "far below")])
def test_lambda_far_from_the_tracking_scale_warns(lam: float, side: str) -> None:
    """--lambda 5 (0.005 typed in thousandths) or 1e-7: the run goes ahead with a warning
    naming --lambda, the allowed range and the penalty at 0.1 m (Lambda / 0.1 for beta = 1);
    the paper's 0.002 does not warn, nor does 5 for qp, which does not read Lambda."""
    (warning,) = short_experiment(**{"lambda": lam}, duration=0.0).warnings
    assert warning.startswith(f"command line: --lambda: Lambda = {lam:g} is outside 1e-05 to 1:")
    assert f"at d = 0.1 m is {lam / 0.1:.3g} m, {side} the tracking error" in warning
    assert short_experiment(**{"lambda": 0.002}, duration=0.0).warnings == ()
    assert short_experiment(**{"lambda": lam, "controller": "qp"}, duration=0.0).warnings == ()
