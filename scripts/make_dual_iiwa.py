"""Generate the shipped dual-arm robot: ``meshes/dual_iiwa/dual_iiwa.urdf``.

Usage::

    .venv/bin/python scripts/make_dual_iiwa.py [--out meshes/dual_iiwa]

A pedestal (``base``, a box), a torso turning about z on it (``waist``, one revolute joint)
and two iiwa 14 arms mounted on the torso's sides, their bases tilted 45° forward
(``left_*`` and ``right_*``: the shipped iiwa's joints, limits and link meshes,
``../iiwa14/link_k.stl``). So the controlled joints of a task on each hand are the waist and
both arms' seven: 15, the waist shared. The text of the shipped ``iiwa14.urdf`` is reused, so
the arms' kinematics are the iiwa's exactly. The output is deterministic.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
IIWA = ROOT / "meshes" / "iiwa14" / "iiwa14.urdf"

#: Torso and pedestal: box sizes and the waist height [m].
PEDESTAL = (0.3, 0.3, 0.5)
TORSO = (0.25, 0.36, 0.5)
#: Each arm's mount on the torso: (side, y [m], rpy): the arm's z axis sideways and 45° up/forward.
MOUNTS = (("left", 0.18, "-1.5707963267948966 0.7853981633974483 0"),
          ("right", -0.18, "1.5707963267948966 0.7853981633974483 0"))  # fmt: skip


def arm(prefix: str) -> str:
    """The iiwa's links and joints with names ``<prefix>_...`` and meshes one folder up."""
    body = IIWA.read_text().split('<robot name="iiwa14">', 1)[1].rsplit("</robot>", 1)[0]
    body = re.sub(r'name="(link_\d|flange|joint_\d|flange_joint)"', rf'name="{prefix}_\1"', body)
    body = re.sub(r'link="(link_\d|flange)"', rf'link="{prefix}_\1"', body)
    body = re.sub(r'filename="(link_\d\.stl)"', r'filename="../iiwa14/\1"', body)
    return body.replace('<material name="grey">', f'<material name="{prefix}_grey">')


def box(name: str, size: tuple[float, float, float], z: float) -> str:
    s = " ".join(f"{v:g}" for v in size)
    geom = f'<origin xyz="0 0 {z:g}"/><geometry><box size="{s}"/></geometry>'
    return (f'  <link name="{name}">\n    <visual>{geom}</visual>\n'
            f"    <collision>{geom}</collision>\n  </link>\n")  # fmt: skip


def urdf() -> str:
    out = ['<?xml version="1.0"?>\n<robot name="dual_iiwa">\n']
    out.append(box("base", PEDESTAL, PEDESTAL[2] / 2))
    out.append(box("torso", TORSO, TORSO[2] / 2))
    out.append(
        '  <joint name="waist" type="revolute">\n    <parent link="base"/><child link="torso"/>\n'
        f'    <origin xyz="0 0 {PEDESTAL[2]:g}"/><axis xyz="0 0 1"/>\n'
        '    <limit lower="-1.5" upper="1.5" effort="300" velocity="1.0"/>\n  </joint>\n'
    )
    for side, y, rpy in MOUNTS:
        out.append(arm(side))
        out.append(
            f'  <joint name="{side}_mount" type="fixed">\n    <parent link="torso"/>'
            f'<child link="{side}_link_0"/>\n'
            f'    <origin xyz="0 {y:g} {TORSO[2] - 0.1:g}" rpy="{rpy}"/>\n  </joint>\n'
        )
    out.append("</robot>\n")
    return "".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "meshes" / "dual_iiwa")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "dual_iiwa.urdf").write_text(urdf())


if __name__ == "__main__":
    main()
