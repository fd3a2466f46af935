"""The robot: URDF loading, geometry, FK, Jacobians, the shipped iiwa14.

Tests of baornn_cli.robot (model, loader, end_effector).
"""

from __future__ import annotations

import importlib.util
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yourdfpy
from conftest import random_q, write_file

from baornn_cli.errors import ModelError
from baornn_cli.inputs.resources import default_urdf
from baornn_cli.robot.loader import load_robot
from baornn_cli.robot.model import Robot

DATA = Path(__file__).parent / "data"
MIXED = DATA / "mixed.urdf"
ARM = DATA / "mypkg" / "urdf" / "arm.urdf"
ROOT = Path(__file__).resolve().parents[1]

D_DH = [0.36, 0.0, 0.42, 0.0, 0.4, 0.0, 0.126]
ALPHA_DH = np.deg2rad([-90, 90, 90, -90, -90, 90, 0])


def dh_flange(q: np.ndarray) -> np.ndarray:
    """Flange position of the standard DH model of the iiwa 14 (independent reference)."""
    T = np.eye(4)
    for th, d, al in zip(q, D_DH, ALPHA_DH, strict=True):
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        T = T @ np.array(
            [[ct, -st * ca, st * sa, 0], [st, ct * ca, -ct * sa, 0], [0, sa, ca, d], [0, 0, 0, 1]]
        )
    return T[:3, 3]


@pytest.fixture(scope="module")
def iiwa() -> Robot:
    return load_robot()


@pytest.fixture(scope="module")
def mixed() -> Robot:
    return load_robot(MIXED)


def urdf(body: str) -> str:
    return f'<?xml version="1.0"?>\n<robot name="t">\n{body}\n</robot>\n'


ONE_JOINT = """<link name="a"/><link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" velocity="1" effort="1"/></joint>"""


# ---------------------------------------------------------------- FK vs yourdfpy


@pytest.mark.parametrize("path", [default_urdf(), MIXED, ARM], ids=["iiwa14", "mixed", "arm"])
def test_fk_matches_yourdfpy(path: Path) -> None:
    """fk() gives every frame's pose as yourdfpy's get_transform does, to 1e-9, on random q."""
    robot = load_robot(path)
    ref = yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)
    names = [j.name for j in robot.joints]
    rng = np.random.default_rng(1)
    for q in random_q(robot, rng, 10):
        ref.update_cfg(dict(zip(names, q, strict=True)))
        poses, x_ee = robot.fk(q)
        for i, name in enumerate(robot.frame_names):
            np.testing.assert_allclose(
                poses[i], ref.get_transform(name, robot.frame_names[0]), atol=1e-9
            )
        # the end effector from yourdfpy too (not from the poses of the same fk call)
        ee = ref.get_transform(robot.ee_link, robot.frame_names[0])[:3, 3]
        np.testing.assert_allclose(x_ee, ee, atol=1e-9)


def test_rpy_is_fixed_axis_xyz(tmp_path: Path) -> None:
    """Joint origin rpy is R = Rz(y) Ry(p) Rx(r) (a swapped order would fail)."""
    r, p, y = 0.3, -0.5, 0.7
    body = ONE_JOINT.replace(
        '<child link="b"/>', f'<child link="b"/><origin xyz="1 2 3" rpy="{r} {p} {y}"/>'
    )
    robot = load_robot(write_file(tmp_path, "r.urdf", urdf(body)))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    poses, _ = robot.fk(np.zeros(1))
    np.testing.assert_allclose(poses[1, :3, :3], Rz @ Ry @ Rx, atol=1e-12)
    np.testing.assert_allclose(poses[1, :3, 3], [1, 2, 3], atol=1e-12)


def test_axes_are_normalised(tmp_path: Path) -> None:
    """Axes are normalised: prismatic "0 0 2" moves by q (not 2q), revolute "0 0 5" turns by q."""
    body = """<link name="a"/><link name="b"/><link name="c"/>
<joint name="p" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 0 2"/>
<limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
<joint name="r" type="continuous"><parent link="b"/><child link="c"/><axis xyz="0 0 5"/></joint>"""
    robot = load_robot(write_file(tmp_path, "r.urdf", urdf(body)))
    poses, x = robot.fk(np.array([0.25, 0.5]))
    np.testing.assert_allclose(x, [0, 0, 0.25], atol=1e-12)
    np.testing.assert_allclose(poses[2, :2, 0], [np.cos(0.5), np.sin(0.5)], atol=1e-12)
    assert robot.joints[1].type == "continuous" and robot.lower[1] == -np.inf


def test_mixed_model_structure(mixed: Robot) -> None:
    """Actuated joints are the ee chain's (side branch held); fixed links stay frames."""
    assert [j.name for j in mixed.joints] == ["j1", "j2", "j3"]
    assert [j.type for j in mixed.joints] == ["revolute", "prismatic", "continuous"]
    assert mixed.ee_link == "tip"
    assert mixed.frame_names[0] == "base" and set(mixed.frame_names) == {
        "base",
        "mount",
        "l1",
        "l2",
        "l2b",
        "l3",
        "tip",
        "side",
    }
    assert [g.name for g in mixed.collision_links] == ["base", "l1", "l2", "l3", "side"]
    assert [mixed.frame_names[i] for i in mixed.collision_frames] == [
        "base",
        "l1",
        "l2",
        "l3",
        "side",
    ]
    np.testing.assert_allclose(mixed.velocity[:2], [1.5, 0.2])
    assert mixed.velocity[2] == np.inf


# ---------------------------------------------------------------- iiwa14 vs DH


def test_iiwa_matches_dh_model(iiwa: Robot) -> None:
    """The iiwa14 flange position equals the standard DH model's for random q (<= 1e-9)."""
    rng = np.random.default_rng(2)
    Q = rng.uniform(-np.pi, np.pi, size=(300, 7))  # beyond the limits too: every configuration
    _, X = iiwa.fk_batch(Q)
    ref = np.array([dh_flange(q) for q in Q])
    np.testing.assert_allclose(X, ref, atol=1e-9)


def test_iiwa_named_poses(iiwa: Robot) -> None:
    """Home is straight up (flange z = 1.306 m); q2 = +90 deg puts it at (0.946, 0, 0.36)."""
    np.testing.assert_allclose(iiwa.fk(iiwa.home)[1], [0, 0, 1.306], atol=1e-12)
    q = np.zeros(7)
    q[1] = np.pi / 2
    np.testing.assert_allclose(iiwa.fk(q)[1], [0.946, 0, 0.36], atol=1e-12)


def test_iiwa_model_data(iiwa: Robot) -> None:
    """Names, joint heights, limits, velocities, shoulder and reach are the published ones."""
    assert iiwa.frame_names == (*(f"link_{i}" for i in range(8)), "flange")
    assert [j.name for j in iiwa.joints] == [f"joint_{i}" for i in range(1, 8)]
    assert iiwa.ee_link == "flange" and iiwa.ee_frame == 8
    np.testing.assert_allclose(np.rad2deg(iiwa.upper), [170, 120, 170, 120, 170, 120, 175])
    np.testing.assert_allclose(iiwa.lower, -iiwa.upper)
    np.testing.assert_allclose(np.rad2deg(iiwa.velocity), [85, 85, 100, 75, 130, 135, 135])
    poses, _ = iiwa.fk(np.zeros(7))
    heights = np.cumsum([0, 0.1575, 0.2025, 0.2045, 0.2155, 0.1845, 0.2155, 0.081, 0.045])
    np.testing.assert_allclose(poses[:, :3, 3], np.c_[np.zeros((9, 2)), heights], atol=1e-12)
    np.testing.assert_allclose(iiwa.shoulder, [0, 0, 0.1575])
    assert iiwa.reach >= 1.306 - 0.1575 - 1e-12


def test_iiwa_meshes(iiwa: Robot) -> None:
    """One collision mesh per link_0..7, hulls <= 150 vertices, housings 0.10-0.17 m wide."""
    assert [g.name for g in iiwa.collision_links] == [f"link_{i}" for i in range(8)]
    poses, _ = iiwa.fk(np.zeros(7))
    for g, f in zip(iiwa.collision_links, iiwa.collision_frames, strict=True):
        hull = trimesh.convex.convex_hull(g.points)
        assert len(hull.vertices) <= 150
        world = g.points @ poses[f, :3, :3].T + poses[f, :3, 3]
        width = np.ptp(world[:, 0])  # arm straight up: x extent = housing diameter
        assert 0.099 <= width <= 0.171, (g.name, width)
        assert g.faces.max() < len(g.vertices)


def test_generator_reproduces_shipped_model(tmp_path: Path) -> None:
    """scripts/make_iiwa14.py regenerates the shipped URDF and meshes byte for byte."""
    spec = importlib.util.spec_from_file_location(
        "make_iiwa14", ROOT / "scripts" / "make_iiwa14.py"
    )
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.write_meshes(tmp_path)
    (tmp_path / "iiwa14.urdf").write_text(mod.urdf_text())
    shipped = default_urdf().parent
    for f in sorted(shipped.iterdir()):
        assert (tmp_path / f.name).read_bytes() == f.read_bytes(), f.name
    sys.modules.pop("make_iiwa14", None)


# ---------------------------------------------------------------- batch + Jacobian


@pytest.mark.parametrize("n", [2, 200])
def test_fk_batch_equals_fk_loop(iiwa: Robot, mixed: Robot, n: int) -> None:
    """fk_batch(Q) equals fk(q) row by row (small and large batch code paths)."""
    rng = np.random.default_rng(3)
    for robot in (iiwa, mixed):
        Q = random_q(robot, rng, n)
        P, X = robot.fk_batch(Q)
        assert P.shape == (n, len(robot.frame_names), 4, 4) and X.shape == (n, 3)
        for k in range(n):
            Pk, xk = robot.fk(Q[k])
            np.testing.assert_allclose(P[k], Pk, atol=1e-12)
            np.testing.assert_allclose(X[k], xk, atol=1e-12)


# ---------------------------------------------------------------- geometry


def inside(hull: trimesh.Trimesh, pts: np.ndarray) -> np.ndarray:
    """Whether each point is inside the convex hull (up to 1e-12)."""
    offsets = np.einsum("ij,ij->i", hull.face_normals, hull.triangles[:, 0])
    return np.all(pts @ hull.face_normals.T - offsets <= 1e-12, axis=1)


def test_package_obj_meshes_with_scale_and_origin() -> None:
    """package:// OBJ meshes resolve next to the URDF; scale and origin applied; elements merged."""
    robot = load_robot(ARM)
    base, upper, fore = robot.collision_links
    np.testing.assert_allclose(np.ptp(base.points, axis=0), [0.2, 0.2, 0.1], atol=1e-12)
    np.testing.assert_allclose(base.points.mean(axis=0), [0, 0, 0.05], atol=1e-12)
    assert len(upper.points) == 8 + 4  # cube + tetrahedron merged
    cube = upper.points[:8]
    np.testing.assert_allclose(np.ptp(cube[:, 2]), 0.5, atol=1e-12)
    np.testing.assert_allclose(
        np.max(np.abs(cube[:, 0])), 0.05 * np.sqrt(2), atol=1e-12
    )  # rz 45 deg
    np.testing.assert_allclose(upper.points[8:].max(axis=0), [0.05, 0.05, 0.55], atol=1e-12)
    np.testing.assert_allclose(fore.points.min(axis=0), [0.0, -0.03, -0.03], atol=1e-12)
    np.testing.assert_allclose(
        robot.fk(np.zeros(2))[1], [0.4 * np.cos(0.2), 0, 0.6 - 0.4 * np.sin(0.2)], atol=1e-12
    )


def test_package_path_and_file_uri(tmp_path: Path) -> None:
    """package:// is also searched in package_paths; file:// URIs are absolute paths."""
    pkg = tmp_path / "pkgs" / "mypkg"
    shutil.copytree(DATA / "mypkg" / "meshes", pkg / "meshes")
    body = ONE_JOINT.replace(
        '<link name="b"/>',
        '<link name="b"><collision><geometry><mesh filename="package://mypkg/meshes/cube.obj"/>'
        f'</geometry></collision><collision><geometry><mesh filename="file://{pkg}/meshes/tetra.obj"'
        ' scale="2 2 2"/></geometry></collision></link>',
    )
    (tmp_path / "elsewhere").mkdir()
    path = write_file(tmp_path / "elsewhere", "r.urdf", urdf(body))
    with pytest.raises(ModelError, match="mesh file not found") as info:
        load_robot(path)
    # the hint names the option and the directory to give it: the one holding mypkg/
    assert str(info.value).endswith(
        "give --package-path DIR (run-file key package_paths), DIR being the directory "
        "that holds the package folder 'mypkg/'"
    )
    robot = load_robot(path, package_paths=[tmp_path / "pkgs"])
    assert len(robot.collision_links[0].points) == 12
    np.testing.assert_allclose(robot.collision_links[0].points[8:].max(axis=0), [2, 2, 2])


def test_primitives_are_exact_or_circumscribed(mixed: Robot) -> None:
    """Box points are its exact 8 corners; cylinder and sphere polytopes contain the true shape."""
    base = mixed.collision_links[0]
    R = np.array([[np.cos(0.3), -np.sin(0.3), 0], [np.sin(0.3), np.cos(0.3), 0], [0, 0, 1]])
    corners = np.array(
        [[x, y, z] for x in (-0.15, 0.15) for y in (-0.1, 0.1) for z in (-0.05, 0.05)]
    )
    ref = corners @ R.T + [0, 0, 0.05]
    assert len(base.points) == 8
    assert np.allclose(np.sort(base.points, axis=0), np.sort(ref, axis=0), atol=1e-12)
    side = mixed.collision_links[4]  # sphere r = 0.04 at the link origin
    hull = trimesh.convex.convex_hull(side.points)
    offsets = np.einsum("ij,ij->i", hull.face_normals, hull.triangles[:, 0])
    assert 0.04 - 1e-9 <= offsets.min() <= 0.0404  # inradius of the polytope >= r
    l3 = mixed.collision_links[3]  # cylinder r = 0.03, length 0.2, axis along x, centre (0.1, 0, 0)
    hull = trimesh.convex.convex_hull(l3.points)
    ang = np.linspace(0, 2 * np.pi, 50)
    circle = np.c_[np.full(50, 0.1), 0.03 * np.cos(ang), 0.03 * np.sin(ang)]
    assert np.all(inside(hull, circle))
    np.testing.assert_allclose(np.ptp(l3.points[:, 0]), 0.2, atol=1e-12)


# ---------------------------------------------------------------- end effector + errors


def test_default_ee_longest_chain_then_deepest(tmp_path: Path) -> None:
    """Default ee: most actuated joints from the root; a tie goes to the deepest link."""

    def rev(name: str, parent: str, child: str) -> str:
        return (
            f'<joint name="{name}" type="continuous"><parent link="{parent}"/>'
            f'<child link="{child}"/><axis xyz="0 0 1"/></joint>'
        )

    links = "".join(f'<link name="{n}"/>' for n in ("r", "a1", "a2", "b1", "b2", "b3"))
    body = links + rev("ja1", "r", "a1") + rev("ja2", "a1", "a2") + rev("jb1", "r", "b1")
    body += rev("jb2", "b1", "b2")
    body += '<joint name="fx" type="fixed"><parent link="b2"/><child link="b3"/></joint>'
    robot = load_robot(write_file(tmp_path, "r.urdf", urdf(body)))
    assert robot.ee_link == "b3" and [j.name for j in robot.joints] == ["jb1", "jb2"]
    chosen = load_robot(tmp_path / "r.urdf", ee_link="a2")
    assert [j.name for j in chosen.joints] == ["ja1", "ja2"]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("<robot name='t'><link name='a'/>\n<link name='b'>\n</robot>", r"line 3: malformed XML"),
        (
            urdf(
                '<link name="a"/><link name="b"/><joint name="f" type="fixed"><parent link="a"/>'
                '<child link="b"/></joint>'
            ),
            "no actuated joints",
        ),
        (
            urdf(ONE_JOINT.replace('type="revolute"', 'type="floating"')),
            "unsupported joint type 'floating'",
        ),
        (
            urdf(
                ONE_JOINT.replace(
                    '<link name="b"/>',
                    '<link name="b"><collision><geometry>'
                    '<capsule radius="1" length="2"/></geometry></collision></link>',
                )
            ),
            r"line \d+: unsupported collision geometry <capsule>",
        ),
        (
            urdf(
                ONE_JOINT.replace(
                    '<link name="b"/>',
                    '<link name="b"><collision><geometry>'
                    '<mesh filename="meshes/nope.stl"/></geometry></collision></link>',
                )
            ),
            r"mesh file not found: 'meshes/nope.stl' \(/.*/meshes/nope.stl\)",
        ),
    ],
    ids=["malformed", "no-actuated", "joint-type", "geometry-type", "missing-mesh"],
)
def test_bad_urdf_errors(tmp_path: Path, text: str, match: str) -> None:
    """Each unusable URDF gives one ModelError line naming the file and the reason."""
    path = write_file(tmp_path, "r.urdf", text)
    with pytest.raises(ModelError, match=match) as info:
        load_robot(path)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(str(path))
    assert info.value.exit_code == 2


def test_unknown_ee_link_lists_links(tmp_path: Path) -> None:
    """An unknown --ee-link names the file and lists the available links."""
    path = write_file(tmp_path, "r.urdf", urdf(ONE_JOINT))
    with pytest.raises(ModelError, match=r"ee link 'hand' .*\(links: a, b\)"):
        load_robot(path, ee_link="hand")


def test_missing_package_mesh_names_searched_paths(tmp_path: Path) -> None:
    """A package:// mesh that is nowhere names the paths searched."""
    body = ONE_JOINT.replace(
        '<link name="b"/>',
        '<link name="b"><collision><geometry>'
        '<mesh filename="package://ghost/x.obj"/></geometry></collision></link>',
    )
    path = write_file(tmp_path, "r.urdf", urdf(body))
    with pytest.raises(ModelError, match=rf"searched {tmp_path}/ghost/x.obj"):
        load_robot(path)


def test_fk_rejects_wrong_shape(iiwa: Robot) -> None:
    """fk and fk_batch reject q of the wrong length instead of broadcasting silently."""
    with pytest.raises(ValueError, match="shape"):
        iiwa.fk(np.zeros(6))
    with pytest.raises(ValueError, match="shape"):
        iiwa.fk_batch(np.zeros((3, 8)))


def test_reach_bounds_ee_distance_from_shoulder(iiwa: Robot, mixed: Robot) -> None:
    """reach bounds ||x_ee - shoulder|| over random q, and is tight for the straight iiwa."""
    rng = np.random.default_rng(5)
    for robot in (iiwa, mixed):
        _, X = robot.fk_batch(random_q(robot, rng, 500))
        assert np.linalg.norm(X - robot.shoulder, axis=1).max() <= robot.reach + 1e-12
    np.testing.assert_allclose(iiwa.reach, 1.306 - 0.1575)
