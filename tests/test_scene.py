"""Scene files: shapes, poses, scale, the shipped default scene and one-line errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from conftest import write_file
from scipy.spatial.transform import Rotation

from baornn_cli.errors import InputError, SceneError
from baornn_cli.inputs.resources import default_scene
from baornn_cli.inputs.scene import CYLINDER_SIDES, load_scene


def Rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.fixture
def tetra(tmp_path):
    """An L-free, asymmetric tetrahedron STL next to the scene file."""
    mesh = trimesh.Trimesh(
        [[0, 0, 0], [0.1, 0, 0], [0, 0.2, 0], [0, 0, 0.3]],
        [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    )
    mesh.export(tmp_path / "tetra.stl")
    return mesh


def test_default_scene_is_one_nonconvex_mesh_clear_of_the_arm_at_home():
    """The shipped scene has one mesh obstacle, non-convex, ahead of the base (y > 0), away from
    the vertical home column (radius ~0.1 m) and from the paths in the plane y = 0.6."""
    scene = load_scene(None)
    assert scene.path == default_scene()
    (rock,) = scene.obstacles
    assert rock.kind == "mesh" and rock.source is not None and rock.source.is_file()
    mesh = trimesh.Trimesh(rock.vertices, rock.faces)
    assert mesh.is_watertight and mesh.volume < 0.97 * mesh.convex_hull.volume
    assert np.linalg.norm(rock.vertices[:, :2], axis=1).min() > 0.15
    assert rock.vertices[:, 1].max() < 0.6 - 0.1
    assert 0.1 < rock.pose[1, 3] < 0.45


def test_rpy_is_fixed_axis_xyz_like_urdf(tmp_path):
    """rpy [r, p, y] gives R = Rz(y) Ry(p) Rx(r) (not Rx Ry Rz) for pose and vertices."""
    rpy = [0.3, -0.5, 1.2]
    path = write_file(
        tmp_path,
        "scene.yaml",
        f"- box: {{size: [0.1, 0.2, 0.3]}}\n  position: [1, 2, 3]\n  rpy: {rpy}\n",
    )
    (box,) = load_scene(path).obstacles
    R = Rz(rpy[2]) @ Ry(rpy[1]) @ Rx(rpy[0])
    assert np.allclose(box.pose[:3, :3], R)
    assert not np.allclose(box.pose[:3, :3], Rx(rpy[0]) @ Ry(rpy[1]) @ Rz(rpy[2]))
    corner = np.array([0.05, 0.1, 0.15])
    assert np.min(np.linalg.norm(box.vertices - (R @ corner + [1, 2, 3]), axis=1)) < 1e-12
    assert np.min(np.linalg.norm(box.core - (R @ corner + [1, 2, 3]), axis=1)) < 1e-12


def test_quaternion_is_xyzw(tmp_path):
    """quaternion [x, y, z, w] gives the same rotation as scipy's from_quat (scalar last)."""
    q = np.array([0.1, -0.4, 0.3, 0.8])
    q /= np.linalg.norm(q)
    path = write_file(
        tmp_path, "scene.yaml", f"- sphere: {{radius: 0.1}}\n  quaternion: {q.tolist()}\n"
    )
    (ball,) = load_scene(path).obstacles
    assert np.allclose(ball.pose[:3, :3], Rotation.from_quat(q).as_matrix())
    path = write_file(
        tmp_path,
        "scene.yaml",
        "- sphere: {radius: 0.1}\n  quaternion: [0, 0, 0.7071068, 0.7071068]\n",
    )
    assert np.allclose(load_scene(path).obstacles[0].pose[:3, :3], Rz(math.pi / 2), atol=1e-6)


def test_mesh_scale_and_pose_are_applied(tmp_path, tetra):
    """A 3-vector scale multiplies the mesh in its own frame before rotation and translation."""
    path = write_file(
        tmp_path,
        "scene.yaml",
        "obstacles:\n  - mesh: tetra.stl\n    scale: [1, 2, 3]\n"
        "    rpy: [0, 0, 1.5707963267948966]\n    position: [1, 0, 0]\n",
    )
    (obs,) = load_scene(path).obstacles
    expected = (tetra.vertices * [1, 2, 3]) @ Rz(math.pi / 2).T + [1, 0, 0]
    assert np.allclose(np.sort(obs.core, axis=0), np.sort(expected, axis=0), atol=1e-7)
    assert obs.name == "obstacle_0" and obs.radius == 0
    scaled = load_scene(
        write_file(tmp_path, "scene.yaml", "- mesh: tetra.stl\n  scale: 2\n")
    ).obstacles[0]
    assert np.ptp(scaled.vertices, axis=0) == pytest.approx([0.2, 0.4, 0.6])


def test_primitive_geometry(tmp_path):
    """Box corners exact; sphere/capsule are a point/segment plus radius; the cylinder prism
    circumscribes the circle; primitive scale scales size, radius and length."""
    path = write_file(
        tmp_path,
        "scene.yaml",
        """
- {name: b, box: {size: [0.2, 0.4, 0.6]}, scale: [1, 1, 2]}
- {name: s, sphere: {radius: 0.1}, position: [1, 0, 0], scale: 2}
- {name: c, capsule: {radius: 0.05, length: 0.4}, rpy: [1.5707963267948966, 0, 0]}
- {name: y, cylinder: {radius: 0.1, length: 0.2}}
""",
    )
    b, s, c, y = load_scene(path).obstacles
    assert np.allclose(np.ptp(b.core, axis=0), [0.2, 0.4, 1.2]) and len(b.core) == 8
    assert np.allclose(s.core, [[1, 0, 0]]) and s.radius == pytest.approx(0.2)
    assert np.allclose(np.sort(c.core[:, 1]), [-0.2, 0.2]) and c.radius == 0.05
    rho = np.linalg.norm(y.core[:, :2], axis=1)
    assert len(y.core) == 2 * CYLINDER_SIDES
    assert np.allclose(rho * math.cos(math.pi / CYLINDER_SIDES), 0.1)
    assert np.allclose(np.unique(y.core[:, 2]), [-0.1, 0.1])


@pytest.mark.parametrize("text", ["", "[]\n", "obstacles: []\n", "obstacles:\n"])
def test_empty_scene_is_allowed(tmp_path, text):
    """An empty file, an empty list or an empty obstacles key give a scene with no obstacles."""
    assert load_scene(write_file(tmp_path, "scene.yaml", text)).obstacles == ()


def test_obj_meshes_load(tmp_path, tetra):
    """OBJ files are read like STL."""
    tetra.export(tmp_path / "tetra.obj")
    (obs,) = load_scene(
        write_file(tmp_path, "scene.yaml", "- {mesh: tetra.obj, name: t}\n")
    ).obstacles
    assert obs.name == "t" and len(obs.core) == 4


BAD = [
    ("- {box: {size: [1, 1, 1]}, colour: red}\n", "obstacles[0].colour", "unknown key"),
    ("- {box: {size: [1, 1, 1]}, position: [0, 0]}\n", "obstacles[0].position", "3 numbers"),
    ("- {box: {size: [1, 1, 1]}, position: [0, a, 0]}\n", "obstacles[0].position", "numbers"),
    ("- {box: {size: [1, 1, .nan]}}\n", "obstacles[0].box.size", "finite"),
    ("- {sphere: {radius: .inf}}\n", "obstacles[0].sphere.radius", "finite"),
    ("- {sphere: {radius: -1}}\n", "obstacles[0].sphere.radius", "> 0"),
    ("- {sphere: {radius: 1, height: 2}}\n", "obstacles[0].sphere.height", "unknown key"),
    ("- {capsule: {radius: 1}}\n", "obstacles[0].capsule.length", "missing"),
    ("- {mesh: missing.stl}\n", "obstacles[0].mesh", "not found"),
    ("- {mesh: empty.stl}\n", "obstacles[0].mesh", "empty"),
    ("- {mesh: model.dae}\n", "obstacles[0].mesh", "allowed: .stl, .obj"),
    ("- {sphere: {radius: 1}, quaternion: [0, 0, 0, 2]}\n", "obstacles[0].quaternion", "norm"),
    (
        "- {sphere: {radius: 1}, quaternion: [0, 0, 1], rpy: [0, 0, 0]}\n",
        "obstacles[0]",
        "not both",
    ),
    ("- {sphere: {radius: 1}, box: {size: [1, 1, 1]}}\n", "obstacles[0]", "exactly one"),
    ("- {position: [0, 0, 0]}\n", "obstacles[0]", "exactly one"),
    (
        "- {box: {size: [1, 1, 1]}, convex_decomposition: true}\n",
        "obstacles[0].convex_decomposition",
        "allowed: decompose",
    ),
    ("- {sphere: {radius: 1}, scale: [1, 2, 1]}\n", "obstacles[0].sphere", "uniform scale"),
    ("- {box: {size: [1, 1, 1]}, scale: 0}\n", "obstacles[0].scale", "> 0"),
    (
        "- {box: {size: [1, 1, 1]}, name: a}\n- {box: {size: [1, 1, 1]}, name: a}\n",
        "obstacles[1].name",
        "duplicate",
    ),
    ("- {box: {size: [1, 1, 1]}, name: 3}\n", "obstacles[0].name", "string"),
    ("obstacle: []\n", "obstacle", "unknown key"),
    ("obstacles: {box: 1}\n", "obstacles", "list"),
    ("- 3\n", "obstacles[0]", "mapping"),
    ("- {box: [1, 1, 1]}\n", "obstacles[0].box", "mapping"),
    ("obstacles: [\n", "scene.yaml:2:1", "invalid YAML"),
]


@pytest.mark.parametrize(("text", "field", "problem"), BAD)
def test_bad_scene_files_give_one_line_naming_file_and_field(tmp_path, text, field, problem):
    """Each bad scene is a SceneError (exit 2) whose one-line message names file and field."""
    (tmp_path / "empty.stl").write_bytes(b"")
    path = write_file(tmp_path, "scene.yaml", text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    msg = str(info.value)
    assert "\n" not in msg and str(path) in msg and field in msg and problem in msg, msg
    assert isinstance(info.value, InputError) and info.value.exit_code == 2


def test_missing_mesh_error_gives_the_resolved_path(tmp_path):
    """A missing mesh names the absolute path it was looked for at (relative to the scene)."""
    (tmp_path / "sub").mkdir()
    path = write_file(tmp_path / "sub", "scene.yaml", "- {mesh: ../meshes/rock.stl}\n")
    with pytest.raises(SceneError, match=str((tmp_path / "meshes" / "rock.stl").resolve())):
        load_scene(path)


def test_flat_mesh_is_rejected(tmp_path):
    """A mesh with no volume (a single triangle) cannot make a hull: clear error."""
    trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]).export(tmp_path / "flat.stl")
    with pytest.raises(SceneError, match=r"obstacles\[0\]\.mesh: .*no volume"):
        load_scene(write_file(tmp_path, "scene.yaml", "- {mesh: flat.stl}\n"))


def test_missing_scene_file(tmp_path):
    """A scene path that does not exist is a one-line SceneError."""
    with pytest.raises(SceneError, match="scene file not found"):
        load_scene(tmp_path / "nope.yaml")
