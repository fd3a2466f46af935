"""The wheel carries its data: `baornn inspect --json` and a short run work outside the checkout."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed_wheel(tmp_path_factory) -> Path:
    """Build the wheel and unpack it into a fresh directory (dependencies from this venv)."""
    dist = tmp_path_factory.mktemp("dist")
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(dist), str(ROOT)],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    if proc.returncode != 0:
        pytest.fail(f"wheel build failed: {proc.stderr[-2000:]}")
    (wheel,) = dist.glob("baornn-*.whl")
    target = tmp_path_factory.mktemp("site")
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        assert "baornn_cli/data/meshes/iiwa14/iiwa14.urdf" in names
        assert "baornn_cli/data/trajectories/circle.yaml" in names
        assert "baornn_cli/foxglove-layout.json" in names
        zf.extractall(target)
    return target


def _run(site: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(site))
    code = "import sys, baornn_cli.cli.app as c; sys.argv[0] = 'baornn'; c.main()"
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        check=False,
        timeout=300,
    )


def test_inspect_from_the_wheel_outside_the_checkout(installed_wheel: Path, tmp_path: Path):
    """Outside the repo, the unpacked wheel finds its URDF, meshes and scene (not the checkout)."""
    proc = _run(installed_wheel, tmp_path, "inspect", "--json")
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["urdf"].startswith(str(installed_wheel))
    assert info["ee_position"] == pytest.approx([0, 0, 1.306])
    assert info["obstacles"] and info["min_distance"] > 0


def test_short_run_from_the_wheel(installed_wheel: Path, tmp_path: Path):
    """`baornn run --traj circle` resolves the built-in name from the wheel and writes a log."""
    proc = _run(
        installed_wheel, tmp_path, "run", "--traj", "circle", "--duration", "0.05", "--quiet"
    )
    assert proc.returncode == 0, proc.stderr
    assert list((tmp_path / "runs").glob("circle-*.mcap"))


def test_the_wheel_metadata_describes_the_package(installed_wheel: Path):
    """What `pip show` and an index page show: the summary, the extras (`docs`, `pandas`,
    `cluster`, `dev`), the README as the Markdown long description, and no project URLs (the
    project has no public address, so none is made up)."""
    (meta,) = installed_wheel.glob("baornn-*.dist-info/METADATA")
    head, _, body = meta.read_text(encoding="utf-8").partition("\n\n")
    fields = [line.split(": ", 1) for line in head.splitlines()]
    assert not [value for key, value in fields if key in ("Project-URL", "Home-page")]
    assert ["Description-Content-Type", "text/markdown"] in fields
    extras = {value for key, value in fields if key == "Provides-Extra"}
    assert extras == {"docs", "pandas", "cluster", "dev"}
    assert any(key == "Summary" and "BAORNN" in value for key, value in fields)
    assert body.strip() == (ROOT / "README.md").read_text(encoding="utf-8").strip()
