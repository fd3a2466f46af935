"""Worlds beyond the paper, geometry side: moving obstacles, convex decomposition, point clouds
and self-collision pairs, each against numbers computed independently here.

- moving obstacles: the engines' distances at ``set_time(t)`` equal those of a static scene
  with the obstacle placed at its analytic pose at t (circle formula, ``np.interp``, scipy
  rotations), both engines;
- decomposition: a link threaded through the shipped arch's opening is inside the arch's
  hull (distance < 0) but apart from its CoACD parts, and that distance is at most trimesh's
  point-to-surface distance of points on the link (an upper bound of the exact distance);
- point clouds: the obstacle's hull is trimesh's convex hull of the points;
- self pairs: the engines' self distances equal the numpy GJK's between the link hulls posed by
  our FK; the culled minimum in ``evaluate`` equals the minimum of all pairs on a random walk.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from conftest import write_file
from scipy.spatial.transform import Rotation

from baornn_cli.errors import InputError, SceneError
from baornn_cli.geometry.convex import gjk_distance
from baornn_cli.geometry.decompose import DecomposeParams, decompose_mesh
from baornn_cli.geometry.engines import make_engine
from baornn_cli.geometry.self_pairs import adjacent_links
from baornn_cli.inputs.resources import default_scene
from baornn_cli.inputs.scene import Scene, load_scene
from baornn_cli.robot.loader import load_robot
from baornn_cli.robot.model import Robot

SCENES = default_scene().parent
ROCK = SCENES / "obstacle.stl"
ARCH = SCENES / "arch.stl"
ENGINE_NAMES = ("coal", "fcl")


@pytest.fixture(scope="module")
def robot() -> Robot:
    """The shipped iiwa14."""
    return load_robot()


def random_qs(robot: Robot, n: int, seed: int = 0, spread: float = 0.5) -> np.ndarray:
    """``n`` configurations around home, within the limits, shape (n, m)."""
    rng = np.random.default_rng(seed)
    q = robot.home + spread * rng.uniform(robot.lower, robot.upper, (n, robot.n_joints))
    return np.clip(q, robot.lower, robot.upper)


# ------------------------------------------------------------------------ moving obstacles
CIRCLE = {"center": [0.0, 0.45, 0.6], "a": [1.0, 0.0, 0.0], "b": [0.0, 0.0, 1.0], "r": 0.2}
BLOCK_TIMES = [0.0, 5.0, 10.0]
BLOCK_POINTS = [[0.3, 0.3, 0.3], [-0.3, 0.35, 0.5], [0.1, 0.4, 0.9]]
BLOCK_RPY = [0.1, 0.2, 0.3]
BLOCK_SPIN = [0.3, -0.2, 0.5]
ROCK_POSITION = [0.2, 0.5, 0.4]
ROCK_SPIN = [0.0, 0.0, 1.0]
PERIOD = 10.0


def moving_scene(directory: Path) -> Scene:
    """A ball on a circle, a spinning box on waypoints and a spinning rock (mesh)."""
    obstacles = [
        {
            "name": "ball",
            "sphere": {"radius": 0.05},
            "motion": {
                "type": "circle",
                "center": CIRCLE["center"],
                "axis_a": CIRCLE["a"],
                "axis_b": CIRCLE["b"],
                "radius": CIRCLE["r"],
                "duration": PERIOD,
            },
        },
        {
            "name": "block",
            "box": {"size": [0.1, 0.08, 0.12]},
            "motion": {"type": "waypoints", "times": BLOCK_TIMES, "points": BLOCK_POINTS},
            "rpy": BLOCK_RPY,
            "spin": BLOCK_SPIN,
        },
        {"name": "rock", "mesh": str(ROCK), "position": ROCK_POSITION, "spin": ROCK_SPIN},
    ]
    return load_scene(write_file(directory, "moving.yaml", yaml.safe_dump(obstacles)))


def analytic_poses(t: float) -> dict[str, tuple[np.ndarray, Rotation]]:
    """Each obstacle's (position, rotation) at time t, from the formulas, not from baornn."""
    phi = 2 * math.pi * t / PERIOD
    ball = np.array(CIRCLE["center"]) + CIRCLE["r"] * (
        math.cos(phi) * np.array(CIRCLE["a"]) + math.sin(phi) * np.array(CIRCLE["b"])
    )
    pts = np.array(BLOCK_POINTS)
    block = np.array([np.interp(t, BLOCK_TIMES, pts[:, k]) for k in range(3)])
    spin_block = Rotation.from_rotvec(np.array(BLOCK_SPIN) * t) * Rotation.from_euler(
        "xyz", BLOCK_RPY
    )
    return {
        "ball": (ball, Rotation.identity()),
        "block": (block, spin_block),
        "rock": (np.array(ROCK_POSITION), Rotation.from_rotvec(np.array(ROCK_SPIN) * t)),
    }


def static_scene(directory: Path, t: float) -> Scene:
    """The moving scene frozen at its analytic poses at time t (position + quaternion)."""
    poses = analytic_poses(t)
    shapes = {
        "ball": {"sphere": {"radius": 0.05}},
        "block": {"box": {"size": [0.1, 0.08, 0.12]}},
        "rock": {"mesh": str(ROCK)},
    }
    obstacles = [
        {
            "name": name,
            **shapes[name],
            "position": [float(v) for v in p],
            "quaternion": [float(v) for v in R.as_quat()],
        }
        for name, (p, R) in poses.items()
    ]
    return load_scene(write_file(directory, f"static_{t:g}.yaml", yaml.safe_dump(obstacles)))


@pytest.mark.parametrize("engine_name", ENGINE_NAMES)
def test_moving_obstacles_are_at_their_analytic_pose(tmp_path, robot, engine_name):
    """After ``set_time(t)`` every distance equals the frozen scene's at the analytic pose,
    inside and outside the motions' time spans (circles repeat, waypoints hold)."""
    scene = moving_scene(tmp_path)
    assert scene.moving and all(o.moving for o in scene.obstacles)
    engine = make_engine(engine_name, robot, scene)
    assert engine.moving
    qs = random_qs(robot, 4, seed=1)
    for t in (0.0, 2.5, 7.3, 13.1, 25.0):
        engine.set_time(t)
        frozen = make_engine(engine_name, robot, static_scene(tmp_path, t))
        poses = analytic_poses(t)
        got = engine.obstacle_poses()
        for k, (p, R) in enumerate(poses.values()):
            assert np.allclose(got[k, :3, 3], p, atol=1e-12)
            assert np.allclose(got[k, :3, :3], R.as_matrix(), atol=1e-12)
        for q in qs:
            table = engine.distance_table(q)
            assert table.shape == (engine.n_links, 3)
            assert np.allclose(table, frozen.distance_table(q), atol=1e-9, rtol=0)
            _, d, link, d_self = engine.evaluate(q)
            assert d == pytest.approx(table.min(), abs=1e-12)
            assert table.min(axis=1)[link] == pytest.approx(d, abs=1e-12)
            assert d_self == math.inf
            assert np.allclose(engine.link_distances(q), table.min(axis=1), atol=1e-12)
            assert np.allclose(engine.obstacle_distances(q), table.min(axis=0), atol=1e-12)
        for a, b in zip(engine.obstacle_hulls(), frozen.obstacle_hulls(), strict=True):
            assert np.allclose(np.sort(a, axis=0), np.sort(b, axis=0), atol=1e-9)


def test_motions_repeat_or_hold(tmp_path):
    """Circles and rectangles repeat with their duration; waypoints hold their end points."""
    text = """
- name: ring
  sphere: {radius: 0.05}
  motion: {type: circle, center: [0, 0.5, 0.5], axis_a: [1, 0, 0], axis_b: [0, 0, 1],
           radius: 0.1, duration: 4}
- name: box
  sphere: {radius: 0.05}
  motion: {type: rectangle, duration: 8,
           corners: [[0, 0.5, 0.5], [0.2, 0.5, 0.5], [0.2, 0.5, 0.7], [0, 0.5, 0.7]]}
- name: path
  sphere: {radius: 0.05}
  motion: path.csv
"""
    write_file(tmp_path, "path.csv", "t,x,y,z\n1,0,0.4,0.5\n3,0.2,0.4,0.5\n")
    ring, box, path = load_scene(write_file(tmp_path, "scene.yaml", text)).obstacles
    for t in (0.3, 1.7, 3.9):
        for o, T in ((ring, 4.0), (box, 8.0)):
            assert np.allclose(o.pose_at(t), o.pose_at(t + 3 * T), atol=1e-12)
    assert np.allclose(box.pose_at(2.0)[:3, 3], [0.2, 0.5, 0.5])  # the second corner
    assert np.allclose(path.pose_at(0.0)[:3, 3], [0, 0.4, 0.5])  # before the first time
    assert np.allclose(path.pose_at(2.0)[:3, 3], [0.1, 0.4, 0.5])
    assert np.allclose(path.pose_at(99.0)[:3, 3], [0.2, 0.4, 0.5])  # after the last
    assert np.allclose(path.pose, path.pose_at(0.0))  # pose is the pose at t = 0


@pytest.mark.parametrize("engine_name", ENGINE_NAMES)
def test_set_time_back_to_zero_restores_the_start(tmp_path, robot, engine_name):
    """The start check sees the obstacles at t = 0: a fresh engine and one moved away and
    back agree."""
    scene = moving_scene(tmp_path)
    fresh = make_engine(engine_name, robot, scene)
    moved = make_engine(engine_name, robot, scene)
    moved.set_time(3.3)
    moved.set_time(0.0)
    q = robot.home
    assert np.allclose(fresh.distance_table(q), moved.distance_table(q), atol=1e-12)


def test_coal_queries_anew_after_the_obstacles_move(tmp_path, robot):
    """A query at t = 0 is not read again at the same q once ``set_time`` moved the obstacles."""
    scene = moving_scene(tmp_path)
    engine, start, later = (make_engine("coal", robot, scene) for _ in range(3))
    q = robot.home
    engine.evaluate(q)
    engine.set_time(3.3)
    later.set_time(3.3)
    assert np.allclose(engine.distance_table(q), later.distance_table(q), atol=1e-12)
    assert not np.allclose(engine.distance_table(q), start.distance_table(q))  # it did move


def test_static_scene_set_time_changes_nothing(robot):
    """``set_time`` is a no-op without moving obstacles."""
    engine = make_engine("coal", robot, load_scene(None))
    before = engine.distance_table(robot.home)
    engine.set_time(12.0)
    assert not engine.moving and np.array_equal(before, engine.distance_table(robot.home))


# ------------------------------------------------------------------------- decomposition
def threaded_arch(directory: Path, decompose: bool) -> Scene:
    """The shipped arch, turned so that its passage axis is z, around links 3 and 4 at home
    (they span z in [0.564, 0.85] and [0.71, 0.964]; the arch z in [0.77, 0.83])."""
    text = yaml.safe_dump(
        [
            {
                "name": "arch",
                "mesh": str(ARCH),
                "position": [0.0, 0.0, 0.8],
                "rpy": [math.pi / 2, 0.0, 0.0],
                "decompose": decompose,
            }
        ]
    )
    return load_scene(write_file(directory, f"arch_{decompose}.yaml", text))


def link_surface_points(robot: Robot, q: np.ndarray, link: int) -> np.ndarray:
    """Points on the hull surface of a link at q (vertices and 4000 samples), world frame."""
    hull = trimesh.convex.convex_hull(robot.collision_links[link].hull)
    pts = np.vstack([hull.vertices, trimesh.sample.sample_surface(hull, 4000, seed=0)[0]])
    T = robot.fk(q)[0][robot.collision_frames[link]]
    return pts @ T[:3, :3].T + T[:3, 3]


@pytest.mark.parametrize("engine_name", ENGINE_NAMES)
def test_decomposed_distance_lies_between_hull_and_exact(tmp_path, robot, engine_name):
    """A link threaded through the arch: inside its one hull (d < 0), clear of its parts, and
    no farther from the parts than from the mesh surface (trimesh, an upper bound)."""
    hull_scene, parts_scene = threaded_arch(tmp_path, False), threaded_arch(tmp_path, True)
    (arch,) = parts_scene.obstacles
    assert len(arch.parts) >= 3
    hull_engine = make_engine(engine_name, robot, hull_scene)
    parts_engine = make_engine(engine_name, robot, parts_scene)
    assert parts_engine.obstacle_hull_names() == [f"arch#{k}" for k in range(len(arch.parts))]
    assert len(parts_engine.obstacle_hulls()) == len(arch.parts)
    assert hull_engine.obstacle_hull_names() == ["arch"]
    mesh = trimesh.Trimesh(arch.vertices, arch.faces, process=False)
    q = robot.home
    d_hull = hull_engine.link_distances(q)
    d_parts = parts_engine.link_distances(q)
    threaded = [3, 4]
    assert (d_hull[threaded] < 0).all() and (d_parts[threaded] > 0.03).all()
    for link in range(robot.n_joints + 1):
        pts = link_surface_points(robot, q, link)
        upper = float(np.abs(trimesh.proximity.signed_distance(mesh, pts)).min())
        inside = trimesh.proximity.signed_distance(mesh, pts) > 0
        assert not inside.any()
        assert d_hull[link] <= d_parts[link] + 1e-9
        assert d_parts[link] <= upper + 1e-6, (link, d_parts[link], upper)
    table = parts_engine.distance_table(q)
    assert np.allclose(table[:, 0], d_parts, atol=1e-12)


def test_decomposition_is_cached_and_quiet(tmp_path, monkeypatch, capfd):
    """CoACD runs once per mesh bytes and parameters; the cache is under the cache root; CoACD
    prints nothing; the progress callback is called once, on the miss."""
    import baornn_cli.geometry.decompose as dec

    monkeypatch.setenv("BAORNN_CACHE_DIR", str(tmp_path / "cache"))
    calls, lines = [], []
    real = dec._run_coacd

    def counted(*args):
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(dec, "_run_coacd", counted)
    mesh = trimesh.load(ARCH, force="mesh")
    params = DecomposeParams(0.05)
    first = decompose_mesh(ARCH, mesh.vertices, mesh.faces, params, lines.append)
    second = decompose_mesh(ARCH, mesh.vertices, mesh.faces, params, lines.append)
    assert len(calls) == 1 and len(lines) == 1 and "decomposing arch.stl" in lines[0]
    assert [p.tolist() for p in first] == [p.tolist() for p in second]
    assert list((tmp_path / "cache" / "coacd").glob("*.npz"))
    decompose_mesh(ARCH, mesh.vertices, mesh.faces, DecomposeParams(0.1), lines.append)
    assert len(calls) == 2  # other parameters: another entry
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    monkeypatch.setenv("BAORNN_CACHE_DIR", "off")
    decompose_mesh(ARCH, mesh.vertices, mesh.faces, params, None)
    assert len(calls) == 3  # no cache: decomposed again


def test_scene_load_prints_one_progress_line(tmp_path, monkeypatch, capfd):
    """Loading a scene with a decomposition not yet cached prints one line to stderr."""
    monkeypatch.setenv("BAORNN_CACHE_DIR", str(tmp_path / "cache"))
    threaded_arch(tmp_path, True)
    out, err = capfd.readouterr()
    assert out == "" and err.count("\n") == 1 and "CoACD" in err


# --------------------------------------------------------------------------- point clouds
def cloud(seed: int = 3) -> np.ndarray:
    """Points of an ellipsoidal scan with interior points [m], shape (N, 3)."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(300, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    r = rng.uniform(0.2, 1.0, (300, 1))
    return u * r * [0.08, 0.05, 0.06]


def write_cloud(directory: Path, name: str, pts: np.ndarray) -> np.ndarray:
    """Write a point cloud in the format of its suffix; return the points as stored."""
    path = directory / name
    if name.endswith(".npy"):
        np.save(path, pts)
    elif name.endswith(".ply"):
        trimesh.PointCloud(pts).export(path)
        return pts.astype(np.float32).astype(float)  # PLY stores float32
    elif name.endswith(".csv"):
        path.write_text("x,y,z\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in pts.tolist()))
    else:
        path.write_text("# a scan\n" + "".join(f"{a!r} {b!r} {c!r}\n" for a, b, c in pts.tolist()))
    return pts


@pytest.mark.parametrize("name", ["scan.ply", "scan.xyz", "scan.csv", "scan.npy"])
def test_point_cloud_is_its_convex_hull(tmp_path, robot, name):
    """The obstacle of a point cloud is trimesh's convex hull of the posed points."""
    pts = write_cloud(tmp_path, name, cloud())
    text = f"- {{name: scan, points: {name}, position: [0.3, 0.4, 0.2], rpy: [0.1, 0.2, 0.3]}}\n"
    (scan,) = load_scene(write_file(tmp_path, "scene.yaml", text)).obstacles
    R = Rotation.from_euler("xyz", [0.1, 0.2, 0.3]).as_matrix()
    world = pts @ R.T + [0.3, 0.4, 0.2]
    expected = trimesh.convex.convex_hull(world)
    key = np.lexsort(scan.core.T)
    assert scan.kind == "points" and len(scan.parts) == 1
    assert np.allclose(scan.core[key], expected.vertices[np.lexsort(expected.vertices.T)])
    got = trimesh.Trimesh(scan.vertices, scan.faces)
    assert got.volume == pytest.approx(expected.volume, rel=1e-9)
    for engine_name in ENGINE_NAMES:
        (hull,) = make_engine(
            engine_name, robot, load_scene(tmp_path / "scene.yaml")
        ).obstacle_hulls()
        assert len(hull) == len(expected.vertices)


# ---------------------------------------------------------------------------- self pairs
def test_iiwa_self_pairs_are_the_non_consecutive_links(robot):
    """The iiwa14 is a chain: every pair but consecutive links, all apart at home (21)."""
    engine = make_engine("coal", robot, load_scene(None), self_collision=True)
    n = len(robot.collision_links)
    assert engine.self_pairs == [(a, b) for a in range(n) for b in range(a + 2, n)]
    assert len(engine.self_pairs) == 21
    assert make_engine("coal", robot, load_scene(None)).self_pairs == []
    assert make_engine("fcl", robot, load_scene(None), True).self_pairs == engine.self_pairs
    assert (engine.self_distances(robot.home) > 0).all()


TREE_URDF = """<robot name="tree">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="bare"/>
  <link name="arm"><collision><origin xyz="0 0 0.25"/>
    <geometry><box size="0.05 0.05 0.4"/></geometry></collision></link>
  <link name="plate"><collision><origin xyz="0 0 0.5"/>
    <geometry><box size="0.1 0.1 0.02"/></geometry></collision></link>
  <link name="hand"><collision><origin xyz="0 0 0.1"/>
    <geometry><box size="0.04 0.04 0.2"/></geometry></collision></link>
  <link name="tip"><collision><origin xyz="0 0 0.1"/>
    <geometry><box size="0.03 0.03 0.15"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="bare"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="bare"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="weld" type="fixed"><parent link="arm"/><child link="plate"/></joint>
  <joint name="j3" type="revolute"><parent link="plate"/><child link="hand"/>
    <origin xyz="0 0 0.55"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="hand"/><child link="tip"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
</robot>
"""


def test_adjacency_crosses_fixed_joints_and_bare_links(tmp_path):
    """base–arm are adjacent across a link without geometry; arm–plate (welded) are one
    body, so base–plate are adjacent too and their child hand is adjacent to both; base–hand,
    base–tip, arm–tip and plate–tip are self pairs."""
    robot = load_robot(write_file(tmp_path, "tree.urdf", TREE_URDF))
    names = [g.name for g in robot.collision_links]
    index = {n: names.index(n) for n in ("base", "arm", "plate", "hand", "tip")}

    def pair(a: str, b: str) -> tuple[int, int]:
        i, j = index[a], index[b]
        return (min(i, j), max(i, j))

    adjacent = adjacent_links(robot)
    expected = {
        pair("base", "arm"),
        pair("base", "plate"),
        pair("arm", "plate"),
        pair("arm", "hand"),
        pair("plate", "hand"),
        pair("hand", "tip"),
    }
    assert adjacent == expected
    engine = make_engine("coal", robot, Scene(()), self_collision=True)
    others = {pair(a, b) for a, b in [("base", "hand"), ("base", "tip")]}
    others |= {pair("arm", "tip"), pair("plate", "tip")}
    # Pairs touching at home are left out: the plate touches nothing, so all four stay.
    assert set(engine.self_pairs) == others


@pytest.mark.parametrize("engine_name", ENGINE_NAMES)
def test_self_distances_equal_pairwise_hull_distances(robot, engine_name):
    """Each self distance is the numpy GJK's distance between the two posed link hulls."""
    engine = make_engine(engine_name, robot, load_scene(None), self_collision=True)
    for q in random_qs(robot, 6, seed=4, spread=0.8):
        T = robot.fk(q)[0][robot.collision_frames]
        world = [h @ Ti[:3, :3].T + Ti[:3, 3] for h, Ti in zip(engine.link_hulls, T, strict=True)]
        d = engine.self_distances(q)
        ref = np.array([gjk_distance(world[a], world[b])[0] for a, b in engine.self_pairs])
        apart = ref > 1e-6
        assert np.allclose(d[apart], ref[apart], atol=1e-8, rtol=0)
        assert (d[~apart] <= 1e-8).all()
        assert engine.evaluate(q)[3] == pytest.approx(d.min(), abs=1e-10)  # GJK: 1e-12


def test_culled_self_minimum_is_the_minimum_of_all_pairs(robot):
    """The coal engine's culled d_self equals the minimum over every pair, step after step of
    a random walk with jumps (every branch of the culling: one bound, pair bounds, refresh)."""
    engine = make_engine("coal", robot, load_scene(None), self_collision=True)
    full = make_engine("coal", robot, load_scene(None), self_collision=True)
    rng = np.random.default_rng(5)
    q = robot.home.copy()
    for step in range(600):
        q = np.clip(
            q + rng.normal(0, 0.02 if step % 100 else 0.5, robot.n_joints), robot.lower, robot.upper
        )
        d_self = engine.evaluate(q)[3]
        assert d_self == pytest.approx(full.self_distances(q).min(), abs=1e-10)


@pytest.mark.parametrize("self_collision", [False, True], ids=["obstacles", "and-self"])
@pytest.mark.parametrize("scene_name", ["arch", "two_obstacles"])
def test_near_set_minimum_is_the_minimum_of_all_pairs(robot, scene_name, self_collision):
    """With many pairs the coal engine's evaluate queries a near set; its d_min and link are
    the minimum over every pair, step after step of a random walk with jumps; with the self
    pairs culled too (each culling keeps its own state), d_self is theirs."""
    scene = load_scene(SCENES / f"{scene_name}.yaml")
    engine = make_engine("coal", robot, scene, self_collision=self_collision)
    full = make_engine("coal", robot, Scene(()), self_collision=self_collision)
    assert engine._cull  # the near set is in use in these worlds
    rng = np.random.default_rng(7)
    q = robot.home.copy()
    for step in range(600):
        sigma = 0.02 if step % 100 else 0.5
        q = np.clip(q + rng.normal(0, sigma, robot.n_joints), robot.lower, robot.upper)
        _, d, link, d_self = engine.evaluate(q)
        table = engine.distance_table(q)
        assert d == pytest.approx(table.min(), abs=1e-12)
        assert table[link].min() == pytest.approx(d, abs=1e-12)
        if self_collision:
            assert d_self == pytest.approx(full.self_distances(q).min(), abs=1e-10)


@pytest.mark.parametrize("world", ["moving", "arch", "points", "self"])
def test_coal_and_fcl_agree_on_the_new_pairs(tmp_path, robot, world):
    """Both engines give the same distances for moving, decomposed, point-cloud and self
    pairs (the cylinder-free scenes, where both are exact)."""
    if world == "moving":
        scene = moving_scene(tmp_path)
    elif world == "arch":
        scene = threaded_arch(tmp_path, True)
    elif world == "points":
        write_cloud(tmp_path, "scan.npy", cloud())
        text = "- {points: scan.npy, position: [0.25, 0.3, 0.5]}\n"
        scene = load_scene(write_file(tmp_path, "scene.yaml", text))
    else:
        scene = load_scene(None)
    coal_e = make_engine("coal", robot, scene, self_collision=world == "self")
    fcl_e = make_engine("fcl", robot, scene, self_collision=world == "self")
    assert coal_e.self_pairs == fcl_e.self_pairs
    for k, q in enumerate(random_qs(robot, 5, seed=6)):
        for e in (coal_e, fcl_e):
            e.set_time(1.7 * k)
        a, b = coal_e.distance_table(q), fcl_e.distance_table(q)
        apart = (a > 1e-6) & (b > 1e-6)
        assert np.allclose(a[apart], b[apart], atol=1e-8, rtol=0)
        assert np.allclose(coal_e.self_distances(q), fcl_e.self_distances(q), atol=1e-8)
        ea, eb = coal_e.evaluate(q), fcl_e.evaluate(q)
        assert ea[1] == pytest.approx(eb[1], abs=1e-8) and ea[3] == pytest.approx(eb[3], abs=1e-8)


# ---------------------------------------------------------------------------- bad values
BAD = [
    ("- {sphere: {radius: 1}, motion: {type: spiral}}\n", "obstacles[0].motion.type", "spiral"),
    ("- {sphere: {radius: 1}, motion: 3}\n", "obstacles[0].motion", "expected a mapping"),
    ("- {sphere: {radius: 1}, motion: path.txt}\n", "obstacles[0].motion", "allowed: .yaml"),
    ("- {sphere: {radius: 1}, motion: nothere.csv}\n", "obstacles[0].motion", "not found"),
    (
        "- {sphere: {radius: 1}, position: [0, 0, 0], motion: {type: waypoints, times: [0],"
        " points: [[0, 0, 0]]}}\n",
        "obstacles[0].position",
        "not allowed together with motion",
    ),
    (
        "- {sphere: {radius: 1}, motion: {type: circle, center: [0, 0, 0], axis_a: [1, 0, 0],"
        " axis_b: [0, 1, 0], radius: -1, duration: 5}}\n",
        "obstacles[0].motion",
        "radius",
    ),
    (
        "- {sphere: {radius: 1}, motion: {type: waypoints, times: [0, 0], "
        "points: [[0, 0, 0], [1, 0, 0]]}}\n",
        "obstacles[0].motion",
        "strictly increasing",
    ),
    (
        "- {sphere: {radius: 1}, motion: {type: waypoints, times: [0], points: [[0, 0, 0]],"
        " speed: 3}}\n",
        "obstacles[0].motion.speed",
        "unknown key",
    ),
    (
        "- {sphere: {radius: 1}, motion: {type: rectangle, duration: 4}}\n",
        "obstacles[0].motion.corners",
        "missing",
    ),
    ("- {sphere: {radius: 1}, motion: bad.csv}\n", "line 2", "not a number"),
    ("- {sphere: {radius: 1}, spin: [0, 1]}\n", "obstacles[0].spin", "3 numbers"),
    ("- {sphere: {radius: 1}, spin: [0, .inf, 0]}\n", "obstacles[0].spin", "non-finite"),
    ("- {sphere: {radius: 1}, decompose: true}\n", "obstacles[0].decompose", "only for mesh"),
    ("- {points: flat.xyz, decompose: true}\n", "obstacles[0].decompose", "only for mesh"),
    ("- {mesh: arch.stl, decompose: maybe}\n", "obstacles[0].decompose", "expected true"),
    ("- {mesh: arch.stl, decompose: {threshold: 2}}\n", "decompose.threshold", "[0.01, 1]"),
    ("- {mesh: arch.stl, decompose: {max_hulls: 0}}\n", "decompose.max_hulls", ">= 1"),
    ("- {mesh: arch.stl, decompose: {seed: 1}}\n", "decompose.seed", "unknown key"),
    ("- {mesh: arch.stl, convex_decomposition: true}\n", "convex_decomposition", "decompose"),
    ("- {points: empty.xyz}\n", "obstacles[0].points", "empty"),
    ("- {points: empty.npy}\n", "obstacles[0].points", "empty"),
    ("- {points: flat.xyz}\n", "obstacles[0].points", "no volume"),
    ("- {points: three.csv}\n", "obstacles[0].points", "3 points"),
    ("- {points: wide.npy}\n", "obstacles[0].points", "N x 3"),
    ("- {points: nan.xyz}\n", "obstacles[0].points", "non-finite"),
    ("- {points: words.xyz}\n", "obstacles[0].points", "not a number"),
    ("- {points: scan.pcd}\n", "obstacles[0].points", "allowed: .ply"),
    ("- {points: missing.ply}\n", "obstacles[0].points", "not found"),
    ("- {points: 3}\n", "obstacles[0].points", "file path"),
]


@pytest.mark.parametrize(("text", "field", "problem"), BAD)
def test_bad_new_keys_give_one_line_naming_file_and_field(tmp_path, text, field, problem):
    """Each bad value of the new keys is a one-line SceneError (exit 2) naming file and field."""
    (tmp_path / "arch.stl").write_bytes(ARCH.read_bytes())
    (tmp_path / "empty.xyz").write_text("# nothing\n")
    np.save(tmp_path / "empty.npy", np.zeros((0, 3)))
    np.save(tmp_path / "wide.npy", np.zeros((5, 4)))
    (tmp_path / "flat.xyz").write_text("0 0 0\n1 0 0\n0 1 0\n1 1 0\n0.5 0.5 0\n")
    (tmp_path / "three.csv").write_text("x,y,z\n0,0,0\n1,0,0\n0,1,0\n")
    (tmp_path / "nan.xyz").write_text("0 0 0\n1 0 0\n0 1 0\nnan 1 1\n")
    (tmp_path / "words.xyz").write_text("0 0 0\n1 zero 0\n")
    (tmp_path / "bad.csv").write_text("t,x,y,z\n0,a,0,0\n")
    (tmp_path / "path.txt").write_text("")
    path = write_file(tmp_path, "scene.yaml", text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    msg = str(info.value)
    assert "\n" not in msg and str(path) in msg and field in msg and problem in msg, msg
    assert isinstance(info.value, InputError) and info.value.exit_code == 2


# ------------------------------------------------------------------------ shipped scenes
@pytest.mark.parametrize(
    ("name", "parts", "moving"),
    [
        ("arch", 3, False),
        ("arch_hull", 1, False),
        ("moving_ball", 1, True),
        ("two_obstacles", 1, False),
    ],
)
def test_shipped_beyond_scenes_load(robot, name, parts, moving):
    """The scenes of the beyond worlds load, and the arm at home is clear of them at t = 0."""
    scene = load_scene(SCENES / f"{name}.yaml")
    assert scene.moving == moving and len(scene.obstacles[0].parts) == parts
    engine = make_engine("coal", robot, scene)
    engine.set_time(0.0)
    assert engine.evaluate(robot.home)[1] > 0.05
