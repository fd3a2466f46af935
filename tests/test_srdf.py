"""A MoveIt SRDF chooses the controlled joints, end effector, start pose and self pairs.

The fixture is Franka's Panda with its SRDF (``tests/data/robots/panda``): group ``arm`` (7
joints), ``end_effector`` on ``panda_hand_tcp``, state ``default`` and 35 disabled pairs.
The expected values are read from the SRDF text with the standard library here, not
through the code under test.
"""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import baornn, one_line_error, write_file

from baornn_cli.errors import ModelError
from baornn_cli.geometry.engines import make_engine
from baornn_cli.inputs.scene import load_scene
from baornn_cli.robot.loader import load_robot
from baornn_cli.runlog.reader import read_run

PANDA = Path(__file__).parent / "data" / "robots" / "panda"
URDF = PANDA / "urdf" / "panda.urdf"
SRDF = PANDA / "srdf" / "panda.srdf"
EMPTY = Path(__file__).parent / "data" / "empty_scene.yaml"
ARM = [f"panda_joint{i}" for i in range(1, 8)]


def _state(name: str) -> dict[str, float]:
    root = ET.parse(SRDF).getroot()
    el = next(s for s in root.iter("group_state") if s.get("name") == name)
    return {j.get("name"): float(j.get("value")) for j in el.iter("joint")}  # type: ignore[misc]


def _srdf_with(tmp_path: Path, extra: str, name: str = "panda.srdf") -> Path:
    text = SRDF.read_text().replace("</robot>", extra + "\n</robot>")
    return write_file(tmp_path, name, text)


def test_discovered_srdf_gives_group_ee_state_and_pairs() -> None:
    """inspect finds ../srdf/panda.srdf, says so, and uses its group arm, end effector
    panda_hand_tcp, state default (arm values; the finger held at its value) and its pairs."""
    proc = baornn("inspect", "--urdf", str(URDF), "--scene", str(EMPTY), "--json")
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["srdf"]["file"] == f"found beside the URDF: {SRDF}"
    assert info["srdf"]["group"] == "arm" and "end effector" in info["srdf"]["group_reason"]
    assert info["ee_link"] == "panda_hand_tcp" and info["ee_rule"] == "srdf"
    assert info["controlled_joints"] == ARM
    state = _state("default")
    assert info["srdf"]["state"] == "default"
    np.testing.assert_allclose(info["start_pose"], [state[j] for j in ARM])
    held = {h["name"]: h["value"] for h in info["held_joints"]}
    assert held["panda_finger_joint1"] == pytest.approx(state["panda_finger_joint1"])
    root = ET.parse(SRDF).getroot()
    want = {
        tuple(sorted((e.get("link1"), e.get("link2")))) for e in root.iter("disable_collisions")
    }
    assert {tuple(p) for p in info["disabled_pairs"]} == want
    table = baornn("inspect", "--urdf", str(URDF), "--scene", str(EMPTY))
    assert "SRDF found beside the URDF" in table.stdout and "group arm" in table.stdout


def test_no_srdf_ignores_it() -> None:
    """--no-srdf: no SRDF, the rules without one, and the default start pose."""
    robot = load_robot(URDF, discover_srdf=False)
    assert robot.srdf is None and robot.ee_rule == "last-revolute"
    assert not robot.disabled_pairs
    assert robot.home[3] != pytest.approx(_state("default")["panda_joint4"])
    proc = baornn("inspect", "--urdf", str(URDF), "--scene", str(EMPTY), "--no-srdf", "--json")
    info = json.loads(proc.stdout)
    assert info["srdf"] is None and info["ee_rule"] == "last-revolute"


def test_disabled_pairs_leave_the_self_pairs() -> None:
    """With self-collision, no self pair is a pair the SRDF disables, and some pairs that
    the engine checks without the SRDF are gone with it."""
    scene = load_scene(EMPTY)
    with_srdf = load_robot(URDF, srdf=SRDF)
    without = load_robot(URDF, discover_srdf=False)
    names = [g.name for g in with_srdf.collision_links]
    got = {(names[a], names[b]) for a, b in make_engine("coal", with_srdf, scene, True).self_pairs}
    base = {(names[a], names[b]) for a, b in make_engine("coal", without, scene, True).self_pairs}
    disabled = {tuple(sorted(p)) for p in with_srdf.disabled_pairs}
    assert not {tuple(sorted(p)) for p in got} & disabled
    assert base - got and {tuple(sorted(p)) for p in base - got} <= disabled


def test_group_and_state_given(tmp_path: Path) -> None:
    """--group picks another group (arm_and_hand: the finger joint too, its tip the
    finger); --state picks a named state; a ready state wins over default when none is
    asked for."""
    want = [_state("default")[j] + 0.05 for j in ARM]
    ready = '<group_state name="ready" group="arm">' + "".join(
        f'<joint name="{j}" value="{v!r}"/>' for j, v in zip(ARM, want, strict=True)
    )
    srdf = _srdf_with(tmp_path, ready + "</group_state>")
    robot = load_robot(URDF, srdf=srdf)
    assert robot.srdf is not None and robot.srdf["state"] == "ready"
    np.testing.assert_allclose(robot.home, want)
    assert load_robot(URDF, srdf=srdf, state="default").srdf["state"] == "default"  # type: ignore[index]
    both = load_robot(URDF, srdf=srdf, group="arm_and_hand")
    assert [j.name for j in both.joints] == [*ARM, "panda_finger_joint1"]


def test_run_uses_the_srdf(tmp_path: Path) -> None:
    """A short run with --srdf records it, starts at the SRDF's state and controls its group."""
    out = tmp_path / "run.mcap"
    circle = write_file(
        tmp_path,
        "c.yaml",
        "type: circle\ncenter: [0.45, 0.0, 0.45]\naxis_a: [0, 1, 0]\naxis_b: [0, 0, 1]\n"
        "radius: 0.02\nduration: 1.0\n",
    )
    proc = baornn(
        "run", "--traj", str(circle), "--urdf", str(URDF), "--srdf", str(SRDF),
        "--scene", str(EMPTY), "--duration", "0.01", "-o", str(out),
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "group arm" in proc.stdout
    run = read_run(out)
    assert run.meta["config"]["srdf"] == str(SRDF) and run.meta["joint_names"] == ARM
    state = _state("default")
    q0 = run.steps["q"][0].to_numpy()
    np.testing.assert_allclose(q0, [state[j] for j in ARM], atol=0.05)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ('<group_state name="bad"><joint name="panda_joint9" value="0"/></group_state>',
         "joint 'panda_joint9' is not in the URDF .did you mean panda_joint8"),
        ('<group_state name="bad"><joint name="panda_joint4" value="1.0"/></group_state>',
         "joint 'panda_joint4': value 1 is outside its limits"),
    ],
)  # fmt: skip
def test_bad_state(tmp_path: Path, extra: str, match: str) -> None:
    """A state with a joint the URDF lacks, or a value outside its limits: one line, exit 2."""
    srdf = _srdf_with(tmp_path, extra)
    with pytest.raises(ModelError, match=match):
        load_robot(URDF, srdf=srdf, state="bad")
    proc = baornn("inspect", "--urdf", str(URDF), "--srdf", str(srdf), "--state", "bad")
    assert match.split(" ")[0] in one_line_error(proc)


def test_bad_srdf_files(tmp_path: Path) -> None:
    """Not XML, a group or state that does not exist (with the names there are): one line,
    exit 2, naming the SRDF."""
    broken = write_file(tmp_path, "broken.srdf", "<robot name='p'><group name='a'>\n</robot>")
    line = one_line_error(baornn("inspect", "--urdf", str(URDF), "--srdf", str(broken)))
    assert "broken.srdf: line 2: malformed XML" in line
    line = one_line_error(baornn("inspect", "--urdf", str(URDF), "--group", "arms"))
    assert "panda.srdf:" in line
    assert "group 'arms' is not in the SRDF (did you mean arm" in line
    line = one_line_error(baornn("inspect", "--urdf", str(URDF), "--state", "defualt"))
    assert "group_state 'defualt' is not in the SRDF (did you mean default?)" in line
    bare = shutil.copy(URDF, tmp_path / "alone.urdf")
    line = one_line_error(baornn("inspect", "--urdf", str(bare), "--group", "arm"))
    assert "--group needs an SRDF" in line


def test_disabled_pair_naming_a_missing_link_warns(tmp_path: Path) -> None:
    """SRDFs drift from their URDFs: a disabled pair naming a missing link is a warning
    (the pair is ignored), not an error."""
    srdf = _srdf_with(tmp_path, '<disable_collisions link1="panda_link9" link2="panda_hand"/>')
    robot = load_robot(URDF, srdf=srdf)
    assert any("panda_link9|panda_hand" in w and "ignored" in w for w in robot.warnings)
    assert len(robot.disabled_pairs) == 35
