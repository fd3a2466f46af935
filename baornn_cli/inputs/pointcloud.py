"""Point-cloud obstacles: the ``points:`` key of a scene file (a scan's convex hull).

Formats (by suffix, relative to the scene file), points in the obstacle frame [m]:

- ``.ply``: the vertices of a PLY file (a point cloud or a mesh; faces are ignored);
- ``.xyz``: one point a line, ``x y z`` separated by blanks or commas (``#`` comments);
- ``.csv``: one point a line, ``x,y,z``; an optional first line ``x,y,z`` is a header;
- ``.npy``: a NumPy array of shape (N, 3).

The obstacle's collision geometry is the convex hull of the points; a cloud with fewer than
four points, non-finite values, or no volume (all points on a plane or a line) is an error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.errors import SceneError, where

POINT_SUFFIXES = (".ply", ".xyz", ".csv", ".npy")
"""File suffixes a ``points:`` value may have."""


def read_points(src: Path, at: str, spec: Any) -> tuple[np.ndarray, Path]:
    """Read a point-cloud file named by a scene's ``points:`` value.

    Args:
        src: The scene file (the path is relative to it; messages name it).
        at: The field, e.g. ``obstacles[2].points``.
        spec: The value: a file path.

    Returns:
        ``(points (N, 3) [m], resolved file)``; N ≥ 4, finite (volume is checked by the hull).

    Raises:
        SceneError: One line naming the file and field.
    """
    prefix = where(src, at)
    if not isinstance(spec, str) or not spec:
        raise SceneError(
            f"{prefix}: expected a file path (allowed: {', '.join(POINT_SUFFIXES)}), got {spec!r}"
        )
    path = (src.parent / Path(spec).expanduser()).resolve()
    suffix = path.suffix.lower()
    if suffix not in POINT_SUFFIXES:
        raise SceneError(
            f"{prefix}: unsupported point-cloud format {path.suffix!r} "
            f"(allowed: {', '.join(POINT_SUFFIXES)})"
        )
    if not path.is_file():
        raise SceneError(f"{prefix}: point-cloud file not found: {path}")
    try:
        pts = _read(path, suffix)
    except SceneError:
        raise
    except Exception as exc:  # numpy, trimesh and text parsing raise many kinds
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise SceneError(f"{prefix}: cannot read {path} ({detail})") from exc
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise SceneError(
            f"{prefix}: {path} holds an array of shape {list(pts.shape)} (allowed: N x 3 points)"
        )
    if len(pts) == 0:
        raise SceneError(
            f"{prefix}: {path} is empty (allowed: at least 4 points spanning a volume)"
        )
    if not np.isfinite(pts).all():
        raise SceneError(f"{prefix}: {path} has non-finite coordinates")
    if len(pts) < 4:
        raise SceneError(
            f"{prefix}: {path} has {len(pts)} points (allowed: at least 4 spanning a volume)"
        )
    return pts, path


def _read(path: Path, suffix: str) -> np.ndarray:
    if suffix == ".npy":
        arr = np.load(path, allow_pickle=False)
        return np.asarray(arr, dtype=float)
    if suffix == ".ply":
        import trimesh  # deferred: only mesh and PLY obstacles need it

        loaded: Any = trimesh.load(path, process=False)
        verts = getattr(loaded, "vertices", None)
        if verts is None:  # a scene of several geometries
            verts = np.vstack([g.vertices for g in loaded.geometry.values()])
        return np.asarray(verts, dtype=float).reshape(-1, 3)
    rows = []
    for n, line in enumerate(path.read_text(encoding="utf-8-sig").splitlines(), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        cells = text.replace(",", " ").split()
        if n == 1 and suffix == ".csv" and [c.lower() for c in cells] == ["x", "y", "z"]:
            continue
        if len(cells) != 3:
            raise ValueError(f"line {n}: {len(cells)} values (allowed: x, y, z)")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise ValueError(f"line {n}: not a number in {text!r}") from None
    return np.array(rows, dtype=float).reshape(-1, 3)
