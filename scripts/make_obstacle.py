"""Generate the default scene's obstacle, meshes/scenes/obstacle.stl (deterministic).

A knobbly rock about 0.14 x 0.11 x 0.13 m, centred on its own origin: an
icosphere (subdivision 2, 162 vertices; its hull has 89, which keeps distance queries
cheap) whose radius is modulated by a fixed sum
of smooth lobes and one deep dent, so the shape is clearly non-convex (the
collision world uses its convex hull, the paper's choice). No random numbers:
the same file comes out on every machine. Binary STL written by hand (no
timestamps in the header).

    .venv/bin/python scripts/make_obstacle.py [OUT.stl]
"""

from __future__ import annotations

import struct
import sys
from pathlib import Path

import numpy as np
import trimesh

OUT = Path(__file__).resolve().parent.parent / "meshes" / "scenes" / "obstacle.stl"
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


def write_stl(mesh: trimesh.Trimesh, path: Path) -> None:
    """Write a binary STL with a fixed header."""
    tri = mesh.vertices[mesh.faces].astype(np.float32)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    record = np.zeros(len(tri), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    record["n"], record["v"] = normals, tri
    header = b"baornn default obstacle (scripts/make_obstacle.py)".ljust(80, b" ")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(header + struct.pack("<I", len(tri)) + record.tobytes())


def main() -> None:
    """Write the obstacle and print its size and convexity."""
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else OUT
    mesh = rock()
    write_stl(mesh, out)
    hull = mesh.convex_hull
    print(
        f"{out}: {len(mesh.faces)} faces, extents {np.round(mesh.extents, 4).tolist()} m, "
        f"volume {mesh.volume:.6f} m^3 (hull {hull.volume:.6f}), watertight {mesh.is_watertight}"
    )


if __name__ == "__main__":
    main()
