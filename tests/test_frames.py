"""read_frames takes the obstacles the run metadata names, moving ones at their /tf pose."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baornn_cli.runlog.frames import read_frames
from baornn_cli.runlog.writer import Recorder, StaticScene

CUBE_V = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) * 0.1
CUBE_F = np.array([[0, 1, 2], [1, 3, 2], [4, 6, 5], [5, 6, 7]])


def _log(path: Path, meta: dict) -> None:
    static = StaticScene(
        frame_names=("base", "arm"),
        link_meshes=[("arm", CUBE_V, CUBE_F)],
        obstacles=[("box", CUBE_V + 0.5, CUBE_F), ("ball", CUBE_V, CUBE_F)],
        moving_obstacles=("ball",),
    )
    with Recorder(path, {"ts": 0.02, **meta}, static) as rec:
        for k in range(5):
            ball = np.array([0.1 * k, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0])  # translation, quaternion
            rec.write_step(k, 0.02 * k, np.zeros(2), np.zeros(3), [0.0, 0.0, 0.0], 0.0, 0.1,
                           np.array([0.1]), 0.0, True, 0.0, 0.0, 1.0,
                           transforms=np.tile(np.eye(1, 7, 6), (2, 1)),
                           obstacle_transforms=ball[None],
                           obstacle_distances=np.array([0.3, 0.2]))  # fmt: skip


def test_obstacles_are_those_of_the_metadata_moving_ones_at_their_last_pose(
    tmp_path: Path,
) -> None:
    """Both obstacles, though the moving one is locked to a /tf frame (which the id-based
    guess excludes as a link's); no link mesh."""
    path = tmp_path / "run.mcap"
    _log(path, {"obstacles": ["box", "ball"]})
    fr = read_frames(path)
    tris = {n: fr.obstacle_triangles[np.array(fr.obstacle_names) == n] for n in fr.obstacle_names}
    assert set(tris) == {"obstacle/box", "obstacle/ball"}
    np.testing.assert_allclose(tris["obstacle/box"], (CUBE_V + 0.5)[CUBE_F], atol=1e-12)
    last = CUBE_V + np.array([0.4, 2.0, 3.0])  # the ball's pose at the last frame
    np.testing.assert_allclose(tris["obstacle/ball"], last[CUBE_F], atol=1e-12)
    assert "obstacle/ball" in fr.frame_names


def test_only_the_listed_obstacles_are_taken(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    _log(path, {"obstacles": ["box"]})
    assert set(read_frames(path).obstacle_names) == {"obstacle/box"}
