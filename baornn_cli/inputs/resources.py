"""Locate the data shipped with baornn (robot model, meshes, trajectories).

In a wheel the data lives in ``baornn_cli/data/``; in a checkout (editable
install) it lives at the repository root. Both are searched, wheel first.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parents[1]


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


def _shipped_name(path: Path) -> str:
    return path.relative_to(path.parents[2]).as_posix()  # the same in a wheel and a checkout


def _is(path: Path | None, shipped: Path) -> bool:
    return path is None or (Path(path).is_file() and Path(path).resolve() == shipped.resolve())


def is_default_urdf(path: Path | None) -> bool:
    """Whether a URDF option means the shipped iiwa 14 (None, or that file)."""
    return _is(path, default_urdf())


def is_default_scene(path: Path | None) -> bool:
    """Whether a scene option means the shipped default scene (None, or that file)."""
    return _is(path, default_scene())


def foreign_robot_scene(urdf: Path | None, scene: Path | None) -> str | None:
    """What to tell a user whose own robot gets the shipped scene (no ``--scene``), or None.

    The shipped rock is placed for the shipped iiwa 14; the text follows "the scene is".
    """
    if scene is not None or is_default_urdf(urdf):
        return None
    return (
        f"{describe_scene(None)}, placed for the shipped iiwa 14; give your robot's scene "
        "with --scene (a file holding [] for none)"
    )


def describe_urdf(path: Path | None) -> str:
    """Say which robot a run or ``inspect`` uses: the shipped iiwa 14, or the file.

    Args:
        path: The URDF option (None: the default).
    """
    shipped = default_urdf()
    if _is(path, shipped):
        return f"the shipped KUKA LBR iiwa 14 ({_shipped_name(shipped)})"
    return str(path)


def describe_scene(path: Path | None) -> str:
    """Say which scene a run or ``inspect`` uses: the shipped default, or the file.

    Args:
        path: The scene option (None: the default).

    Returns:
        ``"the shipped default scene (meshes/scenes/default.yaml)"`` for None or the shipped
        file itself, else the path as given.
    """
    shipped = default_scene()
    if _is(path, shipped):
        return f"the shipped default scene ({_shipped_name(shipped)})"
    return str(path)


def builtin_trajectories() -> dict[str, Path]:
    """Return the shipped trajectories by name (file stem), e.g. ``circle``."""
    root = data_dir("trajectories")
    return {p.stem: p for p in sorted(root.iterdir()) if p.suffix in (".yaml", ".yml", ".csv")}
