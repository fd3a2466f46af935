"""Collision geometry of URDF links as point sets in the link frame (trimesh loads meshes).

Meshes (STL, OBJ, DAE) are loaded whole, scaled and placed by their ``<origin>``;
primitives are tessellated *circumscribed*, so their polytope contains the true
shape and distances computed on it never overestimate the true ones (boxes are
exact: their 8 corners). Several ``<collision>`` elements of a link are merged.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import unquote, urlparse

import numpy as np

from baornn_cli.errors import ModelError
from baornn_cli.geometry.convex import convex_hull
from baornn_cli.robot.urdf import GeometrySpec

if TYPE_CHECKING:
    import trimesh

CYLINDER_SECTIONS = 32
SPHERE_SUBDIVISIONS = 2


@dataclass(frozen=True, slots=True)
class LinkGeometry:
    """Geometry of one link, in the link frame.

    Attributes:
        name: URDF link name.
        points: All collision vertices of the link [m], shape (V, 3).
        hull: Vertices of their convex hull [m], shape (H, 3): the link's collision shape.
        vertices: Display mesh vertices [m], shape (V', 3).
        faces: Display mesh triangles (indices into ``vertices``), shape (F, 3).
    """

    name: str
    points: np.ndarray
    hull: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray


def mesh_candidates(filename: str, urdf: Path, package_paths: Sequence[Path]) -> list[Path]:
    """Return the paths where a URDF mesh ``filename`` may be, in search order.

    ``package://NAME/rest`` is looked up as ``D/NAME/rest`` and, when ``D`` itself is
    named ``NAME``, as ``D/rest``, for ``D`` the URDF's directory and each of its
    parents, then each of ``package_paths``. ``file://`` URIs and absolute paths are
    used as they are; other paths are relative to the URDF's directory.

    Args:
        filename: The ``filename`` attribute of a ``<mesh>``.
        urdf: The URDF file.
        package_paths: Extra directories to search for ``package://`` packages.
    """
    base = urdf.resolve().parent
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://") :].partition("/")
        dirs = [base, *base.parents, *(Path(p).resolve() for p in package_paths)]
        out: list[Path] = []
        for d in dirs:
            out.append(d / package / rest)
            if d.name == package:
                out.append(d / rest)
        return out
    if filename.startswith("file://"):
        return [Path(unquote(urlparse(filename).path))]
    p = Path(filename)
    return [p if p.is_absolute() else base / p]


def resolve_mesh(filename: str, urdf: Path, package_paths: Sequence[Path]) -> Path:
    """Return the existing file a URDF mesh ``filename`` refers to.

    Raises:
        ModelError: If no candidate exists; names the resolved path(s) searched and, for a
            ``package://`` URI, suggests ``--package-path``.
    """
    candidates = mesh_candidates(filename, urdf, package_paths)
    for c in candidates:
        if c.is_file():
            return c
    if len(candidates) == 1:
        where = str(candidates[0])
    else:
        where = f"searched {', '.join(str(c) for c in candidates)}"
    hint = ""
    if filename.startswith("package://"):
        package = filename[len("package://") :].partition("/")[0]
        hint = (
            f"; give --package-path DIR (run-file key package_paths), DIR being the directory "
            f"that holds the package folder '{package}/'"
        )
    raise ModelError(f"{urdf}: mesh file not found: '{filename}' ({where}){hint}")


def _load_mesh(path: Path, urdf: Path) -> trimesh.Trimesh:
    import trimesh  # deferred: a cached robot needs no mesh loading

    try:
        mesh = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise ModelError(f"{urdf}: cannot load mesh {path} ({type(exc).__name__}: {exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.vertices) == 0:
        raise ModelError(f"{urdf}: mesh {path} has no triangles")
    return mesh


def _circumscribed_cylinder(radius: float, length: float) -> trimesh.Trimesh:
    import trimesh

    grow = 1.0 / np.cos(np.pi / CYLINDER_SECTIONS)  # polygon edges touch the circle
    return trimesh.creation.cylinder(
        radius=radius * grow, height=length, sections=CYLINDER_SECTIONS
    )


def _circumscribed_sphere(radius: float) -> trimesh.Trimesh:
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=SPHERE_SUBDIVISIONS, radius=1.0)
    inradius = float(np.min(np.einsum("ij,ij->i", s.face_normals, s.triangles[:, 0])))
    return trimesh.Trimesh(s.vertices * (radius / inradius), s.faces, process=False)


def geometry_mesh(
    spec: GeometrySpec, urdf: Path, package_paths: Sequence[Path]
) -> tuple[np.ndarray, np.ndarray]:
    """Return (vertices, faces) of one collision element in the link frame.

    The vertices are both what distances use (a box's 8 corners, a primitive's
    circumscribed tessellation, or the mesh vertices) and, with ``faces``, a display mesh.
    """
    import trimesh

    if spec.kind == "mesh":
        mesh = _load_mesh(resolve_mesh(spec.filename, urdf, package_paths), urdf)
        verts = np.asarray(mesh.vertices, dtype=float) * spec.scale
        faces = np.asarray(mesh.faces, dtype=np.int64)
    elif spec.kind == "box":
        box = trimesh.creation.box(extents=spec.size)  # exactly the 8 corners
        verts, faces = np.asarray(box.vertices, dtype=float), np.asarray(box.faces)
    elif spec.kind == "cylinder":
        cyl = _circumscribed_cylinder(float(spec.size[0]), float(spec.size[1]))
        verts, faces = np.asarray(cyl.vertices, dtype=float), np.asarray(cyl.faces)
    else:  # sphere (the loader allows nothing else)
        sph = _circumscribed_sphere(float(spec.size[0]))
        verts, faces = np.asarray(sph.vertices, dtype=float), np.asarray(sph.faces)
    R, t = spec.origin[:3, :3], spec.origin[:3, 3]
    return verts @ R.T + t, faces.astype(np.int64)


def link_geometry(
    name: str, specs: Sequence[GeometrySpec], urdf: Path, package_paths: Sequence[Path]
) -> LinkGeometry:
    """Merge all collision elements of link ``name`` into one :class:`LinkGeometry`."""
    verts, faces = [], []
    offset = 0
    for spec in specs:
        v, f = geometry_mesh(spec, urdf, package_paths)
        verts.append(v)
        faces.append(f + offset)
        offset += len(v)
    merged = np.vstack(verts)
    try:
        hull = convex_hull(merged).vertices
    except ValueError as exc:
        raise ModelError(f"{urdf}: collision link '{name}': {exc}") from None
    return LinkGeometry(
        name=name,
        points=merged,
        hull=hull,
        vertices=merged.copy(),
        faces=np.vstack(faces),
    )
