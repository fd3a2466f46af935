"""The default end effector on real robots without an SRDF: palm, gripper jaw and flange rules.

The fixtures under ``tests/data/robots`` are public descriptions (TIAGo with a five-finger
hand, Unitree Z1 with a revolute jaw) with simplified collision hulls; their joint names
are the upstream ones, so the expected links below are what the robots' own SRDFs and
users name, not what the code computes.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import baornn, write_file

from baornn_cli.errors import ModelError
from baornn_cli.robot.loader import load_robot

ROBOTS = Path(__file__).parent / "data" / "robots"
TIAGO = ROBOTS / "tiago" / "urdf" / "tiago.urdf"
Z1 = ROBOTS / "z1" / "urdf" / "z1.urdf"
_EMPTY = Path(__file__).parent / "data" / "empty_scene.yaml"
TIAGO_ARM = ["torso_lift_joint", *(f"arm_{i}_joint" for i in range(1, 8))]


def _inspect(urdf: Path, *args: str) -> tuple[dict, str]:
    proc = baornn("inspect", "--urdf", str(urdf), "--scene", str(_EMPTY), "--json", *args)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout), proc.stderr


def test_hand_with_fingers_ends_at_the_palm() -> None:
    """TIAGo: the end effector is the palm's tool frame; torso and arm (8 joints) are
    controlled and none of the 36 finger joints; inspect --json names the palm rule and
    warns with the joints it left out."""
    info, err = _inspect(TIAGO)
    assert info["ee_link"] == "hand_grasping_frame"  # fixed child of hand_palm_link
    assert info["ee_rule"] == "palm" and "hand_palm_link" in info["ee_reason"]
    assert info["controlled_joints"] == TIAGO_ARM
    held = {h["name"] for h in info["held_joints"]}
    assert {"hand_index_flex_3_joint", "hand_thumb_abd_joint"} <= held
    assert not any(j.startswith("hand_") for j in info["controlled_joints"])
    assert "leaves out the finger joints" in err and "hand_index_flex_3_joint" in err


def test_revolute_jaw_is_held() -> None:
    """Z1: the final revolute jointGripper (child gripperMover) is the gripper's; the chain
    stops at gripperStator with the six arm joints, and inspect --json says why."""
    info, err = _inspect(Z1)
    assert info["ee_link"] == "gripperStator"
    assert info["ee_rule"] == "tool" and "jointGripper" in info["ee_reason"]
    assert info["controlled_joints"] == [f"joint{i}" for i in range(1, 7)]
    assert [h["name"] for h in info["held_joints"]] == ["jointGripper"]
    assert "leaves out the gripper joint jointGripper" in err


def _box_link(name: str) -> str:
    return (
        f'<link name="{name}"><collision><geometry><box size="0.05 0.05 0.05"/></geometry>'
        "</collision></link>"
    )


def _joint(name: str, kind: str, parent: str, child: str, z: float = 0.1) -> str:
    limit = '<limit lower="-3" upper="3" velocity="1" effort="1"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 {z}"/><axis xyz="0 0 1"/>{limit}</joint>'
    )


def _ur5_like() -> str:
    """Six revolute joints to wrist_3_link, which has two fixed children: ee_link and tool0."""
    names = ["base_link", "shoulder_link", "upper_arm_link", "forearm_link"]
    names += ["wrist_1_link", "wrist_2_link", "wrist_3_link"]
    body = "".join(_box_link(n) for n in names) + '<link name="ee_link"/><link name="tool0"/>'
    for i in range(6):
        body += _joint(f"j{i}", "revolute", names[i], names[i + 1])
    body += _joint("ee_fixed_joint", "fixed", "wrist_3_link", "ee_link")
    body += _joint("wrist_3_link-tool0_fixed_joint", "fixed", "wrist_3_link", "tool0")
    return f'<?xml version="1.0"?><robot name="ur5_like">{body}</robot>'


def test_branching_fixed_children_prefer_tool0(tmp_path: Path) -> None:
    """UR5-like: where wrist_3_link's fixed children branch (ee_link, tool0), tool0 (the
    REP 199 flange) is the end effector, and the reason says which rule chose it; with
    only ee_link and an unrelated frame, ee_link is the name preferred."""
    robot = load_robot(write_file(tmp_path, "ur5.urdf", _ur5_like()))
    assert robot.ee_link == "tool0"
    assert "tool0 by name" in robot.ee_reason and "REP 199" in robot.ee_reason
    other = _ur5_like().replace('"tool0"', '"camera_mount"')
    assert load_robot(write_file(tmp_path, "ur5b.urdf", other)).ee_link == "ee_link"
    none = other.replace('"ee_link"', '"marker"')
    assert load_robot(write_file(tmp_path, "ur5c.urdf", none)).ee_link == "wrist_3_link"


def _two_arm_torso() -> str:
    """A torso joint, then two seven-joint arms: a branch that is no hand."""
    body = _box_link("base") + _box_link("torso")
    body += _joint("torso_joint", "revolute", "base", "torso")
    for side in ("left", "right"):
        parent = "torso"
        for i in range(7):
            child = f"{side}_{i}"
            body += _box_link(child) + _joint(f"{side}_j{i}", "revolute", parent, child)
            parent = child
    return f'<?xml version="1.0"?><robot name="two">{body}</robot>'


def test_two_arms_on_a_torso_are_not_fingers(tmp_path: Path) -> None:
    """The palm rule needs sub-chains no longer than the chain above the branch: a torso
    with two 7-joint arms keeps the longest-chain rule (torso + one arm, 8 joints)."""
    robot = load_robot(write_file(tmp_path, "two.urdf", _two_arm_torso()))
    assert robot.ee_rule == "last-revolute" and robot.n_joints == 8
    assert robot.ee_link == "left_6"


def test_unknown_ee_link_suggests_close_names() -> None:
    """A misspelt --ee-link names the closest links of the URDF."""
    with pytest.raises(ModelError, match="did you mean gripperStator"):
        load_robot(Z1, ee_link="gripperstator")
