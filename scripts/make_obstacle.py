"""Generate the shipped obstacle meshes under meshes/scenes/ (deterministic).

- ``obstacle.stl``: the default scene's rock (below);
- ``arch.stl``: a gate for the "beyond" worlds (:func:`arch`): a non-convex Π whose opening
  an end-effector path can pass through; its one convex hull closes the opening, its convex
  decomposition (``decompose: true``) does not.

A knobbly rock about 0.14 x 0.11 x 0.13 m, centred on its own origin: an
icosphere (subdivision 2, 162 vertices; its hull has 89, which keeps distance queries
cheap) whose radius is modulated by a fixed sum
of smooth lobes and one deep dent, so the shape is clearly non-convex (the
collision world uses its convex hull, the paper's choice). No random numbers:
the same file comes out on every machine. Binary STL written by hand (no
timestamps in the header).

    .venv/bin/python scripts/make_obstacle.py [OUT.stl]    # the rock only, to OUT.stl
    .venv/bin/python scripts/make_obstacle.py              # every mesh, into meshes/scenes/
"""

from __future__ import annotations

import struct
import sys
from pathlib import Path

import numpy as np
import trimesh

SCENES = Path(__file__).resolve().parent.parent / "meshes" / "scenes"
OUT = SCENES / "obstacle.stl"
ARCH_OUT = SCENES / "arch.stl"
#: The arch [m]: opening width (x) and height (z), bar thickness, depth (y, the passage axis).
ARCH_OPENING = (0.26, 0.26)
ARCH_BAR = 0.05
ARCH_DEPTH = 0.06
SEMI_AXES = np.array([0.060, 0.052, 0.056])  # [m] before the lobes
LOBES = [  # (direction, amplitude, sharpness): knobs (+) and dents (-)
    ((1.0, 0.3, 0.4), 0.45, 10.0),
    ((-0.6, 0.8, 0.1), 0.40, 9.0),
    ((0.2, -0.5, 0.9), 0.42, 12.0),
    ((-0.4, -0.7, -0.6), 0.35, 8.0),
    ((0.5, 0.4, -0.8), 0.38, 11.0),
    ((0.0, -1.0, 0.1), -0.45, 3.0),  # a deep dent
    ((-0.2, 0.3, 1.0), -0.30, 4.0),  # and a shallower one
]


def rock() -> trimesh.Trimesh:
    """Return the rock mesh (metres, centred at the origin)."""
    ball = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    u = ball.vertices / np.linalg.norm(ball.vertices, axis=1, keepdims=True)
    radius = np.ones(len(u))
    for direction, amplitude, sharpness in LOBES:
        d = np.asarray(direction) / np.linalg.norm(direction)
        radius += amplitude * np.maximum(u @ d, 0.0) ** sharpness
    radius += 0.04 * np.sin(5 * u[:, 0]) * np.cos(4 * u[:, 1]) * np.sin(3 * u[:, 2] + 1)
    vertices = u * radius[:, None] * SEMI_AXES
    return trimesh.Trimesh(vertices - vertices.mean(axis=0), ball.faces, process=False)


def arch() -> trimesh.Trimesh:
    """Return the arch: a Π-shaped gate, origin at the centre of its opening [m].

    The opening spans x in [-w/2, w/2] and z in [-h/2, h/2] (``ARCH_OPENING`` = (w, h)); two
    legs of width ``ARCH_BAR`` flank it and a lintel of the same thickness spans its top; the
    bottom is open. The passage axis is y (depth ``ARCH_DEPTH``, centred on y = 0). Outer
    size: (w + 2 bar) x depth x (h + bar).
    """
    w, h = ARCH_OPENING[0] / 2, ARCH_OPENING[1] / 2
    W, T = w + ARCH_BAR, h + ARCH_BAR
    xs, zs = (-W, -w, w, W), (-h, h, T)
    grid = np.array([[x, z] for z in zs for x in xs])  # 12 outline vertices in the x-z plane

    def at(i: int, j: int) -> int:
        return j * 4 + i

    quads = [(0, 0), (2, 0), (0, 1), (1, 1), (2, 1)]  # two legs, three lintel cells
    tri = []
    for i, j in quads:
        a, b, c, d = at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)
        tri += [(a, b, c), (a, c, d)]
    # Extrude along the profile normal, then turn the profile (x, y') into the x-z plane.
    mesh = trimesh.creation.extrude_triangulation(grid, np.array(tri), ARCH_DEPTH)
    v = mesh.vertices
    verts = np.c_[v[:, 0], v[:, 2] - ARCH_DEPTH / 2, v[:, 1]]  # (x, z, e) -> (x, e, z)
    out = trimesh.Trimesh(verts, mesh.faces[:, ::-1], process=True)  # the swap mirrors
    out.fix_normals()
    return out


def write_stl(mesh: trimesh.Trimesh, path: Path, title: str = "default obstacle") -> None:
    """Write a binary STL with a fixed header."""
    tri = mesh.vertices[mesh.faces].astype(np.float32)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    record = np.zeros(len(tri), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    record["n"], record["v"] = normals, tri
    header = f"baornn {title} (scripts/make_obstacle.py)".encode().ljust(80, b" ")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(header + struct.pack("<I", len(tri)) + record.tobytes())


def _report(mesh: trimesh.Trimesh, out: Path) -> None:
    hull = mesh.convex_hull
    print(
        f"{out}: {len(mesh.faces)} faces, extents {np.round(mesh.extents, 4).tolist()} m, "
        f"volume {mesh.volume:.6f} m^3 (hull {hull.volume:.6f}), watertight {mesh.is_watertight}"
    )


def main() -> None:
    """Write the meshes and print their size and convexity."""
    if len(sys.argv) > 1:
        out = Path(sys.argv[1])
        write_stl(rock(), out)
        _report(rock(), out)
        return
    for mesh, out, title in ((rock(), OUT, "default obstacle"), (arch(), ARCH_OUT, "arch")):
        write_stl(mesh, out, title)
        _report(mesh, out)


if __name__ == "__main__":
    main()
