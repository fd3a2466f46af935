"""Make the small public robot descriptions under tests/data/robots from their packages.

Run once by hand, with the ``example-robot-data`` wheel unpacked (``pip download
--no-deps example-robot-data`` then unzip): ``python scripts/make_robot_fixtures.py
UNPACKED_WHEEL_DIR``. Tests never fetch anything; they read the files this wrote.

Each URDF keeps its links, joints, limits and collision origins; ``<visual>``, Gazebo
and transmission elements are dropped, and every collision mesh is replaced by a
simplified convex hull (at most :data:`MAX_VERTICES` of its hull's vertices, chosen by
farthest-point sampling, mesh scale applied) written as a small binary STL next to it
and referenced by a relative path. So the fixtures are the real robots' kinematics with
coarser collision shapes, a few hundred kB in all.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import trimesh
from lxml import etree

MAX_VERTICES = 32
OUT = Path(__file__).resolve().parents[1] / "tests" / "data" / "robots"
ROBOTS = {  # name: (URDF, SRDF or None, licence file or None, upstream, licence)
    "panda": (
        "panda_description/urdf/panda.urdf",
        "panda_description/srdf/panda.srdf",
        "panda_description/LICENSE",
        "frankaemika/franka_ros franka_description",
        "Apache-2.0",
    ),
    "z1": (
        "z1_description/urdf/z1.urdf",
        None,
        None,
        "unitreerobotics/unitree_ros z1_description",
        "MPL-2.0",
    ),
    "tiago": (
        "tiago_description/robots/tiago.urdf",
        None,
        None,
        "pal-robotics/tiago_robot tiago_description",
        "Apache-2.0",
    ),
}


def _hull(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    v = mesh.convex_hull.vertices
    if len(v) > MAX_VERTICES:  # farthest-point sampling keeps the extremes
        keep = [int(np.argmax(np.linalg.norm(v - v.mean(0), axis=1)))]
        d = np.linalg.norm(v - v[keep[0]], axis=1)
        while len(keep) < MAX_VERTICES:
            keep.append(int(np.argmax(d)))
            d = np.minimum(d, np.linalg.norm(v - v[keep[-1]], axis=1))
        v = v[keep]
    return trimesh.Trimesh(v).convex_hull


def _load(path: Path) -> trimesh.Trimesh:
    loaded = trimesh.load(path, force="mesh")
    return loaded if isinstance(loaded, trimesh.Trimesh) else trimesh.util.concatenate(loaded)


def make(root: Path, name: str) -> None:
    urdf, srdf, licence, upstream, spdx = ROBOTS[name]
    share = root / "cmeel.prefix" / "share"
    out = OUT / name
    (out / "meshes").mkdir(parents=True, exist_ok=True)
    tree = etree.parse(str(root / "cmeel.prefix/share/example-robot-data/robots" / urdf))
    for tag in ("visual", "gazebo", "transmission"):
        for el in tree.getroot().iter(tag):
            el.getparent().remove(el)
    for link in tree.getroot().iter("link"):
        for k, mesh in enumerate(link.iterfind("collision/geometry/mesh")):
            src = share / mesh.get("filename").removeprefix("package://")
            m = _load(src)
            scale = mesh.get("scale")
            if scale:
                m.apply_scale(np.array([float(x) for x in scale.split()]))
                del mesh.attrib["scale"]
            rel = f"meshes/{link.get('name')}_{k}.stl"
            _hull(m).export(out / rel)
            mesh.set("filename", f"../{rel}")
    (out / "urdf").mkdir(exist_ok=True)
    tree.write(str(out / "urdf" / f"{name}.urdf"), xml_declaration=True, encoding="utf-8")
    if srdf is not None:
        (out / "srdf").mkdir(exist_ok=True)
        text = (root / "cmeel.prefix/share/example-robot-data/robots" / srdf).read_text()
        (out / "srdf" / f"{name}.srdf").write_text(text)
    if licence is not None:
        text = (root / "cmeel.prefix/share/example-robot-data/robots" / licence).read_text()
        (out / "LICENSE").write_text(text)
    (out / "README.md").write_text(
        f"# {name}\n\nFrom the `example-robot-data` package (upstream: {upstream}); "
        f"licence: {spdx}.\n\nSimplified by `scripts/make_robot_fixtures.py`: visuals dropped, "
        f"each collision mesh replaced by a convex hull of at most {MAX_VERTICES} vertices, "
        "meshes referenced by relative paths.\n"
    )


if __name__ == "__main__":
    for robot in ROBOTS:
        make(Path(sys.argv[1]), robot)
