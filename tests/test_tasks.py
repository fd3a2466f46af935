"""Tasks and the orientation term of the objective: angles, references and the file forms."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from baornn_cli.control.objective import ObjectiveParams
from baornn_cli.control.oriented import OrientedObjective, make_objective
from baornn_cli.control.tasks import Task, axis_angle, rotation_angle
from baornn_cli.errors import ConfigError, TrajectoryError
from baornn_cli.geometry.engines import make_engine
from baornn_cli.inputs.resources import default_scene
from baornn_cli.inputs.scene import load_scene
from baornn_cli.inputs.trajectory import load_trajectory
from baornn_cli.robot.loader import load_robot
from tests.conftest import write_file

CIRCLE = """type: circle
center: [0.0, 0.6, 0.5]
axis_a: [1, 0, 0]
axis_b: [0, 0, 1]
radius: 0.2
duration: 50.0
"""


def _flat(R: Rotation) -> tuple[float, ...]:
    return tuple(R.as_matrix().ravel().tolist())


def test_rotation_angle_matches_scipy_magnitude_even_near_zero() -> None:
    """theta(R_a, R_b) is the magnitude of R_a^T R_b (scipy), to 1e-12 rad, from 1e-9 rad to pi."""
    rng = np.random.default_rng(1)
    for angle in (1e-9, 1e-6, 0.01, 1.0, 3.0, math.pi):
        a = Rotation.random(random_state=rng)
        axis = rng.normal(size=3)
        b = a * Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle)
        assert rotation_angle(_flat(a), _flat(b)) == pytest.approx(angle, abs=1e-12)
        assert (a.inv() * b).magnitude() == pytest.approx(angle, abs=1e-9)


def test_axis_angle_leaves_the_spin_about_the_axis_free() -> None:
    """Spinning a frame about its own z axis does not change the axis error; tilting does."""
    down = Rotation.from_euler("xyz", [math.pi, 0, 0])
    for spin in (0.0, 0.7, 2.5):
        R = down * Rotation.from_euler("z", spin)
        assert axis_angle(_flat(R), (0, 0, 1), (0, 0, -1)) == pytest.approx(0.0, abs=1e-7)
        assert rotation_angle(_flat(down), _flat(R)) == pytest.approx(spin, abs=1e-9)
    tilted = down * Rotation.from_euler("x", 0.3)
    assert axis_angle(_flat(tilted), (0, 0, 1), (0, 0, -1)) == pytest.approx(0.3, abs=1e-9)


def test_constant_and_axis_forms_parse(tmp_path: Path) -> None:
    """rpy and quaternion give the same constant reference; the axis form keeps its axis."""
    rpy = load_trajectory(
        write_file(tmp_path, "a.yaml", CIRCLE + "orientation: {rpy: [3.14159265358979, 0, 0]}\n")
    )
    quat = load_trajectory(
        write_file(tmp_path, "b.yaml", CIRCLE + "orientation: {quaternion: [1, 0, 0, 0]}\n")
    )
    assert rpy.orientation is not None and quat.orientation is not None
    assert np.allclose(
        rpy.orientation.matrices(np.array([3.0])), quat.orientation.matrices(np.array([3.0]))
    )
    ax = load_trajectory(
        write_file(
            tmp_path, "c.yaml", CIRCLE + "orientation: {axis: [0, 0, 2], toward: [0, 0, -1]}\n"
        )
    )
    assert ax.orientation is not None and ax.orientation.kind == "axis"
    assert np.allclose(ax.orientation.axis, [0, 0, 1])
    assert load_trajectory(write_file(tmp_path, "d.yaml", CIRCLE)).orientation is None


@pytest.mark.parametrize(
    ("text", "field"),
    [
        (CIRCLE + "orientation: {quaternion: [1, 0, 0, 0.5]}\n", "orientation.quaternion: norm"),
        (
            CIRCLE + "orientation: {axis: [0, 0, 0], toward: [0, 0, -1]}\n",
            "orientation.axis: zero-length",
        ),
        (
            CIRCLE + "orientation: {rpy: [0, 0, 0], quaternion: [0, 0, 0, 1]}\n",
            "orientation: give rpy or",
        ),
        (
            "type: waypoints\ntimes: [0, 1]\npoints: [[0.3, 0.5, 0.5], [0.3, 0.5, 0.6]]\n"
            "orientations: [{rpy: [0, 0, 0]}, null]\n",
            "orientations[1]: orientation on only some waypoints",
        ),
    ],
)
def test_bad_orientation_names_file_and_field(tmp_path: Path, text: str, field: str) -> None:
    """A non-unit quaternion, a zero axis, both forms, a missing waypoint orientation: one line."""
    path = write_file(tmp_path, "bad.yaml", text)
    with pytest.raises(TrajectoryError) as err:
        load_trajectory(path)
    assert str(err.value).startswith(f"{path}: {field}")
    assert "\n" not in str(err.value)


def test_csv_orientation_columns(tmp_path: Path) -> None:
    """qx,qy,qz,qw and roll,pitch,yaw columns give the same slerp; a blank cell is an error."""
    q = write_file(
        tmp_path,
        "q.csv",
        "t,x,y,z,qx,qy,qz,qw\n0,0.3,0.5,0.5,1,0,0,0\n2,0.3,0.5,0.5,0.7071067811865476,0,0,0.7071067811865476\n",
    )
    e = write_file(
        tmp_path,
        "e.csv",
        "t,x,y,z,roll,pitch,yaw\n0,0.3,0.5,0.5,3.141592653589793,0,0\n2,0.3,0.5,0.5,1.5707963267948966,0,0\n",
    )
    tq, te = load_trajectory(q).orientation, load_trajectory(e).orientation
    assert tq is not None and te is not None
    t = np.linspace(0, 2, 5)
    assert np.allclose(tq.matrices(t), te.matrices(t), atol=1e-12)
    blank = write_file(
        tmp_path, "b.csv", "t,x,y,z,qx,qy,qz,qw\n0,0.3,0.5,0.5,1,0,0,0\n2,0.3,0.5,0.5,,,,\n"
    )
    with pytest.raises(TrajectoryError, match=r"b.csv: line 3: qx: orientation on only some"):
        load_trajectory(blank)


def test_task_weight_must_be_finite_positive(tmp_path: Path) -> None:
    """orientation_weight <= 0 or NaN is rejected by the task."""
    traj = load_trajectory(write_file(tmp_path, "a.yaml", CIRCLE))
    for w in (0.0, -1.0, math.nan):
        with pytest.raises(ConfigError, match="orientation_weight"):
            Task(traj, orientation_weight=w)


def test_oriented_objective_adds_weighted_angle(tmp_path: Path) -> None:
    """g = ||x_ref - f(q)|| + w_o theta + penalty, theta against the reference set for the step."""
    traj = load_trajectory(
        write_file(tmp_path, "a.yaml", CIRCLE + "orientation: {rpy: [3.14159265358979, 0, 0]}\n")
    )
    robot = load_robot()
    engine = make_engine("coal", robot, load_scene(default_scene()))
    params = ObjectiveParams(0.005, 1.0, 0.02, True)
    pos_only = make_objective(engine, params, (Task(load_trajectory("circle")),))
    obj = make_objective(engine, params, (Task(traj, orientation_weight=0.1),))
    assert isinstance(obj, OrientedObjective) and not isinstance(pos_only, OrientedObjective)
    q = np.array([0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.0])
    s, s0 = obj.state(q), pos_only.state(q)
    assert s.x_ee == s0.x_ee and s.penalty == s0.penalty
    R = robot.chain.fk(q)[robot.ee_frame, :3, :3]
    want = (Rotation.from_euler("xyz", [math.pi, 0, 0]).inv() * Rotation.from_matrix(R)).magnitude()
    x = [0.0, 0.6, 0.5]
    assert obj.orientation_error(s) == pytest.approx(want, abs=1e-9)
    assert obj.value(s, x) == pytest.approx(pos_only.value(s0, x) + 0.1 * want, abs=1e-12)
    obj.set_orientation(tuple(R.ravel().tolist()))
    assert obj.orientation_error(s) == pytest.approx(0.0, abs=1e-7)
