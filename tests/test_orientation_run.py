"""Runs with an orientation task, checked against references that are not the project's:
yourdfpy's forward kinematics from the logged ``q``, pinocchio's Jacobian, finite differences
and python-fcl's distances."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from scipy.spatial.transform import Rotation, Slerp

from baornn_cli.control.oriented import OrientedObjective, make_objective
from baornn_cli.control.tasks import Task, rotation_angle
from baornn_cli.inputs.config import load_run_config
from baornn_cli.inputs.orientation import axis_path, constant_path
from baornn_cli.inputs.resources import default_urdf
from baornn_cli.runlog.reader import read_run
from baornn_cli.sim.loop import prepare
from baornn_cli.sim.runner import record_run
from tests.conftest import CIRCLE_YAML, TOOL_DOWN_YAML, default_world, write_file

DOWN = Rotation.from_euler("xyz", [math.pi, 0, 0])
#: Tool down near the circle's start, 2 mm and 20 degrees of spin away from the reference.
Q0 = "1.03,0.63,0.38,-1.16,-0.22,1.39,-1.41"


@cache
def _urdf() -> yourdfpy.URDF:
    return yourdfpy.URDF.load(
        str(default_urdf()), load_meshes=False, build_collision_scene_graph=False
    )


def _yourdfpy_poses(q: np.ndarray, links: list[str]) -> np.ndarray:
    """World poses of ``links`` at ``q`` by yourdfpy (the reference FK), shape (N, 4, 4)."""
    urdf = _urdf()
    urdf.update_cfg(dict(zip(urdf.actuated_joint_names, q.tolist(), strict=True)))
    return np.array([urdf.get_transform(link) for link in links])


def _record(tmp_path: Path, traj: Path, **values: object) -> Path:
    out = tmp_path / "run.mcap"
    config = load_run_config(None, {"traj": str(traj), "lambda": 0.005, **values})
    record_run(prepare(config), out, command_line=["baornn"])
    return out


def test_angular_jacobian_matches_finite_differences_and_pinocchio() -> None:
    """The end effector's angular Jacobian equals log(R(q + h e_i) R(q)^T) / h (h = 1e-7) and
    pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian, on 10 random configurations."""
    exp = prepare(load_run_config(None, {"traj": "circle", "duration": 0.0}))
    engine, robot = exp.engine, exp.robot
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(robot.lower, robot.upper) * 0.9
        J = engine.ee_angular_jacobian(q)
        R0 = robot.chain.fk(q)[robot.ee_frame, :3, :3]
        fd = np.zeros_like(J)
        for i in range(len(q)):
            dq = q.copy()
            dq[i] += 1e-7
            R1 = robot.chain.fk(dq)[robot.ee_frame, :3, :3]
            fd[:, i] = Rotation.from_matrix(R1 @ R0.T).as_rotvec() / 1e-7
        assert np.allclose(J, fd, atol=1e-6)
        data = engine.model.createData()
        ref = pin.computeFrameJacobian(engine.model, data, q, engine._ee, pin.LOCAL_WORLD_ALIGNED)
        assert np.allclose(J, ref[3:], atol=1e-12)


def test_tool_down_circle_converges_and_holds_pose_recomputed_with_yourdfpy(tmp_path: Path) -> None:
    """The paper's circle with the tool's z axis down (constant rpy [pi, 0, 0]) on the iiwa and
    the rock: converged within 10 s, then <= 1 mm RMS position and <= 1 degree RMS orientation,
    and never below d_min; errors from yourdfpy's FK of the logged q, distances by python-fcl."""
    traj = write_file(tmp_path, "circle-down.yaml", CIRCLE_YAML + TOOL_DOWN_YAML)
    log = read_run(_record(tmp_path, traj, duration=14.0, q0=Q0))
    s = log.steps
    t = s["t"].to_numpy()
    q = np.array(s["q"].to_list())
    x_ref = np.array(s["x_ref"].to_list())
    after = np.flatnonzero(t >= 10.0)[::10]
    T = np.array([_yourdfpy_poses(q[k], ["flange"])[0] for k in after])
    pos = np.linalg.norm(T[:, :3, 3] - x_ref[after], axis=1)
    ori = (DOWN.inv() * Rotation.from_matrix(T[:, :3, :3])).magnitude()
    assert math.sqrt(np.mean(pos**2)) <= 1e-3
    assert math.degrees(math.sqrt(np.mean(ori**2))) <= 1.0
    robot, world = default_world()
    links = [link.name for link in robot.collision_links]
    every = np.arange(0, len(t), 20)
    d = [world.min_distance(_yourdfpy_poses(q[k], links))[0] for k in every]
    assert min(d) > 0.02
    logged = np.degrees(s["orientation_error"].to_numpy())
    settled = np.flatnonzero((s["error"].to_numpy() > 3e-3) | (logged > 1.0))
    assert len(settled) and t[settled[-1] + 1] <= 10.0  # converged (3 mm, 1 degree) by 10 s


def test_waypoint_orientation_turns_90_degrees_by_slerp(tmp_path: Path) -> None:
    """A point held still while the tool turns 90 degrees about the world y axis between 2 s and
    12 s: the logged reference is scipy's slerp of the two waypoint orientations, and the arm
    (yourdfpy FK of the logged q) follows it within 2 degrees RMS while it turns."""
    start = DOWN
    end = Rotation.from_euler("y", math.pi / 2) * DOWN
    qs, qe = start.as_quat().tolist(), end.as_quat().tolist()
    text = (
        "type: waypoints\ntimes: [0, 2, 12, 14]\n"
        "points: [[0.2, 0.6, 0.5], [0.2, 0.6, 0.5], [0.2, 0.6, 0.5], [0.2, 0.6, 0.5]]\n"
        f"orientations: [{{quaternion: {qs}}}, {{quaternion: {qs}}}, {{quaternion: {qe}}},"
        f" {{quaternion: {qe}}}]\n"
    )
    traj = write_file(tmp_path, "turn.yaml", text)
    s = read_run(_record(tmp_path, traj, q0="1.03,0.63,0.38,-1.16,-0.22,1.39,-1.76")).steps
    t = s["t"].to_numpy()
    slerp = Slerp([2.0, 12.0], Rotation.from_quat([qs, qe]))
    turning = np.flatnonzero((t >= 2.0) & (t <= 12.0))
    logged = Rotation.from_quat(np.array(s["x_ref_quat"].to_list())[turning])
    assert np.allclose((slerp(t[turning]).inv() * logged).magnitude(), 0.0, atol=1e-9)
    mid = int(np.searchsorted(t, 7.0))
    ref_mid = Rotation.from_quat(s["x_ref_quat"].to_list()[mid])
    assert (ref_mid.inv() * Rotation.from_euler("y", math.pi / 4) * DOWN).magnitude() < 1e-9
    q = np.array(s["q"].to_list())
    sample = turning[::20]
    R = np.array([_yourdfpy_poses(q[k], ["flange"])[0, :3, :3] for k in sample])
    err = (slerp(t[sample]).inv() * Rotation.from_matrix(R)).magnitude()
    assert math.degrees(math.sqrt(np.mean(err**2))) <= 2.0


def test_axis_target_leaves_the_spin_free() -> None:
    """With ``axis: [0, 0, 1], toward: [0, 0, -1]`` turning the last joint (its axis is the tool
    z axis) changes neither the objective nor the orientation error, while the full rotation
    target's error changes by the turn."""
    exp = prepare(load_run_config(None, {"traj": "circle", "duration": 0.0}))
    params = exp.objective().params
    down = axis_path(np.array([0, 0, 1.0]), np.array([0, 0, -1.0]), 50.0)
    axis = make_objective(exp.engine, params, (Task(replace(exp.trajectory, orientation=down)),))
    rpy = constant_path(DOWN.as_quat(), 50.0)
    full = make_objective(exp.engine, params, (Task(replace(exp.trajectory, orientation=rpy)),))
    assert isinstance(axis, OrientedObjective) and isinstance(full, OrientedObjective)
    q = np.array([1.03, 0.63, 0.38, -1.16, -0.22, 1.39, -1.76])
    turned = q.copy()
    turned[6] += 1.0
    x = [0.2, 0.6, 0.5]
    a0, a1 = axis.state(q), axis.state(turned)
    assert axis.orientation_error(a1) == pytest.approx(axis.orientation_error(a0), abs=1e-9)
    assert axis.value(a1, x) == pytest.approx(axis.value(a0, x), abs=1e-9)
    f0, f1 = full.state(q), full.state(turned)
    assert rotation_angle(f0.R_ee, f1.R_ee) == pytest.approx(1.0, abs=1e-9)  # type: ignore[arg-type]
    assert abs(full.orientation_error(f1) - full.orientation_error(f0)) > 0.5


def test_ee_offset_places_the_tracked_tool_frame_in_the_ee_link() -> None:
    """``ee_offset`` (x y z roll pitch yaw in the flange) makes the end effector a fixed frame
    ``flange_tcp``: its pose in both engines equals yourdfpy's flange pose times the offset,
    and a run file or the command line reads it as six numbers."""
    offset = (0.01, -0.02, 0.1, 0.3, -0.2, 0.5)
    rng = np.random.default_rng(5)
    for engine in ("coal", "fcl"):
        values = {"traj": "circle", "duration": 0.0, "ee_offset": ",".join(map(str, offset)),
                  "engine": engine}  # fmt: skip
        exp = prepare(load_run_config(None, values))
        assert exp.robot.ee_link == "flange_tcp" and "flange_tcp" in exp.robot.frame_names
        T_off = np.eye(4)
        T_off[:3, :3] = Rotation.from_euler("xyz", offset[3:]).as_matrix()
        T_off[:3, 3] = offset[:3]
        for _ in range(3):
            q = rng.uniform(exp.robot.lower, exp.robot.upper) * 0.8
            want = _yourdfpy_poses(q, ["flange"])[0] @ T_off
            x, R, *_ = exp.engine.evaluate_pose(q)
            assert np.allclose(x, want[:3, 3], atol=1e-12)
            assert np.allclose(np.reshape(R, (3, 3)), want[:3, :3], atol=1e-12)
