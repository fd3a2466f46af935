"""A robot with many collision links (TIAGo: 61, most on the base or the held fingers).

The coal engine's shortcuts must stay exact there: links that no controlled joint moves
are queried once, and the near set proves the far link–obstacle pairs farther by a bound
from the last query and the joint motion since. Both are checked against the exhaustive
minimum (every pair, no culling, no static shortcut) on a random walk with jumps.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from baornn_cli.geometry.convex import gjk_distance
from baornn_cli.geometry.engines import make_engine
from baornn_cli.inputs.scene import load_scene
from baornn_cli.robot.loader import load_robot

DATA = Path(__file__).parent / "data"
TIAGO = DATA / "robots" / "tiago" / "urdf" / "tiago.urdf"


def _exhaustive(robot, scene, q: np.ndarray) -> float:  # type: ignore[no-untyped-def]
    """Minimum over every link-ball pair: numpy GJK from each posed hull to the ball's centre,
    minus its radius (no coal, no culling)."""
    ball = scene.obstacles[0]
    centre = ball.pose[:3, 3][None, :]
    T = robot.fk(q)[0][robot.collision_frames]
    return (
        min(
            gjk_distance(np.asarray(link.hull, float) @ Ti[:3, :3].T + Ti[:3, 3], centre)[0]
            for link, Ti in zip(robot.collision_links, T, strict=True)
        )
        - ball.radius
    )


def test_near_set_and_static_links_give_the_exhaustive_minimum() -> None:
    """On TIAGo with a ball, evaluate's d_min equals the minimum over every link-obstacle
    pair, computed independently, step after step of a random walk with jumps."""
    robot = load_robot(TIAGO)
    scene = load_scene(DATA / "tiago_scene.yaml")
    engine = make_engine("coal", robot, scene)
    assert engine._cull and engine._static[1] >= 0  # both shortcuts are in use
    rng = np.random.default_rng(11)
    q = np.array([0.15, 1.0, 0.3, -1.0, 1.6, 0.5, 0.5, 0.0])
    for step in range(150):
        sigma = 0.01 if step % 50 else 0.4
        q = np.clip(q + rng.normal(0, sigma, robot.n_joints), robot.lower, robot.upper)
        d = engine.evaluate(q)[1]
        assert d == pytest.approx(_exhaustive(robot, scene, q), abs=1e-8)


def test_a_scene_of_primitives_caches_without_trimesh() -> None:
    """A ball's cached scene holds plain arrays: unpickling it needs no trimesh (whose
    import made a warm start of such a scene seconds slower)."""
    scene = load_scene(DATA / "tiago_scene.yaml")
    assert b"trimesh" not in pickle.dumps(scene)
