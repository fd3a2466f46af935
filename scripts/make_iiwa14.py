"""Generate the shipped KUKA LBR iiwa 14 R820 model: ``meshes/iiwa14/iiwa14.urdf`` + link STLs.

Usage::

    .venv/bin/python scripts/make_iiwa14.py [--out meshes/iiwa14]

Kinematics (published data of the LBR iiwa 14 R820): joint frames 0.1575, 0.2025,
0.2045, 0.2155, 0.1845, 0.2155, 0.081 m apart and the flange 0.045 m past joint 7,
with the joint orientations of the real arm (the ROS-Industrial ``kuka_lbr_iiwa``
convention: every joint turns about its own z axis, frames chained by ``rpy``).
This is the same arm as the standard DH model (a = 0; d = 0.36, 0, 0.42, 0, 0.4,
0, 0.126 m; alpha = -90, 90, 90, -90, -90, 90, 0 deg; no offsets): the flange centre
of both agrees for every configuration (tests/test_robot.py checks it), home is
straight up with the flange at z = 1.306 m, and q2 = +90 deg puts it at (0.946, 0, 0.36).

Geometry: one convex mesh per link (link_0 ... link_7), the convex hull of the
link's housing built from cylinders (the link tubes) and spheres (the rounded
joint housings) of the real diameters, 0.17 m at the base down to 0.12 m at the
wrist. Each is a convex hull with well under 150 vertices, since distances are
computed on hulls and their cost grows with the vertex count. The parts are laid
out in the world frame at home (arm straight up) and mapped into each link frame.
The same meshes serve as visual and collision geometry.

The output is deterministic: same input, byte-identical files.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import trimesh

ROOT = Path(__file__).resolve().parents[1]
PI = "3.141592653589793"
HALF_PI = "1.5707963267948966"

# (name, xyz, rpy) of joint_1..joint_7 in the parent link frame (strings, written verbatim).
JOINTS = [
    ("0 0 0.1575", "0 0 0"),
    ("0 0 0.2025", f"{HALF_PI} 0 {PI}"),
    ("0 0.2045 0", f"{HALF_PI} 0 {PI}"),
    ("0 0 0.2155", f"{HALF_PI} 0 0"),
    ("0 0.1845 0", f"-{HALF_PI} {PI} 0"),
    ("0 0 0.2155", f"{HALF_PI} 0 0"),
    ("0 0.081 0", f"-{HALF_PI} {PI} 0"),
]
FLANGE_XYZ = "0 0 0.045"
LIMITS_DEG = [170, 120, 170, 120, 170, 120, 175]
VELOCITY_DEG = [85, 85, 100, 75, 130, 135, 135]
EFFORT = [320, 320, 176, 176, 110, 40, 40]

# Height of each joint at home [m] (z of joint_1 ... joint_7, then the flange).
Z = np.cumsum([0.1575, 0.2025, 0.2045, 0.2155, 0.1845, 0.2155, 0.081, 0.045])

SECTIONS = 24  # tessellation of cylinders / spheres; keeps each hull < 150 vertices


def _cyl(radius: float, z0: float, z1: float) -> np.ndarray:
    """Return the vertices of a vertical cylinder of ``radius`` from ``z0`` to ``z1`` [m]."""
    a = np.linspace(0.0, 2.0 * np.pi, SECTIONS, endpoint=False)
    ring = np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)
    return np.vstack([np.c_[ring, np.full(SECTIONS, z0)], np.c_[ring, np.full(SECTIONS, z1)]])


def _sphere(radius: float, z: float) -> np.ndarray:
    """Return the vertices of a UV sphere of ``radius`` centred on the z axis at height ``z``."""
    s = trimesh.creation.uv_sphere(radius=radius, count=[8, SECTIONS // 2])
    return np.asarray(s.vertices) + np.array([0.0, 0.0, z])


def link_parts() -> list[np.ndarray]:
    """Return the housing points of link_0 ... link_7 in the world frame at home [m]."""
    r0, r1, r2, r3, r4, r5, r6 = 0.085, 0.075, 0.075, 0.07, 0.07, 0.065, 0.06
    return [
        _cyl(r0, 0.0, Z[0] - 0.005),  # base
        np.vstack([_cyl(r1, Z[0], Z[1] - r1), _sphere(r1, Z[1])]),  # up to the A2 housing
        np.vstack([_sphere(r2, Z[1]), _cyl(r2 - 0.005, Z[1], Z[2])]),
        np.vstack([_cyl(r3, Z[2], Z[3] - r3), _sphere(r3, Z[3])]),  # up to the A4 housing
        np.vstack([_sphere(r4, Z[3]), _cyl(r4 - 0.005, Z[3], Z[4])]),
        np.vstack([_cyl(r5, Z[4], Z[5] - r5), _sphere(r5, Z[5])]),  # up to the A6 housing
        np.vstack([_sphere(r6, Z[5]), _cyl(r6, Z[5], Z[6])]),
        _cyl(0.05, Z[6], Z[7]),  # A7 output and the media flange
    ]


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    """Return R = Rz(y) Ry(p) Rx(r), the URDF fixed-axis convention."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def home_poses() -> list[np.ndarray]:
    """Return the world poses (4, 4) of link_0 ... link_7 at q = 0."""
    poses = [np.eye(4)]
    for xyz, rpy in JOINTS:
        t = np.eye(4)
        t[:3, :3] = _rpy(*map(float, rpy.split()))
        t[:3, 3] = list(map(float, xyz.split()))
        poses.append(poses[-1] @ t)
    return poses


def write_meshes(out: Path) -> None:
    """Write ``link_<i>.stl`` (convex hull, link frame) for i = 0 ... 7 into ``out``."""
    for i, (pts, T) in enumerate(zip(link_parts(), home_poses(), strict=True)):
        local = (pts - T[:3, 3]) @ T[:3, :3]  # world -> link frame
        hull = trimesh.convex.convex_hull(np.round(local, 9))
        assert len(hull.vertices) <= 150, (i, len(hull.vertices))
        hull.export(out / f"link_{i}.stl", file_type="stl")


def urdf_text() -> str:
    """Return the URDF of the iiwa 14 with mesh paths relative to the URDF."""
    lines = ['<?xml version="1.0"?>', '<robot name="iiwa14">']
    mat = '<material name="grey"><color rgba="0.8 0.8 0.82 1"/></material>'
    for i in range(8):
        mesh = f'<geometry><mesh filename="link_{i}.stl"/></geometry>'
        lines += [
            f'  <link name="link_{i}">',
            f"    <visual>{mesh}{mat}</visual>",
            f"    <collision>{mesh}</collision>",
            "  </link>",
        ]
    for i, (xyz, rpy) in enumerate(JOINTS, start=1):
        lim = np.deg2rad(LIMITS_DEG[i - 1])
        vel = np.deg2rad(VELOCITY_DEG[i - 1])
        lines += [
            f'  <joint name="joint_{i}" type="revolute">',
            f'    <parent link="link_{i - 1}"/>',
            f'    <child link="link_{i}"/>',
            f'    <origin xyz="{xyz}" rpy="{rpy}"/>',
            '    <axis xyz="0 0 1"/>',
            f'    <limit lower="{-lim:.15g}" upper="{lim:.15g}" '
            f'velocity="{vel:.15g}" effort="{EFFORT[i - 1]}"/>',
            "  </joint>",
        ]
    lines += [
        '  <link name="flange"/>',
        '  <joint name="flange_joint" type="fixed">',
        '    <parent link="link_7"/>',
        '    <child link="flange"/>',
        f'    <origin xyz="{FLANGE_XYZ}" rpy="0 0 0"/>',
        "  </joint>",
        "</robot>",
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    """Parse ``--out`` and write the URDF and the meshes."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "meshes" / "iiwa14")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    write_meshes(args.out)
    (args.out / "iiwa14.urdf").write_text(urdf_text())
    print(f"wrote {args.out}/iiwa14.urdf and link_0.stl ... link_7.stl")


if __name__ == "__main__":
    main()
