"""The geometric Jacobian of our kinematics against central finite differences of ``fk``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import random_q

from baornn_cli.robot.loader import load_robot
from baornn_cli.robot.model import Robot

DATA = Path(__file__).parent / "data"

SLIDER_URDF = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="carriage"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="arm"><collision><geometry><box size="0.3 0.05 0.05"/></geometry></collision></link>
  <link name="tool"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="carriage"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/><axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" velocity="0.3" effort="1"/>
  </joint>
  <joint name="turn" type="revolute">
    <parent link="carriage"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0.4 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="arm"/><child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 0.6 0.8"/>
    <limit lower="0" upper="0.2" velocity="0.1" effort="1"/>
  </joint>
</robot>
"""


def _fd_point_jacobian(robot: Robot, q: np.ndarray, frame: int, offset: np.ndarray) -> np.ndarray:
    """d/dq of a point fixed at ``offset`` in frame ``frame``, by central differences."""
    h = 1e-6
    cols = []
    for i in range(len(q)):
        dq = np.zeros_like(q)
        dq[i] = h
        Pp, _ = robot.fk(q + dq)
        Pm, _ = robot.fk(q - dq)
        pp = Pp[frame, :3, :3] @ offset + Pp[frame, :3, 3]
        pm = Pm[frame, :3, :3] @ offset + Pm[frame, :3, 3]
        cols.append((pp - pm) / (2 * h))
    return np.array(cols).T


def _check_all_frames(robot: Robot, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(5):
        (q,) = random_q(robot, rng, 1, inset=0.05)
        P, _ = robot.fk(q)
        for frame in range(len(robot.frame_names)):
            offset = rng.normal(scale=0.2, size=3)
            p_world = P[frame, :3, :3] @ offset + P[frame, :3, 3]
            J = robot.point_jacobian(q, frame, p_world)
            np.testing.assert_allclose(J, robot.point_jacobian(q, frame, p_world, poses=P))
            np.testing.assert_allclose(
                J, _fd_point_jacobian(robot, q, frame, offset), atol=1e-7, rtol=1e-6
            )
        J_ee = robot.ee_jacobian(q)
        np.testing.assert_allclose(
            J_ee, _fd_point_jacobian(robot, q, robot.ee_frame, np.zeros(3)), atol=1e-7, rtol=1e-6
        )


def test_iiwa14_point_jacobian_matches_finite_differences() -> None:
    """On the iiwa14, point and ee Jacobians of every frame equal central differences of fk."""
    _check_all_frames(load_robot(), seed=1)


def test_prismatic_urdf_point_jacobian_matches_finite_differences(tmp_path: Path) -> None:
    """With prismatic joints (first and last, skew axes) the Jacobian equals central differences."""
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(SLIDER_URDF)
    robot = load_robot(urdf, "tool")
    assert [j.type for j in robot.joints] == ["prismatic", "revolute", "prismatic"]
    _check_all_frames(robot, seed=2)


@pytest.mark.skipif(not (DATA / "mixed.urdf").exists(), reason="robot fixture missing")
def test_mixed_tree_point_jacobian_matches_finite_differences() -> None:
    """On a tree with fixed, prismatic, continuous and off-chain joints, the Jacobian is exact."""
    _check_all_frames(load_robot(DATA / "mixed.urdf"), seed=3)


def test_jacobian_is_zero_for_joints_that_do_not_move_the_frame() -> None:
    """A frame's Jacobian has zero columns for joints after it in the chain."""
    robot = load_robot()
    (q,) = random_q(robot, np.random.default_rng(4), 1, inset=0.05)
    P, _ = robot.fk(q)
    frame = robot.frame_names.index("link_3")
    J = robot.point_jacobian(q, frame, P[frame, :3, 3] + 0.1)
    assert np.all(J[:, 3:] == 0.0)
