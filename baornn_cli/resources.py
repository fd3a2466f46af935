"""Locate the data shipped with baornn (robot model, meshes, trajectories).

In a wheel the data lives in ``baornn_cli/data/``; in a checkout (editable
install) it lives at the repository root. Both are searched, wheel first.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """Return the directory of shipped data ``name`` ("meshes" or "trajectories").

    Args:
        name: Top-level data directory name.

    Raises:
        FileNotFoundError: If neither the wheel nor the checkout layout has it.
    """
    for candidate in (_PACKAGE_DIR / "data" / name, _PACKAGE_DIR.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"baornn data directory '{name}' is missing from the installation")


def default_urdf() -> Path:
    """Return the path of the shipped KUKA LBR iiwa 14 URDF."""
    return data_dir("meshes") / "iiwa14" / "iiwa14.urdf"


def default_scene() -> Path:
    """Return the path of the shipped default scene (one obstacle in front of the arm)."""
    return data_dir("meshes") / "scenes" / "default.yaml"


def builtin_trajectories() -> dict[str, Path]:
    """Return the shipped trajectories by name (file stem), e.g. ``circle``."""
    root = data_dir("trajectories")
    return {p.stem: p for p in sorted(root.iterdir()) if p.suffix in (".yaml", ".yml", ".csv")}
