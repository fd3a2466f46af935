"""An oriented run's report, plot and command-line errors (and that position-only runs show
none of it)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from test_cli import baornn, one_line_error

from baornn_cli.analysis.plots.figure import figure_runs
from baornn_cli.analysis.plots.orientation import ORIENTATION_TITLE
from baornn_cli.analysis.report import render_report
from baornn_cli.inputs.config import load_run_config
from baornn_cli.runlog.reader import read_run
from baornn_cli.sim.loop import prepare
from baornn_cli.sim.runner import record_run
from tests.conftest import CIRCLE_YAML, TOOL_DOWN_YAML, write_file


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A 3 s tool-down circle from a tool-down start, and the same position-only."""
    d = tmp_path_factory.mktemp("oriented")
    out = []
    for name, text in (("down", CIRCLE_YAML + TOOL_DOWN_YAML), ("free", CIRCLE_YAML)):
        traj = write_file(d, f"{name}.yaml", text)
        values = {"traj": str(traj), "lambda": 0.005, "duration": 3.0,
                  "q0": "1.03,0.63,0.38,-1.16,-0.22,1.39,-1.76"}  # fmt: skip
        record_run(prepare(load_run_config(None, values)), d / f"{name}.mcap", command_line=["b"])
        out.append(d / f"{name}.mcap")
    return out[0], out[1]


def test_report_has_orientation_statistics_in_degrees(runs: tuple[Path, Path]) -> None:
    """The JSON report's orientation keys equal statistics of the logged orientation_error (in
    degrees) over all steps and from t_converge_s on; a position-only run has them null."""
    doc = json.loads(render_report(list(runs), "json"))
    down, free = doc["runs"]
    o = np.degrees(read_run(runs[0]).steps["orientation_error"].to_numpy())
    t = read_run(runs[0]).steps["t"].to_numpy()
    assert down["settle_tol_deg"] == 1.0
    assert down["orientation_error_rms_deg"] == pytest.approx(math.sqrt(np.mean(o**2)))
    assert down["orientation_error_max_deg"] == pytest.approx(o.max())
    settled = o[t >= down["t_converge_s"]]
    assert down["settled_orientation_error_rms_deg"] == pytest.approx(
        math.sqrt(np.mean(settled**2))
    )
    assert down["settled_orientation_error_max_deg"] <= 1.0
    assert all(v is None for k, v in free.items() if "orientation" in k or k == "settle_tol_deg")
    assert "Orientation error" in render_report([runs[0]])
    assert "Orientation error" not in render_report([runs[1]])


def test_convergence_needs_the_orientation_band(runs: tuple[Path, Path]) -> None:
    """A band the orientation never enters leaves the run unconverged; the position-only run's
    convergence does not depend on it."""
    tight = json.loads(render_report(list(runs), "json", settle_tol_deg=1e-6))["runs"]
    loose = json.loads(render_report(list(runs), "json"))["runs"]
    assert loose[0]["t_converge_s"] is not None and tight[0]["t_converge_s"] is None
    assert tight[1]["t_converge_s"] == loose[1]["t_converge_s"]


def test_plot_has_an_orientation_panel_only_for_oriented_runs(runs: tuple[Path, Path]) -> None:
    """Panel (f) shows the orientation error of an oriented run; position-only keeps six."""
    for path, want in ((runs[0], True), (runs[1], False)):
        fig = figure_runs([read_run(path)], ["run"], size=(7.16, 4.0))
        titles = [ax.get_title() for ax in fig.axes]
        assert (ORIENTATION_TITLE in titles) == want


def test_log_and_tf_carry_the_reference_frame_only_when_oriented(runs: tuple[Path, Path]) -> None:
    """Oriented: unit quaternions in fields 17 and 18 and a /tf frame 'reference'; position-only:
    none of the three step fields and no such frame."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    def frames(path: Path) -> set[str]:
        with open(path, "rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            return {
                tr.child_frame_id
                for _, ch, _, msg in reader.iter_decoded_messages(topics=["/tf"])
                for tr in msg.transforms
            }

    s = read_run(runs[0]).steps
    q = np.array(s["x_ee_quat"].to_list())
    assert q.shape == (len(s), 4) and np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert "reference" in frames(runs[0]) and "reference" not in frames(runs[1])
    free = read_run(runs[1]).steps
    assert free["x_ref_quat"].list.len().max() == 0 and free["orientation_error"].is_nan().all()


@pytest.mark.parametrize(
    ("text", "args", "needle"),
    [
        (
            CIRCLE_YAML + "orientation: {quaternion: [1, 0, 0, 0.3]}\n",
            (),
            "orientation.quaternion: norm",
        ),
        (
            CIRCLE_YAML + "orientation: {axis: [0, 0, 0], toward: [0, 0, -1]}\n",
            (),
            "orientation.axis: zero",
        ),
        (
            "type: waypoints\ntimes: [0, 1]\npoints: [[0.2, 0.6, 0.5], [0.2, 0.6, 0.5]]\n"
            "orientations: [{rpy: [0, 0, 0]}]\n",
            (),
            "orientations: orientation on only some waypoints",
        ),
        (
            CIRCLE_YAML + TOOL_DOWN_YAML,
            ("--orientation-weight", "0"),
            "--orientation-weight: 0.0 out of range",
        ),
        (
            CIRCLE_YAML + TOOL_DOWN_YAML,
            ("--orientation-weight", "nan"),
            "--orientation-weight: non-finite",
        ),
    ],
)
def test_bad_orientation_input_is_one_line_exit_2(
    tmp_path: Path, text: str, args: tuple[str, ...], needle: str
) -> None:
    """Bad orientation input: one line naming the file and field (or the flag), exit 2."""
    traj = write_file(tmp_path, "t.yaml", text)
    line = one_line_error(baornn("run", "--traj", str(traj), *args, "-o", str(tmp_path / "r.mcap")))
    assert needle in line
    assert not (tmp_path / "r.mcap").exists()


@pytest.mark.parametrize("value", ["0", "-1", "nan"])
def test_bad_settle_tol_deg_is_one_line_exit_2(runs: tuple[Path, Path], value: str) -> None:
    """--settle-tol-deg <= 0 or NaN: one line naming the option, exit 2."""
    line = one_line_error(baornn("report", str(runs[0]), "--settle-tol-deg", value))
    assert "--settle-tol-deg" in line
