"""The load cache: hits return the same robot and scene, any input change rebuilds them."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from baornn_cli import cache
from baornn_cli.inputs.scene import load_scene
from baornn_cli.robot.loader import load_robot

DATA = Path(__file__).parent / "data"


@pytest.fixture
def cache_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    d = tmp_path / "cache"
    monkeypatch.setenv("BAORNN_CACHE_DIR", str(d))
    return d


def _entries(d: Path, kind: str) -> list[Path]:
    return sorted(d.glob(f"{kind}-*.pkl"))


def test_robot_is_built_once_then_read_back(cache_dir: Path, tmp_path: Path) -> None:
    """A second load of the same URDF reads the entry: equal arrays, the given path kept."""
    pkg = tmp_path / "mypkg"
    shutil.copytree(DATA / "mypkg", pkg)
    urdf = pkg / "urdf" / "arm.urdf"
    first = load_robot(urdf)
    (entry,) = _entries(cache_dir, "robot")
    stamp = entry.stat().st_mtime_ns
    second = load_robot(urdf)
    assert entry.stat().st_mtime_ns == stamp  # not rewritten: a hit
    assert second.urdf_path == urdf
    for a, b in zip(first.collision_links, second.collision_links, strict=True):
        np.testing.assert_array_equal(a.hull, b.hull)
    np.testing.assert_array_equal(first.chain.fk(first.home), second.chain.fk(second.home))


def test_a_changed_mesh_rebuilds_the_robot(cache_dir: Path, tmp_path: Path) -> None:
    """Editing a mesh the URDF uses (same name) gives the new geometry, not the cached one."""
    pkg = tmp_path / "mypkg"
    shutil.copytree(DATA / "mypkg", pkg)
    urdf = pkg / "urdf" / "arm.urdf"
    before = load_robot(urdf).collision_links[0].hull
    mesh = pkg / "meshes" / "cube.obj"
    mesh.write_text(mesh.read_text().replace("v 0.5", "v 1.5", 1))  # one corner moves out in x
    os.utime(mesh, ns=(1, mesh.stat().st_mtime_ns + 10**9))  # a distinct stamp
    after = load_robot(urdf).collision_links[0].hull
    assert after[:, 0].max() == pytest.approx(3 * before[:, 0].max())


def test_scene_cache_follows_the_scene_file(cache_dir: Path, tmp_path: Path) -> None:
    """A scene is read back while unchanged; moving an obstacle in the file is seen at once."""
    scene = tmp_path / "s.yaml"
    scene.write_text("obstacles:\n  - {name: b, sphere: {radius: 0.1}, position: [1, 0, 0]}\n")
    assert load_scene(scene).obstacles[0].pose[0, 3] == 1.0
    scene.write_text("obstacles:\n  - {name: b, sphere: {radius: 0.1}, position: [2, 0, 0]}\n")
    os.utime(scene, ns=(1, scene.stat().st_mtime_ns + 10**9))
    loaded = load_scene(scene)
    assert loaded.obstacles[0].pose[0, 3] == 2.0 and loaded.path == scene


def test_off_disables_and_an_unwritable_directory_is_skipped(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """BAORNN_CACHE_DIR=off writes nothing; a cache under a file (unwritable) still loads."""
    monkeypatch.setenv("BAORNN_CACHE_DIR", "off")
    assert cache.cache_dir() is None
    assert load_robot().n_joints == 7
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("BAORNN_CACHE_DIR", str(blocker / "cache"))
    assert load_robot().n_joints == 7


def test_a_corrupt_entry_is_a_miss(cache_dir: Path) -> None:
    """A damaged entry (e.g. a half-written file) is rebuilt, never an error."""
    load_robot()
    (entry,) = _entries(cache_dir, "robot")
    entry.write_bytes(b"not a pickle")
    assert load_robot().n_joints == 7
    assert entry.read_bytes() != b"not a pickle"


def test_a_cached_start_imports_no_mesh_library(cache_dir: Path) -> None:
    """With the cache warm, preparing a default run imports neither trimesh nor scipy."""
    code = (
        "import sys\n"
        "from baornn_cli.inputs.config import load_run_config\n"
        "from baornn_cli.sim.loop import prepare\n"
        "prepare(load_run_config(None, {'traj': 'circle'}))\n"
        "print(sorted(m for m in ('trimesh', 'yourdfpy', 'scipy') if m in sys.modules))\n"
    )
    env = {**os.environ, "BAORNN_CACHE_DIR": str(cache_dir)}
    cold = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    warm = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert cold.returncode == 0 and warm.returncode == 0, cold.stderr + warm.stderr
    assert "trimesh" in cold.stdout
    assert warm.stdout.strip() == "[]"


def test_the_cache_keeps_only_the_newest_entries(
    cache_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Past MAX_ENTRIES, writing an entry deletes the oldest: the cache does not grow."""
    monkeypatch.setattr(cache, "MAX_ENTRIES", 3)
    for i in range(5):
        assert cache.cached("thing", (i,), lambda i=i: (i, [])) == i
    assert len(list(cache_dir.glob("*.pkl"))) == 3
    assert cache.cached("thing", (4,), lambda: (-1, [])) == 4  # the newest is still there
