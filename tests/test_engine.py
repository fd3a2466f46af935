"""Geometry engines (coal and fcl) against each other and against independent references.

Every scene here is a small YAML file written into a temporary directory and read by
``load_scene``; the references (brute force, analytic formulas, yourdfpy) are built from
those YAML specs directly, not from what the scene loader or the engines made of them.
"""

from __future__ import annotations

import math
import shutil
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
import yourdfpy
from conftest import MemorySink, random_q, short_experiment, write_file
from scipy.optimize import minimize
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation
from test_collision import brute_distance, intersects

from baornn_cli.errors import ConfigError
from baornn_cli.geometry.coal_engine import CoalEngine
from baornn_cli.geometry.engine import ENGINES, Engine, pose_transforms
from baornn_cli.geometry.engines import make_engine
from baornn_cli.inputs.resources import default_scene, default_urdf
from baornn_cli.inputs.scene import Scene, load_scene
from baornn_cli.robot.loader import load_robot
from baornn_cli.robot.model import Robot
from baornn_cli.sim.loop import simulate

DATA = Path(__file__).parent / "data"
ARM = DATA / "mypkg" / "urdf" / "arm.urdf"
SNAKE = DATA / "mypkg" / "urdf" / "snake11.urdf"
MIXED = DATA / "mixed.urdf"
ROCK = default_scene().parent / "obstacle.stl"

KINDS = ("mesh", "box", "sphere", "capsule", "cylinder")
ROBOTS = {"iiwa": None, "arm": ARM, "snake": SNAKE}
N_CONFIGS = 100
#: Agreement of two exact distances, and of coal with the references [m].
TOL = 1e-9
#: Largest amount by which fcl's circumscribed 32-gon prism undercuts a cylinder of radius 1.
PRISM = 1 / math.cos(math.pi / 32) - 1

#: One obstacle of each shape per robot, close to where its links sweep (YAML scene specs).
OBSTACLES = {
    "iiwa": {
        "mesh": {
            "mesh": "obstacle.stl",
            "position": [0.05, 0.25, 0.55],
            "rpy": [0.4, -0.3, 1.1],
            "scale": [2.0, 1.5, 2.5],
        },
        "box": {
            "box": {"size": [0.3, 0.2, 0.25]},
            "position": [0.3, 0.2, 0.6],
            "rpy": [0.2, 0.5, -0.3],
        },
        "sphere": {"sphere": {"radius": 0.15}, "position": [0.0, -0.35, 0.6]},
        "capsule": {
            "capsule": {"radius": 0.08, "length": 0.4},
            "position": [-0.3, 0.1, 0.5],
            "rpy": [1.0, 0.3, 0.2],
        },
        "cylinder": {
            "cylinder": {"radius": 0.1, "length": 0.35},
            "position": [0.25, -0.25, 0.7],
            "rpy": [0.6, -0.8, 0.1],
        },
    },
    "arm": {
        "mesh": {
            "mesh": "obstacle.stl",
            "position": [0.0, 0.2, 0.45],
            "rpy": [0.4, -0.3, 1.1],
            "scale": 2.0,
        },
        "box": {
            "box": {"size": [0.15, 0.15, 0.15]},
            "position": [0.22, 0.15, 0.7],
            "rpy": [0.2, 0.5, -0.3],
        },
        "sphere": {"sphere": {"radius": 0.13}, "position": [-0.2, -0.2, 0.6]},
        "capsule": {
            "capsule": {"radius": 0.05, "length": 0.3},
            "position": [-0.15, 0.2, 0.6],
            "rpy": [1.0, 0.3, 0.2],
        },
        "cylinder": {
            "cylinder": {"radius": 0.1, "length": 0.25},
            "position": [0.15, -0.25, 0.65],
            "rpy": [0.6, -0.8, 0.1],
        },
    },
    "snake": {
        "mesh": {
            "mesh": "obstacle.stl",
            "position": [0.1, 0.15, 0.45],
            "rpy": [0.4, -0.3, 1.1],
            "scale": 1.5,
        },
        "box": {
            "box": {"size": [0.2, 0.15, 0.2]},
            "position": [0.25, 0.0, 0.5],
            "rpy": [0.2, 0.5, -0.3],
        },
        "sphere": {"sphere": {"radius": 0.1}, "position": [-0.15, -0.2, 0.6]},
        "capsule": {
            "capsule": {"radius": 0.05, "length": 0.3},
            "position": [-0.2, 0.15, 0.4],
            "rpy": [1.0, 0.3, 0.2],
        },
        "cylinder": {
            "cylinder": {"radius": 0.08, "length": 0.25},
            "position": [0.15, -0.25, 0.55],
            "rpy": [0.6, -0.8, 0.1],
        },
    },
}


# ------------------------------------------------------------------ set-up helpers
@cache
def robot_named(name: str) -> Robot:
    return load_robot(ROBOTS[name])


@pytest.fixture(scope="module")
def scene_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("scenes")
    shutil.copy(ROCK, d / "obstacle.stl")
    return d


def write_scene(directory: Path, name: str, obstacles: dict[str, dict]) -> Scene:
    """Write obstacles ``{name: spec}`` as a YAML scene file and load it."""
    text = yaml.safe_dump([{"name": k, **v} for k, v in obstacles.items()])
    return load_scene(write_file(directory, f"{name}.yaml", text))


def spec_pose(spec: dict) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and position of a YAML obstacle spec (scipy's extrinsic xyz = URDF rpy)."""
    R = Rotation.from_euler("xyz", spec.get("rpy", [0, 0, 0])).as_matrix()
    return R, np.asarray(spec.get("position", [0, 0, 0]), float)


def world_link(robot: Robot, engine: Engine, q: np.ndarray, link: int) -> np.ndarray:
    """World-frame hull vertices of collision link ``link`` at ``q`` (our FK)."""
    T = robot.fk(q)[0][robot.collision_frames[link]]
    return engine.link_hulls[link] @ T[:3, :3].T + T[:3, 3]


class Shape:
    """An obstacle rebuilt from its YAML spec: exact distance, contact and support queries."""

    def __init__(self, spec: dict) -> None:
        self.R, self.t = spec_pose(spec)
        self.kind = next(k for k in KINDS if k in spec)
        self.axis = self.R[:, 2]
        if self.kind == "mesh":
            scale = np.broadcast_to(np.asarray(spec.get("scale", 1.0), float), (3,))
            mesh = trimesh.load(ROCK, force="mesh")
            self.points = (mesh.vertices * scale) @ self.R.T + self.t
            self.r = 0.0
        elif self.kind == "box":
            half = np.asarray(spec["box"]["size"], float) / 2
            corners = np.array(np.meshgrid(*([-1, 1],) * 3)).reshape(3, -1).T * half
            self.points = corners @ self.R.T + self.t
            self.r = 0.0
        else:
            self.r = float(spec[self.kind]["radius"])
            self.h = float(spec[self.kind].get("length", 0.0)) / 2
            # The core whose r-neighbourhood is the shape (cylinders: none, see below).
            self.points = self.t + np.outer([-self.h, self.h], self.axis)
            if self.kind == "sphere":
                self.points = self.t[None]

    def distance(self, A: np.ndarray) -> float:
        """Exact distance to the hull of A (disjoint; meshes/boxes/spheres/capsules)."""
        return brute_distance(A, self.points) - self.r

    def touches(self, A: np.ndarray) -> bool:
        """Whether the hull of A meets the shape (meshes/boxes/spheres/capsules)."""
        return intersects(A, self.points) or self.distance(A) <= 0

    # --- cylinders: analytic point distance, projection and support function
    def cyl_point_distance(self, x: np.ndarray) -> np.ndarray:
        """Distance of points x (..., 3) outside the cylinder (0 inside)."""
        z = (x - self.t) @ self.axis
        rho = np.linalg.norm(x - self.t - z[..., None] * self.axis, axis=-1)
        return np.hypot(np.maximum(np.abs(z) - self.h, 0), np.maximum(rho - self.r, 0))

    def cyl_project(self, x: np.ndarray) -> np.ndarray:
        """The point of the cylinder nearest x (x itself inside)."""
        z = (x - self.t) @ self.axis
        radial = x - self.t - z * self.axis
        rho = np.linalg.norm(radial)
        radial = radial * min(1.0, self.r / rho) if rho > 0 else radial
        return self.t + np.clip(z, -self.h, self.h) * self.axis + radial

    def cyl_min_support(self, n: np.ndarray) -> float:
        """min over the cylinder of n . x, for a unit vector n."""
        c = float(n @ self.axis)
        perp = float(np.linalg.norm(n - c * self.axis))  # not sqrt(1 - c^2): no cancellation
        return float(n @ self.t) - self.h * abs(c) - self.r * perp

    def cyl_bounds(
        self, A: np.ndarray, p_link: np.ndarray, p_obs: np.ndarray
    ) -> tuple[float, float]:
        """Rigorous bounds ``lower <= dist(hull A, cylinder) <= upper`` from a hint pair.

        Upper: the exact distance from hull A to a point of the cylinder (the hint's
        projection onto it). Lower: the width of the slab between the support planes of
        hull A and of the cylinder normal to a unit vector n, for the hint direction refined
        by maximising that (concave) width. Any n gives a valid lower bound; the best one
        gives the distance itself (convex duality), so the bounds meet.
        """
        y = self.cyl_project(p_obs)
        upper = brute_distance(A, y[None])
        n0 = (p_obs - p_link) / np.linalg.norm(p_obs - p_link)
        e1 = np.cross(n0, [1.0, 0, 0] if abs(n0[0]) < 0.9 else [0, 1.0, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n0, e1)

        def width(ab: np.ndarray) -> float:
            n = n0 + ab[0] * e1 + ab[1] * e2
            n = n / np.linalg.norm(n)
            return self.cyl_min_support(n) - float((A @ n).max())

        best = minimize(
            lambda ab: -width(ab),
            np.zeros(2),
            method="Nelder-Mead",
            options={
                "initial_simplex": [[0, 0], [1e-6, 0], [0, 1e-6]],
                "xatol": 1e-14,
                "fatol": 1e-16,
            },
        )
        return max(width(np.zeros(2)), width(best.x)), upper

    def cyl_prism(self, sides: int, circumscribed: bool = False) -> np.ndarray:
        """Vertices of a regular ``sides``-gon prism: inscribed (a subset of the cylinder), or
        circumscribed as the scene gives fcl (vertices at half-step angles, radius r/cos)."""
        step = 2 * np.pi / sides
        a = (np.arange(sides) + (0.5 if circumscribed else 0.0)) * step
        ring = np.c_[np.cos(a), np.sin(a)] * (
            self.r / math.cos(step / 2) if circumscribed else self.r
        )
        local = np.vstack([np.c_[ring, np.full(sides, z)] for z in (-self.h, self.h)])
        return local @ self.R.T + self.t


class World:
    """Both engines on one robot and one-obstacle scene, with their answers on random q."""

    def __init__(self, robot_name: str, kind: str, directory: Path) -> None:
        self.robot = robot_named(robot_name)
        self.spec = OBSTACLES[robot_name][kind]
        self.shape = Shape(self.spec)
        self.kind = kind
        self.scene = write_scene(directory, f"{robot_name}_{kind}", {kind: self.spec})
        self.coal = make_engine("coal", self.robot, self.scene)
        self.fcl = make_engine("fcl", self.robot, self.scene)
        seed = 1 + list(ROBOTS).index(robot_name) * 10 + KINDS.index(kind)
        self.Q = random_q(self.robot, np.random.default_rng(seed), N_CONFIGS)
        self.Dc = np.array([self.coal.link_distances(q) for q in self.Q])
        self.Df = np.array([self.fcl.link_distances(q) for q in self.Q])


@pytest.fixture(scope="module")
def worlds(scene_dir: Path):
    made: dict[tuple[str, str], World] = {}

    def get(robot_name: str, kind: str) -> World:
        if (robot_name, kind) not in made:
            made[robot_name, kind] = World(robot_name, kind, scene_dir)
        return made[robot_name, kind]

    return get


CASES = [(r, k) for r in ROBOTS for k in KINDS]
CASE_IDS = [f"{r}-{k}" for r, k in CASES]


# ------------------------------------------------------------------ 1. coal vs fcl
@pytest.mark.parametrize(("robot_name", "kind"), CASES, ids=CASE_IDS)
def test_engines_agree_on_link_distances(worlds, robot_name: str, kind: str) -> None:
    """On 100 random configurations, coal's and fcl's link distances agree to 1e-9 m where both
    are positive (cylinders: fcl <= coal <= fcl + r(1/cos(pi/32) - 1) + 1e-9, fcl's prism being
    circumscribed), and both report contact (<= 0) on the same pairs, except for pairs within
    1e-9 m of touching (cylinders: within the prism's slack). The scene is close enough that
    contacts and small distances (< 5 cm) both occur."""
    w = worlds(robot_name, kind)
    Dc, Df = w.Dc, w.Df
    assert Dc.shape == Df.shape == (N_CONFIGS, len(w.robot.collision_links))
    assert np.isfinite(Dc).all() and np.isfinite(Df).all()
    assert (Dc.min(axis=1) <= 0).sum() >= 2, "no configuration in contact: move the obstacle"
    assert ((Dc > 0) & (Dc < 0.05)).sum() >= 2, "no small distances: move the obstacle"
    both = (Dc > 0) & (Df > 0)
    slack = w.shape.r * PRISM if kind == "cylinder" else 0.0
    diff = Dc - Df
    assert diff[both].min() >= -TOL
    assert diff[both].max() <= slack + TOL
    # Contact classification: the same on every pair but those within tolerance of touching.
    coal_only = (Dc <= 0) & (Df > 0)
    fcl_only = (Df <= 0) & (Dc > 0)
    assert np.all(Df[coal_only] <= TOL), Df[coal_only]
    assert np.all(Dc[fcl_only] <= slack + TOL), Dc[fcl_only]
    # Per configuration: in contact for both, or (within the same tolerances) for neither.
    coal_hit, fcl_hit = Dc.min(axis=1) <= 0, Df.min(axis=1) <= 0
    assert np.all(Df.min(axis=1)[coal_hit & ~fcl_hit] <= TOL)
    assert np.all(Dc.min(axis=1)[fcl_hit & ~coal_hit] <= slack + TOL)


# ------------------------------------------------------------------ 2. coal vs references
#: Reference pairs per case: the nearest positive ones plus a few random others.
N_NEAR, N_OTHER = 20, 10


def _reference_pairs(w: World) -> list[tuple[int, int]]:
    pos = np.argwhere(w.Dc > 0).tolist()
    order = np.argsort(w.Dc[w.Dc > 0])
    rng = np.random.default_rng(0)
    rest = order[N_NEAR:]
    picked = list(order[:N_NEAR]) + list(rng.choice(rest, min(N_OTHER, len(rest)), replace=False))
    return [tuple(pos[i]) for i in picked]


@pytest.mark.parametrize(("robot_name", "kind"), CASES, ids=CASE_IDS)
def test_coal_matches_independent_references(worlds, robot_name: str, kind: str) -> None:
    """Coal's positive link distances equal independent references to 1e-9 m: brute force over
    hull features (meshes, boxes: obstacle vertices rebuilt from the STL and the YAML pose),
    brute force to the centre / axis segment minus the radius (spheres, capsules), and for
    cylinders rigorous analytic bounds (a point of the cylinder above, the slab of the support
    planes below) that meet to 1e-9; coal's contacts (<= 0) are real contacts (an LP finds a
    common point; cylinders: the inscribed 256-gon prism is met or within its slack)."""
    w = worlds(robot_name, kind)
    s = w.shape
    for n, li in _reference_pairs(w):
        n, li = int(n), int(li)
        A = world_link(w.robot, w.coal, w.Q[n], li)
        d = w.Dc[n, li]
        if kind == "cylinder":
            p_link, p_obs, dd = w.coal.closest_points(w.Q[n], li)
            assert dd == pytest.approx(d, abs=TOL)
            lower, upper = s.cyl_bounds(A, p_link, p_obs)
            assert lower - TOL <= d <= upper + TOL, (n, li, d, lower, upper)
            assert upper - lower <= TOL, (n, li, d, lower, upper)
            # and the analytic point distance of the hull's vertices never undercuts d
            assert s.cyl_point_distance(A).min() >= d - TOL
        else:
            assert not intersects(A, s.points), (n, li)  # the brute force needs disjoint hulls
            assert d == pytest.approx(s.distance(A), abs=TOL), (n, li)
    for n, li in np.argwhere(w.Dc <= 0).tolist():
        A = world_link(w.robot, w.coal, w.Q[n], li)
        if kind == "cylinder":
            prism = s.cyl_prism(256)
            ok = (
                intersects(A, prism)
                or brute_distance(A, prism) <= s.r * (1 - math.cos(math.pi / 256)) + TOL
            )
            assert ok, (n, li)
        else:
            assert s.touches(A), (n, li)


def test_fcl_distance_is_exact_at_a_known_configuration(scene_dir: Path) -> None:
    """Regression: at this iiwa configuration link_4's distance to the stretched rock is
    0.1692846148 m by brute force, and both engines give it to 1e-9 m. (python-fcl's GJK stops
    1.8e-7 m above it here; the fcl engine's certificate, with EXACT_TOL = 1e-6, accepted that
    until it was tightened to 1e-10.)"""
    robot = robot_named("iiwa")
    spec = OBSTACLES["iiwa"]["mesh"]
    scene = write_scene(scene_dir, "reproducer", {"rock": spec})
    q = np.array([0.219397, -0.205088, 2.713639, 1.902345, 1.75974, 0.718745, 2.107626])
    coal, fcl = make_engine("coal", robot, scene), make_engine("fcl", robot, scene)
    ref = Shape(spec).distance(world_link(robot, coal, q, 4))
    assert ref == pytest.approx(0.1692846148, abs=1e-10)
    assert coal.link_distances(q)[4] == pytest.approx(ref, abs=TOL)
    assert fcl.link_distances(q)[4] == pytest.approx(ref, abs=TOL)


def test_combined_scene_is_the_minimum_over_its_obstacles(worlds, scene_dir: Path) -> None:
    """A scene holding all five shapes at once gives, per link, the minimum of the one-shape
    scenes' distances (both engines; 1e-9 m where positive, contact where any is in contact)."""
    robot = robot_named("iiwa")
    scene = write_scene(scene_dir, "iiwa_all", OBSTACLES["iiwa"])
    singles = [worlds("iiwa", k) for k in KINDS]
    Q = singles[0].Q
    for name in ENGINES:
        engine = make_engine(name, robot, scene)
        D = np.array([engine.link_distances(q) for q in Q])
        each = np.array([[getattr(w, name).link_distances(q) for q in Q] for w in singles])
        ref = each.min(axis=0)
        pos = ref > TOL
        np.testing.assert_allclose(D[pos], ref[pos], rtol=0, atol=TOL)
        assert np.all(D[ref <= 0] <= TOL)
        assert (ref <= 0).any()
        assert len(np.unique(each.argmin(axis=0))) == len(KINDS)  # each is some link's nearest


# ------------------------------------------------------------------ 3. evaluate, witnesses
@pytest.mark.parametrize("engine_name", ENGINES)
def test_evaluate_is_ee_position_and_min_of_link_distances(
    worlds, scene_dir: Path, engine_name: str
) -> None:
    """evaluate(q) == (ee_position(q), min(link_distances(q)), argmin), queried one after the
    other at the same q (to the query-history tolerance, see history_tol), on the 100 random
    configurations of every robot and shape; x_ee equals our FK's robot.fk(q)[1] to 1e-12 m.
    Plus a box beside the iiwa's base, so that the (static) base-link pair is the minimum on
    some configurations and a moving link on others."""
    robot = robot_named("iiwa")
    base = {"box": {"size": [0.1, 0.1, 0.1]}, "position": [0.3, 0.0, 0.05]}
    cases = {
        **{
            f"{r}-{k}": (worlds(r, k).robot, getattr(worlds(r, k), engine_name), worlds(r, k).Q)
            for r, k in CASES
        },
        "iiwa-base": (
            robot,
            make_engine(engine_name, robot, write_scene(scene_dir, "base", {"base": base})),
            random_q(robot, np.random.default_rng(9), N_CONFIGS),
        ),
    }
    mismatches = {}
    for case, (robot, engine, Q) in cases.items():
        links = []
        kind = case.split("-")[1]
        for q in Q:
            D = engine.link_distances(q)
            x_ee, d, link, _ = engine.evaluate(q)
            links.append(link)
            tol = history_tol(engine_name, kind, d)
            second = np.partition(D, 1)[1] if len(D) > 1 else np.inf
            if second - D.min() > 2 * tol:  # a clear winner: the same link
                assert link == int(np.argmin(D)), (case, q.tolist())
            if abs(d - D.min()) > tol:
                count, worst = mismatches.get(case, (0, 0.0))
                mismatches[case] = count + 1, max(worst, abs(d - D.min()))
            assert np.array_equal(x_ee, engine.ee_position(q))
            np.testing.assert_allclose(x_ee, robot.fk(q)[1], rtol=0, atol=1e-12)
        if case == "iiwa-base":
            assert 0 in links and set(links) - {0}, links
    assert not mismatches, f"evaluate d != min(link_distances) (count, max |diff|): {mismatches}"


@pytest.mark.parametrize(("robot_name", "kind"), CASES, ids=CASE_IDS)
def test_closest_points_are_consistent_witnesses(worlds, robot_name: str, kind: str) -> None:
    """For every link on 40 random configurations and both engines: closest_points says contact
    exactly where link_distances does, and otherwise its distance is the link distance (1e-9 m),
    its witness points are d apart (1e-9 m) and lie on the link hull's and the obstacle's
    surfaces (1e-9 m, checked on hulls and shapes rebuilt from the specs; fcl's cylinder: its
    circumscribed prism), and the two engines' witness points agree (1e-9 m; cylinders, a prism
    in fcl, excepted)."""
    w = worlds(robot_name, kind)
    s = w.shape
    link_hulls = [ConvexHull(h) for h in w.coal.link_hulls]
    obstacle_hull = ConvexHull(s.points) if kind in ("mesh", "box") else None
    fcl_prism = ConvexHull(s.cyl_prism(32, circumscribed=True)) if kind == "cylinder" else None
    for n, q in enumerate(w.Q[:40]):
        poses = w.robot.fk(q)[0][w.robot.collision_frames]
        for li in range(w.coal.n_links):
            found = {}
            for engine in (w.coal, w.fcl):
                d_link = engine.link_distances(q)[li]
                p_link, p_obs, d = engine.closest_points(q, li)
                if d_link <= 0 or d <= 0:  # contact (EPA depths): both must say so
                    assert d <= 0 and d_link <= 0, (engine.name, n, li, d, d_link)
                    continue  # (contact witnesses: see the next test)
                assert d == pytest.approx(d_link, abs=TOL), (engine.name, n, li)
                assert np.linalg.norm(p_link - p_obs) == pytest.approx(d, abs=TOL)
                found[engine.name] = p_link, p_obs
                T = poses[li]
                local = (p_link - T[:3, 3]) @ T[:3, :3]
                assert _hull_offset(link_hulls[li], local) == pytest.approx(0, abs=TOL)
                if kind == "cylinder" and engine is w.coal:
                    assert _cylinder_offset(s, p_obs) == pytest.approx(0, abs=TOL)
                elif kind == "cylinder":  # fcl: on the circumscribed 32-gon prism
                    assert _hull_offset(fcl_prism, p_obs) == pytest.approx(0, abs=TOL)
                elif obstacle_hull is not None:
                    assert _hull_offset(obstacle_hull, p_obs) == pytest.approx(0, abs=TOL)
                else:  # sphere, capsule: r from the centre / axis segment
                    core = _point_segment(p_obs, s.points[0], s.points[-1])
                    assert core == pytest.approx(s.r, abs=TOL)
            if len(found) == 2 and kind != "cylinder":
                for a, b in zip(found["coal"], found["fcl"], strict=True):
                    np.testing.assert_allclose(a, b, rtol=0, atol=TOL, err_msg=f"{n=} {li=}")


@pytest.mark.parametrize("engine_name", ENGINES)
def test_contact_witness_points_are_the_depth_apart(worlds, engine_name: str) -> None:
    """In contact (d <= 0) closest_points' witness points are -d apart (1e-9 m), as they are d
    apart out of contact, for every shape and robot (all contact pairs of the 100 random
    configurations): the obstacle witness is on the obstacle's surface, not on its core."""
    bad = {}
    for robot_name, kind in CASES:
        w = worlds(robot_name, kind)
        engine = getattr(w, engine_name)
        for n, li in np.argwhere(w.Dc <= 0).tolist():
            p_link, p_obs, d = engine.closest_points(w.Q[n], li)
            if d <= 0:
                error = abs(np.linalg.norm(p_link - p_obs) + d)
                if error > TOL:
                    bad[robot_name, kind] = max(bad.get((robot_name, kind), 0.0), error)
    assert not bad, f"| |p_link - p_obs| + d | by case: {bad}"


def _point_segment(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from point x to segment a-b (a point if a == b)."""
    ab = b - a
    t = float(np.clip((x - a) @ ab / (ab @ ab), 0, 1)) if ab @ ab > 0 else 0.0
    return float(np.linalg.norm(x - a - t * ab))


def _hull_offset(hull: ConvexHull, x: np.ndarray) -> float:
    """Signed distance-like offset of x from a hull: 0 on its surface, > 0 outside."""
    return float((hull.equations[:, :3] @ x + hull.equations[:, 3]).max())


def _cylinder_offset(s: Shape, x: np.ndarray) -> float:
    """0 on the cylinder's surface, > 0 outside, < 0 inside."""
    z = float((x - s.t) @ s.axis)
    rho = float(np.linalg.norm(x - s.t - z * s.axis))
    outside = s.cyl_point_distance(x)
    return float(outside) if outside > 0 else max(abs(z) - s.h, rho - s.r)


def history_tol(engine_name: str, kind: str, d: float) -> float:
    """How much an answer may depend on the engine's query history [m].

    fcl keeps no state: none. coal warm-starts each pair's GJK from its last query (1.7 µs
    of 5.2 per iiwa query), so an answer can differ in its last bits: polytopes to
    rounding, curved shapes to the GJK tolerance, penetration depths to EPA's 1e-6 m.
    """
    if engine_name == "fcl":
        return 0.0
    if d <= 1e-9:
        return 1e-6
    return 1e-10 if kind in ("sphere", "capsule", "cylinder") else 1e-12


@pytest.mark.parametrize("engine_name", ENGINES)
def test_engine_answers_depend_on_query_history_only_to_rounding(worlds, engine_name: str) -> None:
    """An engine is a function of q up to history_tol: link_distances(q) gives the same value
    whatever was queried before (here: the same q twice in a row, and again after another
    configuration), on 30 configurations of every shape on the iiwa; fcl bit for bit."""
    changed = {}
    for kind in KINDS:
        w = worlds("iiwa", kind)
        engine = getattr(w, engine_name)
        for q, other in zip(w.Q[:30], w.Q[30:60], strict=True):
            first = engine.link_distances(q)
            again = engine.link_distances(q)
            engine.link_distances(other)
            later = engine.link_distances(q)
            for label, D in (("repeated", again), ("after another q", later)):
                diff = np.abs(D - first)
                for where, mask in (("positive", first > 1e-9), ("contact", first <= 1e-9)):
                    tol = history_tol(engine_name, kind, 1.0 if where == "positive" else 0.0)
                    if (diff[mask] > tol).any():
                        key = kind, label, where
                        changed[key] = max(changed.get(key, 0.0), float(diff[mask].max()))
    assert not changed, f"link_distances(q) changed with the query history (max |diff|): {changed}"


def test_coal_reads_the_last_query_again_only_at_an_equal_q(worlds) -> None:
    """After ``evaluate(q)`` (a query of all pairs), ``link_distances``, ``distance_table`` and
    ``closest_points`` at ``q`` read its results; the same array changed in place is another
    configuration and is queried anew (values as a query from scratch, to history_tol)."""
    w = worlds("iiwa", "mesh")
    engine: CoalEngine = w.coal
    q = w.Q[0].copy()
    _, d_min, link, _ = engine.evaluate(q)
    assert np.allclose(engine.link_distances(q), w.Dc[0], atol=1e-12, rtol=0)
    assert engine.distance_table(q)[link, 0] == d_min == engine.closest_points(q, link)[2]
    q[:] = w.Q[1]  # in place: the same object, another configuration
    assert np.allclose(engine.link_distances(q), w.Dc[1], atol=1e-12, rtol=0)
    engine.evaluate(w.Q[2])
    assert np.allclose(engine.distance_table(q)[:, 0], w.Dc[1], atol=1e-12, rtol=0)


# ------------------------------------------------------------------ 4. frame poses
FK_ROBOTS = {"iiwa": default_urdf(), "mixed": MIXED, "arm": ARM, "snake": SNAKE}


def pinocchio_poses(engine: CoalEngine, q: np.ndarray) -> np.ndarray:
    """Every robot frame's pose from pinocchio's FK (the coal engine's ``poses``)."""
    assert type(engine).poses is not Engine.poses, "coal has no pinocchio frame poses"
    return engine.poses(q)


@pytest.mark.parametrize("path", FK_ROBOTS.values(), ids=FK_ROBOTS.keys())
def test_pinocchio_frame_poses_match_our_fk_and_yourdfpy(path: Path) -> None:
    """Pinocchio's pose of every URDF frame (the coal engine's model, built from our compiled
    chain) equals our FK (robot.fk(q)[0]) and yourdfpy's get_transform to 1e-12, on 30 random
    configurations plus continuous joints far beyond +-pi (mixed.urdf has revolute, prismatic,
    continuous and fixed joints and a held side branch)."""
    robot = load_robot(path)
    engine = make_engine("coal", robot, Scene(()))
    assert isinstance(engine, CoalEngine)
    ref = yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)
    names = [j.name for j in robot.joints]
    Q = random_q(robot, np.random.default_rng(4), 30)
    wild = Q[:3].copy()
    wild[:, [j.type == "continuous" for j in robot.joints]] = [[7.5], [-11.0], [40.0]]
    for q in np.vstack([Q, wild]):
        ours = robot.fk(q)[0]
        pin_poses = pinocchio_poses(engine, q)
        assert pin_poses.shape == (len(robot.frame_names), 4, 4)
        ref.update_cfg(dict(zip(names, q, strict=True)))
        yours = np.array([ref.get_transform(f, robot.frame_names[0]) for f in robot.frame_names])
        np.testing.assert_allclose(pin_poses, ours, rtol=0, atol=1e-12)
        np.testing.assert_allclose(pin_poses, yours, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            engine.ee_position(q), ours[robot.ee_frame, :3, 3], rtol=0, atol=1e-12
        )


# ------------------------------------------------------------------ 5. penetration
def _through_link_4(kind: str, x: float) -> dict:
    """An obstacle centred at height 0.87 m (link_4 of the iiwa at home), x metres off its axis."""
    shape = {
        "mesh": {"mesh": "obstacle.stl"},
        "box": {"box": {"size": [0.1, 0.3, 0.06]}},
        "sphere": {"sphere": {"radius": 0.05}},
        "capsule": {"capsule": {"radius": 0.05, "length": 0.1}, "rpy": [1.5, 0, 0]},
        "cylinder": {"cylinder": {"radius": 0.05, "length": 0.1}, "rpy": [0, 1.2, 0]},
    }[kind]
    if kind == "mesh":  # the rock's own origin is not its centre: centre its hull
        c = trimesh.load(ROCK, force="mesh").vertices.mean(axis=0)
        return {**shape, "position": [float(x - c[0]), float(-c[1]), float(0.87 - c[2])]}
    return {**shape, "position": [x, 0.0, 0.87]}


@pytest.mark.parametrize("kind", KINDS)
def test_penetration_is_never_positive_and_deeper_is_more_negative(
    scene_dir: Path, kind: str
) -> None:
    """Each shape pushed into link_4 of the iiwa at home (its centre 0.10 m off the link's axis,
    then closer, down to 0.02 m): both engines give link_4 a distance <= 0, evaluate gives
    d_min <= 0 on link_4's side, and coal's value decreases strictly as the obstacle goes deeper
    (box: and its depth never exceeds the translation along x that separates them)."""
    robot = robot_named("iiwa")
    q = robot.home
    offsets = [0.1, 0.08, 0.06, 0.04, 0.02]
    coal_d = []
    for x in offsets:
        scene = write_scene(scene_dir, f"through_{kind}", {kind: _through_link_4(kind, x)})
        for name in ENGINES:
            engine = make_engine(name, robot, scene)
            D = engine.link_distances(q)
            assert D[4] <= 0, (name, x, D)
            _, d_min, link, _ = engine.evaluate(q)
            assert d_min <= 0 and link in (3, 4, 5), (name, x, d_min, link)
            if name == "coal":
                coal_d.append(D[4])
    assert np.all(np.diff(coal_d) < 0), coal_d
    if kind == "box":  # translating the box by this along +x separates it from link_4
        A = world_link(robot, make_engine("coal", robot, Scene(())), q, 4)
        for x, d in zip(offsets, coal_d, strict=True):
            assert -d <= A[:, 0].max() + 0.05 - x + TOL, (x, d)


# ------------------------------------------------------------------ 6. empty scene
@pytest.mark.parametrize("engine_name", ENGINES)
def test_empty_scene_is_infinitely_far(engine_name: str) -> None:
    """No obstacles: link_distances is +inf for every link, evaluate is (x_ee, inf, -1) with
    x_ee our FK's, closest_points gives NaN points and +inf (iiwa and the package:// arm)."""
    scene = load_scene(DATA / "empty_scene.yaml")
    assert scene.obstacles == ()
    for robot_name in ("iiwa", "arm"):
        robot = robot_named(robot_name)
        engine = make_engine(engine_name, robot, scene)
        for q in random_q(robot, np.random.default_rng(2), 5):
            D = engine.link_distances(q)
            assert D.shape == (len(robot.collision_links),) and np.isposinf(D).all()
            x_ee, d, link, _ = engine.evaluate(q)
            assert d == math.inf and link == -1
            np.testing.assert_allclose(x_ee, robot.fk(q)[1], rtol=0, atol=1e-12)
            p_link, p_obs, d = engine.closest_points(q, 1)
            assert d == math.inf and np.isnan(p_link).all() and np.isnan(p_obs).all()


@pytest.mark.parametrize("name", ENGINES)
@pytest.mark.parametrize("path", FK_ROBOTS.values(), ids=FK_ROBOTS.keys())
def test_transforms_are_the_poses_translation_and_quaternion(name: str, path: Path) -> None:
    """engine.transforms(q) (what /tf logs): each frame's translation and a unit quaternion
    (x, y, z, w) of its rotation; scipy's quaternion of our FK rotations, up to sign, 1e-12."""
    robot = load_robot(path)
    engine = make_engine(name, robot, Scene(()))
    for q in random_q(robot, np.random.default_rng(5), 20):
        poses = robot.fk(q)[0]
        tf = engine.transforms(q)
        assert tf.shape == (len(robot.frame_names), 7)
        np.testing.assert_allclose(tf[:, :3], poses[:, :3, 3], rtol=0, atol=1e-12)
        want = Rotation.from_matrix(poses[:, :3, :3]).as_quat()
        sign = np.sign(np.sum(tf[:, 3:] * want, axis=1, keepdims=True))
        np.testing.assert_allclose(tf[:, 3:], sign * want, rtol=0, atol=1e-12)


def test_pose_transforms_of_every_shepperd_branch() -> None:
    """pose_transforms picks the largest quaternion component: rotations by ~pi about x, y
    and z (each branch) and small ones (the trace branch) match scipy, up to sign."""
    rotvecs = np.array([[3.1, 0.1, 0.0], [0.0, 3.1, 0.2], [0.1, 0.0, 3.1], [0.01, -0.02, 0.03]])
    poses = np.tile(np.eye(4), (4, 1, 1))
    poses[:, :3, :3] = Rotation.from_rotvec(rotvecs).as_matrix()
    poses[:, :3, 3] = np.arange(12).reshape(4, 3)
    tf = pose_transforms(poses)
    want = Rotation.from_rotvec(rotvecs).as_quat()
    sign = np.sign(np.sum(tf[:, 3:] * want, axis=1, keepdims=True))
    np.testing.assert_allclose(tf[:, 3:], sign * want, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(tf[:, :3], poses[:, :3, 3])


# ------------------------------------------------------------------ 7. a short run
class FrameSink(MemorySink):
    """A memory sink that asks for frames every step (so poses and witnesses are logged)."""

    def frame_due(self, t: float) -> bool:
        return True

    def write_step(self, *args: object, **fields: object) -> None:
        super().write_step(*args, **fields)
        row = self.rows[-1]
        row["transforms"], row["closest"] = np.array(row["transforms"]), np.array(row["closest"])


RUNS = {
    "default": {},
    "two_obstacles": {"scene": str(DATA / "two_obstacles.yaml")},
    "snake": {"urdf": str(SNAKE), "scene": str(DATA / "snake_scene.yaml")},
}


@pytest.mark.parametrize("overrides", RUNS.values(), ids=RUNS.keys())
def test_short_run_is_the_same_with_either_engine(overrides: dict) -> None:
    """A 0.3 s run (301 control steps) of the default controller gives the same joint path
    (1e-9), logged link distances and minimum distance (1e-9 m) and frame transforms (1e-9;
    a quaternion up to its sign) with
    coal and with fcl; each engine's logged witness points are the logged d_min apart."""
    sinks = {}
    for name in ENGINES:
        exp = short_experiment(engine=name, duration=0.3, **overrides)
        assert exp.engine.name == name
        sinks[name] = FrameSink()
        result = simulate(exp, sinks[name])
        assert result.status == "complete" and result.steps == 301
    coal, fcl = sinks["coal"], sinks["fcl"]
    for key in ("q", "link_distances", "min_distance"):
        np.testing.assert_allclose(coal.column(key), fcl.column(key), rtol=0, atol=1e-9)
    tf = {n: s.column("transforms") for n, s in sinks.items()}  # quaternions: q and -q alike
    sign = np.sign(np.sum(tf["coal"][..., 3:] * tf["fcl"][..., 3:], axis=-1, keepdims=True))
    np.testing.assert_allclose(tf["coal"][..., :3], tf["fcl"][..., :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(tf["coal"][..., 3:], sign * tf["fcl"][..., 3:], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(coal.column("accepted"), fcl.column("accepted"))
    for sink in sinks.values():
        gap = np.linalg.norm(np.diff(sink.column("closest"), axis=1)[:, 0], axis=1)
        np.testing.assert_allclose(gap, sink.column("min_distance"), rtol=0, atol=1e-9)


# ------------------------------------------------------------------ 8. engine names
def test_unknown_engine_is_a_config_error_naming_the_allowed_ones() -> None:
    """make_engine("nope", ...) raises ConfigError naming the bad name and every allowed engine."""
    with pytest.raises(ConfigError) as err:
        make_engine("nope", robot_named("arm"), Scene(()))
    message = str(err.value)
    assert "nope" in message
    assert all(name in message for name in ENGINES)


def test_evaluate_reuses_a_query_at_the_same_q_unless_forgotten(monkeypatch) -> None:
    """A second evaluate at the q just queried makes no computeDistances call (same answer);
    after forget() it queries again; a query elsewhere in between means a new one at q."""
    import pinocchio as pin

    engine = make_engine("coal", load_robot(), load_scene(None))
    calls = []
    compute = pin.computeDistances

    def counted(*args: object) -> int:
        calls.append(len(args))
        return compute(*args)

    monkeypatch.setattr(pin, "computeDistances", counted)
    q = engine.robot.home + 0.1
    first = engine.evaluate(q)
    assert engine.evaluate(q.copy()) == first and len(calls) == 1  # by value, not identity
    engine.forget()
    assert engine.evaluate(q) == first and len(calls) == 2
    engine.evaluate(q + 0.01)
    again = engine.evaluate(q)  # a new query (GJK starts from the last one's guess: to 1e-12)
    assert len(calls) == 4 and again[1] == pytest.approx(first[1], abs=1e-12)
