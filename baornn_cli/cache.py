"""An on-disk cache of loaded robots and scenes, so a run starts without re-reading meshes.

Loading a URDF and its meshes (yourdfpy, trimesh) and computing link hulls (scipy) costs
about half a second, most of it importing those libraries; a cache entry brings the result
back in milliseconds. An entry is keyed by what was loaded (the resolved arguments), this
version of baornn and the source files of the modules that build it; it stores the input
files it was built from with their sizes and modification times, and any change to one of
them (or to the code) makes it a miss and rebuilds it.

The directory is ``$BAORNN_CACHE_DIR``, else ``$XDG_CACHE_HOME/baornn``, else
``~/.cache/baornn``; ``BAORNN_CACHE_DIR=off`` disables the cache. It keeps the
:data:`MAX_ENTRIES` most recently written entries (a few MB). Deleting the directory is
always safe. A cache that cannot be read or written is skipped silently: it only ever
saves time. Convex decompositions of scene meshes (``decompose:``) are kept apart, in
``<cache>/coacd/`` (:mod:`baornn_cli.geometry.decompose`), keyed by the mesh bytes and the
parameters, and are not pruned.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TypeVar

from baornn_cli import __version__

T = TypeVar("T")

#: Entries kept; writing one more deletes the oldest (edited inputs leave stale entries).
MAX_ENTRIES = 64

#: Modules whose code shapes what is cached: a change to one invalidates every entry.
_BUILDERS = (
    "cache.py",
    "geometry/convex.py",
    "robot/kinematics.py",
    "robot/link_geometry.py",
    "robot/model.py",
    "robot/loader.py",
    "robot/end_effector.py",
    "robot/semantics.py",
    "robot/srdf.py",
    "inputs/scene.py",
    "inputs/shapes.py",
    "inputs/motion.py",
    "inputs/trajectory.py",
    "inputs/trajectory_files.py",
    "inputs/curves.py",
    "inputs/pointcloud.py",
    "inputs/userfiles.py",
    "geometry/decompose.py",
    "robot/urdf.py",
)


def cache_dir() -> Path | None:
    """The cache directory, or None when disabled (``BAORNN_CACHE_DIR=off``)."""
    env = os.environ.get("BAORNN_CACHE_DIR")
    if env is not None:
        return None if env.strip().lower() in ("", "off", "0", "none") else Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "baornn"


def _stamp(path: Path) -> tuple[str, int, int]:
    st = path.stat()
    return str(path), st.st_size, st.st_mtime_ns


def _key(kind: str, args: Sequence[object]) -> str:
    here = Path(__file__).parent
    code = [_stamp(here / name) for name in _BUILDERS]
    text = repr((kind, tuple(args), __version__, code))
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def cached(kind: str, args: Sequence[object], build: Callable[[], tuple[T, list[Path]]]) -> T:
    """Return ``build()``'s object from the cache, or build it and store it.

    Args:
        kind: What is built (``"robot"``, ``"scene"``): the entry's file-name prefix.
        args: Everything ``build`` depends on besides its input files (resolved paths,
            names), with stable ``repr``.
        build: Returns the object and the input files it read (their stamps validate
            the entry). Its exceptions propagate; nothing is stored then.
    """
    root = cache_dir()
    if root is None:
        return build()[0]
    entry = root / f"{kind}-{_key(kind, args)}.pkl"
    try:
        with entry.open("rb") as f:
            stamps, obj = pickle.load(f)
        if all(_stamp(Path(p)) == (p, size, mtime) for p, size, mtime in stamps):
            return obj
    except Exception:  # a miss: absent, stale, unreadable or from other code
        pass
    obj, files = build()
    try:
        root.mkdir(parents=True, exist_ok=True)
        tmp = entry.with_suffix(f".{os.getpid()}.tmp")
        with tmp.open("wb") as f:
            pickle.dump(([_stamp(Path(p).resolve()) for p in files], obj), f)
        os.replace(tmp, entry)
        _prune(root)
    except OSError:
        pass
    return obj


def _prune(root: Path) -> None:
    """Delete all but the :data:`MAX_ENTRIES` newest entries."""
    entries = sorted(root.glob("*.pkl"), key=lambda p: p.stat().st_mtime_ns, reverse=True)
    for old in entries[MAX_ENTRIES:]:
        old.unlink(missing_ok=True)
