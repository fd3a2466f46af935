"""The first hour with your own robot: a Panda-like gripper arm (tests/data/panda_like.urdf).

Default end effector and controlled joints, default start pose, the messages about start
poses, reach and scenes, the sampled workspace, and what the summary and ``inspect`` say.
"""

from __future__ import annotations

import io
import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import MemorySink
from conftest import baornn as run_baornn
from rich.console import Console

from baornn_cli.cli.render import inspection_tables, summary_table
from baornn_cli.errors import ConfigError
from baornn_cli.inputs.config import load_run_config
from baornn_cli.inputs.reach import check_workspace
from baornn_cli.inputs.resources import default_urdf
from baornn_cli.inputs.trajectory import waypoints
from baornn_cli.robot.loader import default_start, load_robot
from baornn_cli.robot.workspace import MARGIN_M, MARGIN_REL, Workspace, sample_workspace, workspace
from baornn_cli.sim.loop import Experiment, prepare, simulate

DATA = Path(__file__).parent / "data"
PANDA = DATA / "panda_like.urdf"
PANDA_CIRCLE = DATA / "panda_circle.yaml"
EMPTY = DATA / "empty_scene.yaml"
ARM = [f"panda_joint{i}" for i in range(1, 8)]


def panda_experiment(**overrides: object) -> Experiment:
    values: dict[str, object] = {
        "traj": str(PANDA_CIRCLE),
        "urdf": PANDA,
        "scene": EMPTY,
        "duration": 0.05,
    }
    values.update(overrides)
    return prepare(load_run_config(None, values))


def q0_error(q0: object, **overrides: object) -> str:
    with pytest.raises(ConfigError) as info:
        panda_experiment(q0=q0, **overrides)
    msg = str(info.value)
    assert "\n" not in msg and info.value.exit_code == 2
    return msg


def text_of(renderable: object) -> str:
    """The renderable as plain text, table rules removed and whitespace collapsed."""
    console = Console(file=io.StringIO(), width=300, record=True)
    console.print(renderable)
    return " ".join(console.export_text().replace("│", " ").split())


def baornn(*args: str) -> subprocess.CompletedProcess:
    return run_baornn(*args, env={"COLUMNS": "300"})  # long tmp paths on one line


# ---------------------------------------------------------------- end effector and joints


def test_gripper_arm_defaults_to_its_tool_frame_and_seven_joints() -> None:
    """Default ee of the Panda-like arm: the hand's tool frame (after the last revolute joint,
    down the fixed flange, hand and tcp joints), 7 controlled joints, fingers held at 0."""
    robot = load_robot(PANDA)
    assert robot.ee_link == "panda_hand_tcp"
    assert [j.name for j in robot.joints] == ARM
    assert robot.held == (("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0))
    assert robot.ee_reason.startswith("default: the link after panda_joint7, the last revolute")
    assert "panda_hand_tcp_joint" in robot.ee_reason
    assert robot.warnings == ()


def test_shipped_iiwa_keeps_its_flange_and_joints() -> None:
    """The shipped iiwa keeps the flange as end effector, its 7 joints and home at all zeros."""
    robot = load_robot()
    assert robot.ee_link == "flange" and robot.ee_frame == 8
    assert [j.name for j in robot.joints] == [f"joint_{i}" for i in range(1, 8)]
    np.testing.assert_array_equal(robot.home, np.zeros(7))
    assert "joint_7" in robot.ee_reason and "flange_joint" in robot.ee_reason
    assert robot.warnings == ()


def test_ee_on_a_finger_is_named_in_a_warning() -> None:
    """--ee-link on a finger puts its prismatic joint in the chain: a warning names the joint,
    the last revolute joint and the --ee-link that ends the chain at the hand."""
    exp = panda_experiment(ee_link="panda_leftfinger")
    assert [j.name for j in exp.robot.joints] == [*ARM, "panda_finger_joint1"]
    assert exp.robot.ee_reason.startswith("given (--ee-link")
    (line,) = [w for w in exp.warnings if "prismatic" in w]
    assert line.startswith(f"{PANDA}: end effector 'panda_leftfinger'")
    assert "prismatic joint panda_finger_joint1 after the last revolute joint panda_joint7" in line
    assert "--ee-link panda_hand_tcp" in line


# ---------------------------------------------------------------- start pose


def test_default_start_is_zero_inside_the_limits_else_mid_range() -> None:
    """0 where 0 is strictly inside the limits, the middle of the limits otherwise (also when 0
    is on a limit), 0 for continuous joints; one finite limit excluding 0: that limit."""
    inf = math.inf
    lower = np.array([-1.0, -3.0718, 0.0, -inf, 0.5, -2.0])
    upper = np.array([1.0, -0.0698, 0.04, inf, inf, 0.0])
    np.testing.assert_allclose(
        default_start(lower, upper), [0.0, -1.5708, 0.02, 0.0, 0.5, -1.0], atol=1e-12
    )
    robot = load_robot(PANDA)
    assert robot.home[3] == pytest.approx(-1.5708)
    assert np.all(np.delete(robot.home, 3) == 0.0)
    assert np.all((robot.home > robot.lower) & (robot.home < robot.upper))


def test_q0_outside_limits_names_option_joint_and_unit() -> None:
    """A --q0 value outside its limits: the option, the joint, its limits and the unit."""
    msg = q0_error("0,0,0,0.5,0,0,0")
    assert msg == (
        "command line: --q0: joint panda_joint4 = 0.5 rad is outside its limits "
        "[-3.0718, -0.0698] rad"
    )
    finger = q0_error("0,0,0,-1,0,0,0,0.5", ee_link="panda_leftfinger")
    assert "joint panda_finger_joint1 = 0.5 m is outside its limits [0, 0.04] m" in finger
    assert "degrees" not in q0_error("0,0,0,-2,0,0,0,5", ee_link="panda_leftfinger")  # in m


def test_q0_in_degrees_is_recognised(tmp_path: Path) -> None:
    """Integers above pi, or a revolute value above 2 pi: "looks like degrees; --q0 takes
    radians" with the conversion; a run file's key is named as q0."""
    msg = q0_error("0,30,0,-90,0,90,45")
    assert msg.startswith("command line: --q0: joint panda_joint2 = 30 rad is outside")
    assert msg.endswith("; 30 looks like degrees; --q0 takes radians (30° = 0.5236 rad)")
    assert "looks like degrees" in q0_error("0,0,0,-1.5,0,0,7.5")  # |7.5| > 2 pi
    assert "degrees" not in q0_error("0,0,0,-1.5,0,0,3.1")  # just outside: no hint
    run = tmp_path / "run.yaml"
    run.write_text(f"traj: {PANDA_CIRCLE}\nurdf: {PANDA}\nq0: [0, 0, 0, -90, 0, 90, 0]\n")
    with pytest.raises(ConfigError) as info:
        prepare(load_run_config(run, {}))
    assert str(info.value).startswith(f"{run}: q0: joint panda_joint4 = -90 rad")
    assert "looks like degrees; q0 takes radians" in str(info.value)


def test_q0_of_wrong_length_names_option_and_joints() -> None:
    """A --q0 of the wrong length names the option, the count and the controlled joints."""
    msg = q0_error("0,0")
    assert msg.startswith("command line: --q0: has 2 values, the robot has 7 controlled joints")
    assert "panda_joint7" in msg


def test_start_on_a_limit_is_a_warning() -> None:
    """A start on a joint limit runs, with a warning naming the option, joint, value, unit and
    limit; the default start pose of the Panda-like arm gives none."""
    exp = panda_experiment(q0="0,0,0,-0.0698,0,0,0")
    (line,) = [w for w in exp.warnings if "limit" in w]
    assert line.startswith("command line: --q0: panda_joint4 = -0.0698 rad on its upper limit")
    assert panda_experiment().warnings == ()


# ---------------------------------------------------------------- convergence


def test_panda_like_arm_converges_on_a_circle_in_front_with_defaults() -> None:
    """With the default options, the default end effector and start pose, the Panda-like arm
    converges on a circle in front of it within 3 mm in at most 5 s, inside its limits."""
    exp = panda_experiment(duration=5.0)
    assert exp.warnings == ()
    sink = MemorySink()
    result = simulate(exp, sink)
    stats = result.stats
    assert stats.converged and stats.settle_time <= 5.0
    assert stats.steady_max <= 0.003
    q = sink.column("q")
    assert np.all(q >= exp.robot.lower) and np.all(q <= exp.robot.upper)


# ---------------------------------------------------------------- reach


def test_point_outside_the_sampled_workspace_is_a_warning(tmp_path: Path) -> None:
    """A point within the link-offset bound but beyond the sampled reach: the run goes ahead
    with a warning naming the file, the first offending time and point and the sampled reach."""
    path = tmp_path / "far.csv"
    path.write_text("t,x,y,z\n0,0.45,0,0.45\n2,1.0,0,0.333\n4,0.45,0,0.45\n")
    exp = panda_experiment(traj=str(path), duration=4.0)
    assert np.linalg.norm([1.0, 0, 0]) < exp.robot.reach  # inside the necessary condition
    (line,) = exp.warnings
    assert line.startswith(f"{path}: path point [")
    ws = workspace(exp.robot)
    assert ws is not None
    t = float(line.split("at t = ")[1].split(" s")[0])
    x = exp.trajectory.sample(t)
    d = float(np.linalg.norm(x - ws.shoulder))
    assert d > ws.allowed(x[None])[0] + MARGIN_M + MARGIN_REL * ws.reach
    before = exp.trajectory.sample(t - 0.01)
    assert np.linalg.norm(before - ws.shoulder) <= ws.allowed(before[None])[0] + 0.0195
    assert f"beyond the arm's sampled reach of {ws.allowed(x[None])[0]:.3f} m" in line
    assert f"the farthest reaches {ws.reach:.3f} m" in line
    assert panda_experiment(traj=str(path), duration=1.0).warnings == ()  # the run stops before


def test_point_in_an_unvisited_region_is_a_warning() -> None:
    """A point inside the envelope whose voxel no sample reached is named as such."""
    occupied = np.ones((4, 4, 4), dtype=bool)
    occupied[1, 1, 1] = False
    ws = Workspace(
        shoulder=np.zeros(3),
        samples=1000,
        reach=2.0,
        envelope=np.full((24, 48), 2.0),
        origin=np.full(3, -2.0),
        voxel=1.0,
        occupied=occupied,
    )
    tr = waypoints([0.0, 1.0], [[0.5, 0.5, 0.5], [-0.5, -0.5, -0.5]], name="hole")
    line = check_workspace(tr, ws)
    assert line is not None
    assert line.startswith("hole: path point [-0.000, -0.000, -0.000] at t = 0.500 s")
    assert "no sampled end-effector position came within about 2.00 m" in line
    assert check_workspace(tr, ws, until=0.4) is None


def test_sampled_workspace_contains_reachable_points_and_is_cached(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Fresh random configurations never land outside the sampled workspace (no false
    warning); the iiwa's sampled reach meets its bound; the workspace is sampled once."""
    cache = tmp_path / "cache"
    monkeypatch.setenv("BAORNN_CACHE_DIR", str(cache))
    iiwa, panda = load_robot(), load_robot(PANDA)
    for robot in (iiwa, panda):
        ws = workspace(robot)
        assert ws is not None
        rng = np.random.default_rng(99)
        Q = rng.uniform(robot.lower, robot.upper, size=(20000, robot.n_joints))
        x = robot.fk_batch(Q)[1]
        d = np.linalg.norm(x - ws.shoulder, axis=1)
        assert np.all(d <= ws.allowed(x) + MARGIN_M) and np.all(ws.visited(x))
    ws = workspace(iiwa)
    assert ws is not None and ws.reach == pytest.approx(iiwa.reach, abs=2e-3)
    entries = sorted(cache.glob("workspace-*.pkl"))
    assert len(entries) == 2
    stamps = [e.stat().st_mtime_ns for e in entries]
    again = workspace(iiwa)
    assert [e.stat().st_mtime_ns for e in entries] == stamps  # read back, not resampled
    fresh = sample_workspace(iiwa)
    assert again is not None and fresh is not None
    np.testing.assert_array_equal(again.envelope, fresh.envelope)


@pytest.mark.parametrize("traj", ["circle", "rectangle", "figure8", "zigzag", "point"])
def test_shipped_paths_give_no_warning_on_the_iiwa(traj: str) -> None:
    """The shipped paths are inside the iiwa's sampled workspace: a default run warns nothing."""
    exp = prepare(load_run_config(None, {"traj": traj, "duration": 0.0}))
    assert exp.warnings == ()


# ---------------------------------------------------------------- scene


def test_default_scene_with_another_robot_is_a_warning() -> None:
    """--urdf without --scene: a warning that the iiwa's shipped default scene is used."""
    exp = prepare(load_run_config(None, {"traj": str(PANDA_CIRCLE), "urdf": PANDA}))
    (line,) = exp.warnings
    assert line.startswith("command line: --urdf: the run uses the shipped default scene")
    assert "(meshes/scenes/default.yaml)" in line and "--scene" in line
    shipped = prepare(load_run_config(None, {"traj": "circle", "urdf": default_urdf()}))
    assert shipped.warnings == ()  # the shipped iiwa named explicitly: its own scene


# ---------------------------------------------------------------- the run summary


def run_summary(exp: Experiment) -> str:
    result = simulate(exp, MemorySink())
    return text_of(summary_table(exp, result, Path("out.mcap")))


def test_summary_names_ee_joints_start_scene_and_converged_part() -> None:
    """The summary says which robot, end effector, joints, start pose and scene were used and
    why, and reports the error over the converged part with its time span."""
    text = run_summary(panda_experiment(duration=5.0))
    assert f"robot panda_like: {PANDA}" in text
    assert "end effector panda_hand_tcp (default: the link after panda_joint7" in text
    assert f"controlled joints 7: {', '.join(ARM)} (held: panda_finger_joint1 at 0" in text
    assert (
        "start pose [0, 0, 0, -1.571, 0, 0, 0] rad (default: 0 inside the limits, mid-range "
        "for panda_joint4)" in text
    )
    assert f"scene {EMPTY}: no obstacles" in text
    assert "path circle, 60 s; the run covers the first 5 s" in text
    assert "converged (3 mm) at t = " in text
    assert "RMS error after convergence " in text and " mm over t = " in text
    assert "2nd half" not in text
    exp = prepare(load_run_config(None, {"traj": "circle", "duration": 0.05, "q0": [0.0] * 7}))
    iiwa = run_summary(exp)
    assert "robot iiwa14: the shipped KUKA LBR iiwa 14 (meshes/iiwa14/iiwa14.urdf)" in iiwa
    assert "scene the shipped default scene (meshes/scenes/default.yaml): rock" in iiwa
    assert "start pose [0, 0, 0, 0, 0, 0, 0] rad, from command line: --q0" in iiwa


def test_summary_of_a_run_that_never_converged_says_so() -> None:
    """A run that ends outside the band: "did not converge (final error X mm)" and no
    after-convergence statistics ("none: no converged part")."""
    text = run_summary(panda_experiment(duration=0.2))
    assert "converged (3 mm) did not converge (final error " in text
    assert "RMS error after convergence none: no converged part" in text


def test_summary_says_the_reference_holds_its_end_point_past_the_path(tmp_path: Path) -> None:
    """--duration longer than the path: the summary says from when the reference holds its end
    point, and where that is."""
    path = tmp_path / "short.csv"
    path.write_text("t,x,y,z\n0,0.256,0,0.64\n0.1,0.3,0,0.6\n")
    text = run_summary(panda_experiment(traj=str(path), duration=0.3))
    assert (
        "path waypoints, 0.1 s; from t = 0.1 s to 0.3 s the reference holds its end point "
        "[0.300, 0.000, 0.600] m" in text
    )


# ---------------------------------------------------------------- inspect


def test_inspect_json_says_ee_reason_joints_scene_and_extents() -> None:
    """`inspect --json --urdf` names the default end effector and why, the controlled and held
    joints, the start pose, the scene used (the shipped default: also a warning on stderr)
    and each obstacle's world bounding box in m."""
    proc = baornn("inspect", "--urdf", str(PANDA), "--json")
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["ee_link"] == "panda_hand_tcp" and info["ee_reason"].startswith("default: ")
    assert info["controlled_joints"] == ARM
    assert [h["name"] for h in info["held_joints"]] == [
        "panda_finger_joint1",
        "panda_finger_joint2",
    ]
    assert info["start_pose"][3] == pytest.approx(-1.5708)
    assert info["scene"]["default"] is True
    assert info["scene"]["description"] == "the shipped default scene (meshes/scenes/default.yaml)"
    rock = info["obstacle_extents"]["rock"]
    np.testing.assert_allclose(rock["size"], np.subtract(rock["max"], rock["min"]))
    assert 0.1 < max(rock["size"]) < 0.2
    assert info["reach"]["sampled_m"] == pytest.approx(0.947, abs=0.01)
    assert proc.stderr.startswith(f"warning: --urdf {PANDA}: the scene is the shipped default")


def test_inspect_table_shows_scene_file_and_an_oversized_mesh(tmp_path: Path) -> None:
    """A scene file is named in the table; an obstacle in the wrong units shows its size."""
    scene = tmp_path / "duck.yaml"
    scene.write_text(
        "obstacles:\n  - name: duck\n    box: {size: [1.6, 0.5, 0.9]}\n"
        "    position: [1.5, 0, 0.5]\n"
    )
    proc = baornn("inspect", "--urdf", str(PANDA), "--scene", str(scene))
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    text = " ".join(proc.stdout.split())
    assert f"scene: {scene}" in text
    assert "duck │ box │ 1.500, 0.000, 0.500 │ 1.600, 0.500, 0.900" in text
    assert "end effector panda_hand_tcp at (0.2561, 0.0000, 0.6435) m: default:" in text
    assert "distance [m]" in text  # not eaten as markup


def test_inspect_tables_of_the_default_iiwa() -> None:
    """`inspect` on the defaults: the shipped robot and scene named, the flange and 7 joints."""
    from baornn_cli.sim.inspection import inspect_model

    info = inspect_model(None, None)
    assert info["ee_link"] == "flange" and info["controlled_joints"] == [
        f"joint_{i}" for i in range(1, 8)
    ]
    assert info["warnings"] == [] and info["held_joints"] == []
    text = text_of(inspection_tables(info)[0])
    assert text == "robot iiwa14: the shipped KUKA LBR iiwa 14 (meshes/iiwa14/iiwa14.urdf)"
    assert os.path.basename(info["scene"]["path"]) == "default.yaml"


def test_inspect_tables_fold_long_names_at_80_columns() -> None:
    """At 80 columns a UR5's joint names (``shoulder_pan_joint``) are folded onto two lines,
    not cut with an ellipsis: every character is printed, in order, in the name column."""
    from baornn_cli.sim.inspection import inspect_model

    info = inspect_model(DATA / "ur5_like.urdf", DATA / "empty_scene.yaml", ee_link="tool0")
    console = Console(file=io.StringIO(), width=80, record=True)
    for renderable in inspection_tables(info):
        console.print(renderable)
    text = console.export_text()
    assert "…" not in text
    rows = [line.split("│")[1].strip() for line in text.splitlines() if line.startswith("│")]
    names = "".join(rows)  # the name column's pieces, row after row
    for joint in ("shoulder_pan_joint", "shoulder_lift_joint", "wrist_3_joint"):
        assert joint in names


def test_summary_header_names_lambda_only_for_a_controller_that_reads_it() -> None:
    """The run summary's title shows Lambda for BAORNN, not for qp (which ignores it)."""
    assert "· Lambda 0.005 ·" in run_summary(panda_experiment(duration=0.0))
    qp = run_summary(panda_experiment(duration=0.0, controller="qp"))
    assert "· qp · d_min 0.02 m ·" in qp and "Lambda" not in qp.split("robot")[0]


def test_summary_has_no_max_error_after_convergence() -> None:
    """The summary gives the RMS after convergence, not the max (≤ the 3 mm band by
    definition: it would read the same for every run)."""
    text = run_summary(panda_experiment(duration=5.0))
    assert "RMS error after convergence" in text and "max error after convergence" not in text
