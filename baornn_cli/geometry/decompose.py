"""Convex decomposition of non-convex meshes (CoACD), cached on disk.

A mesh obstacle with ``decompose: true`` (or ``{threshold: t, max_hulls: n}``) collides as the
union of convex parts instead of its one hull: its distance is the minimum over the parts.
CoACD (``coacd`` on PyPI) takes seconds, so each result is stored in
``<cache>/coacd/<key>.npz``, ``<cache>`` being the baornn cache directory
(:func:`baornn_cli.cache.cache_dir`: ``$BAORNN_CACHE_DIR``, else ``$XDG_CACHE_HOME/baornn``,
else ``~/.cache/baornn``; ``BAORNN_CACHE_DIR=off`` disables it and every load decomposes
again). The key is a hash of the mesh file's bytes, the parameters and the coacd version.
Deleting the directory is always safe. CoACD's own console log is silenced; while it runs
one progress line goes to the ``progress`` callback.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.cache import cache_dir

#: Default CoACD concavity threshold (its own default), dimensionless, in (0, 1].
DEFAULT_THRESHOLD = 0.05

#: Seed of CoACD's tree search: the same parts on every run.
SEED = 0


@dataclass(frozen=True, slots=True)
class DecomposeParams:
    """CoACD parameters.

    Attributes:
        threshold: Concavity threshold in (0, 1]; smaller gives more, tighter parts.
        max_hulls: Upper bound on the number of parts; -1 for none.
    """

    threshold: float = DEFAULT_THRESHOLD
    max_hulls: int = -1


def decomposition_dir() -> Path | None:
    """Directory of cached decompositions, or None when the cache is off."""
    root = cache_dir()
    return None if root is None else root / "coacd"


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("coacd")
    except PackageNotFoundError:  # pragma: no cover - installed with baornn
        return "unknown"


def decompose_mesh(
    mesh_file: Path,
    vertices: np.ndarray,
    faces: np.ndarray,
    params: DecomposeParams,
    progress: Callable[[str], None] | None = None,
) -> list[np.ndarray]:
    """Convex parts of a mesh, each as its vertices in the mesh's frame [m].

    Args:
        mesh_file: The mesh file (its bytes key the cache).
        vertices: The mesh's vertices as read from ``mesh_file`` [m], shape (V, 3).
        faces: Its triangles, shape (F, 3).
        params: CoACD parameters.
        progress: Called once with a one-line message before CoACD runs (not on a cache hit).

    Returns:
        The parts' vertices, each shape (P_i, 3), P_i ≥ 4, unscaled mesh frame.

    Raises:
        RuntimeError: If CoACD returns no part with volume.
    """
    digest = hashlib.sha256(Path(mesh_file).read_bytes())
    digest.update(repr((params.threshold, params.max_hulls, SEED, _version())).encode())
    key = digest.hexdigest()[:32]
    folder = decomposition_dir()
    entry = None if folder is None else folder / f"{key}.npz"
    if entry is not None:
        try:
            with np.load(entry, allow_pickle=False) as data:
                n = int(data["count"])
                return [np.array(data[f"part{i}"], dtype=float) for i in range(n)]
        except Exception:  # a miss: absent or unreadable
            pass
    if progress is not None:
        progress(
            f"decomposing {mesh_file.name} into convex parts (CoACD, threshold "
            f"{params.threshold:g}); cached in {folder if folder is not None else 'nowhere (off)'}"
        )
    parts = _run_coacd(vertices, faces, params)
    if entry is not None:
        try:
            entry.parent.mkdir(parents=True, exist_ok=True)
            tmp = entry.with_name(f"{key}.{os.getpid()}.tmp.npz")
            arrays: dict[str, Any] = {f"part{i}": p for i, p in enumerate(parts)}
            np.savez(tmp, count=np.array(len(parts)), **arrays)
            os.replace(tmp, entry)
        except OSError:
            pass
    return parts


def _run_coacd(
    vertices: np.ndarray, faces: np.ndarray, params: DecomposeParams
) -> list[np.ndarray]:
    import coacd  # deferred: only decomposed meshes need it

    coacd.set_log_level("off")
    mesh = coacd.Mesh(np.asarray(vertices, float), np.asarray(faces, np.int64))
    result = coacd.run_coacd(
        mesh, threshold=params.threshold, max_convex_hull=params.max_hulls, seed=SEED
    )
    parts = [np.asarray(v, dtype=float).reshape(-1, 3) for v, _ in result]
    parts = [p for p in parts if len(p) >= 4 and np.ptp(p, axis=0).min() > 0]
    if not parts:
        raise RuntimeError("CoACD returned no convex part with volume")
    return parts
