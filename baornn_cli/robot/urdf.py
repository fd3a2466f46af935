"""Read a URDF file into plain, validated records (yourdfpy stays in here).

Only the structure is read: links, joints, origins, axes, limits and the collision
geometry *descriptions*. Mesh files are loaded by :mod:`baornn_cli.robot.link_geometry`,
so a missing or broken mesh gets our own error message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from baornn_cli.errors import ModelError

if TYPE_CHECKING:
    import yourdfpy

SUPPORTED_JOINTS = ("revolute", "continuous", "prismatic", "fixed")
GEOMETRIES = ("mesh", "box", "cylinder", "sphere")


@dataclass(frozen=True, slots=True)
class GeometrySpec:
    """One ``<collision>`` element of a link.

    Attributes:
        kind: ``"mesh"``, ``"box"``, ``"cylinder"`` or ``"sphere"``.
        origin: Pose of the geometry in the link frame, shape (4, 4).
        filename: Mesh file name as written in the URDF (``kind == "mesh"``), else "".
        scale: Mesh scale per axis, shape (3,).
        size: Box edge lengths [m], shape (3,); cylinder (radius, length, 0); sphere (radius, 0, 0).
    """

    kind: str
    origin: np.ndarray
    filename: str
    scale: np.ndarray
    size: np.ndarray


@dataclass(frozen=True, slots=True)
class JointSpec:
    """One URDF joint.

    Attributes:
        name: Joint name.
        type: ``"revolute"``, ``"continuous"``, ``"prismatic"`` or ``"fixed"``.
        parent: Parent link name.
        child: Child link name.
        origin: Pose of the child frame in the parent frame at zero motion, shape (4, 4).
        axis: Unit joint axis in the child frame, shape (3,).
        lower: Lower limit [rad] or [m]; -inf when absent or continuous.
        upper: Upper limit [rad] or [m]; +inf when absent or continuous.
        velocity: Velocity limit [rad/s] or [m/s]; inf when absent or not > 0.
        mimic: Name of the joint this one mimics, or "".
    """

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float
    mimic: str


@dataclass(frozen=True, slots=True)
class UrdfSpec:
    """A parsed URDF: links in topological order (root first) and their parent joints.

    Attributes:
        name: Robot name.
        path: The URDF file.
        links: Every link name, topological order.
        parent_joint: For each link (same order), its parent joint; None for the root.
        collisions: For each link (same order), its collision geometry.
    """

    name: str
    path: Path
    links: tuple[str, ...]
    parent_joint: tuple[JointSpec | None, ...]
    collisions: tuple[tuple[GeometrySpec, ...], ...]


def _num(value: float | None, default: float) -> float:
    return default if value is None else float(value)


def _joint(path: Path, j: yourdfpy.Joint) -> JointSpec:
    if j.type not in SUPPORTED_JOINTS:
        raise ModelError(
            f"{path}: joint '{j.name}': unsupported joint type '{j.type}' "
            f"(allowed: {', '.join(SUPPORTED_JOINTS)})"
        )
    axis = np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), dtype=float)
    norm = float(np.linalg.norm(axis))
    if j.type != "fixed" and (axis.shape != (3,) or not math.isfinite(norm) or norm < 1e-12):
        raise ModelError(f"{path}: joint '{j.name}': axis must be a nonzero 3-vector")
    lim = j.limit
    lower = -math.inf if lim is None else _num(lim.lower, -math.inf)
    upper = math.inf if lim is None else _num(lim.upper, math.inf)
    if j.type == "continuous":
        lower, upper = -math.inf, math.inf
    if lower > upper:
        raise ModelError(f"{path}: joint '{j.name}': limit lower {lower} > upper {upper}")
    velocity = math.inf if lim is None else _num(lim.velocity, math.inf)
    if not velocity > 0:  # velocity="0" (or negative): exporters' "unspecified", not "never moves"
        velocity = math.inf
    origin = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
    return JointSpec(
        name=j.name,
        type=j.type,
        parent=j.parent,
        child=j.child,
        origin=origin,
        axis=axis / norm if norm > 0 else axis,
        lower=lower,
        upper=upper,
        velocity=velocity,
        mimic="" if j.mimic is None else str(j.mimic.joint),
    )


def _geometry(path: Path, link: str, c: yourdfpy.Collision) -> GeometrySpec:
    g = c.geometry
    origin = np.eye(4) if c.origin is None else np.asarray(c.origin, dtype=float)
    one, zero = np.ones(3), np.zeros(3)
    if g is not None and g.mesh is not None:
        if not g.mesh.filename:
            raise ModelError(f"{path}: link '{link}': <mesh> without a filename")
        scale = one if g.mesh.scale is None else np.broadcast_to(g.mesh.scale, 3).astype(float)
        return GeometrySpec("mesh", origin, str(g.mesh.filename), scale, zero)
    if g is not None and g.box is not None:
        return GeometrySpec("box", origin, "", one, np.asarray(g.box.size, dtype=float))
    if g is not None and g.cylinder is not None:
        size = np.array([g.cylinder.radius, g.cylinder.length, 0.0], dtype=float)
        return GeometrySpec("cylinder", origin, "", one, size)
    if g is not None and g.sphere is not None:
        return GeometrySpec("sphere", origin, "", one, np.array([g.sphere.radius, 0.0, 0.0]))
    raise ModelError(
        f"{path}: link '{link}': unsupported or empty collision geometry "
        "(allowed: mesh, box, cylinder, sphere)"
    )


def read_urdf(path: Path) -> UrdfSpec:
    """Parse and validate a URDF file.

    Args:
        path: The URDF file.

    Raises:
        ModelError: Unreadable file, malformed XML (with line number), unsupported
            joint or geometry type, or a link structure that is not one tree.
    """
    import yourdfpy  # deferred, as trimesh below: a cached robot needs neither
    from lxml import etree

    try:
        tree = etree.parse(str(path))
    except OSError as exc:
        raise ModelError(f"{path}: cannot read URDF file ({exc})") from None
    except etree.XMLSyntaxError as exc:
        raise ModelError(f"{path}: line {exc.lineno}: malformed XML: {exc.msg}") from None
    for el in tree.iterfind(".//collision/geometry/*"):
        if el.tag not in GEOMETRIES:
            raise ModelError(
                f"{path}: line {el.sourceline}: unsupported collision geometry <{el.tag}> "
                f"(allowed: {', '.join(GEOMETRIES)})"
            )
    try:
        urdf = yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except (ValueError, KeyError, AttributeError, TypeError, IndexError) as exc:
        raise ModelError(f"{path}: invalid URDF ({type(exc).__name__}: {exc})") from None
    robot = urdf.robot
    link_names = [link.name for link in robot.links]
    if not link_names:
        raise ModelError(f"{path}: the URDF has no links")
    known = set(link_names)
    joints = [_joint(path, j) for j in robot.joints]
    by_child: dict[str, JointSpec] = {}
    children: dict[str, list[JointSpec]] = {n: [] for n in link_names}
    for j in joints:
        for end in (j.parent, j.child):
            if end not in known:
                raise ModelError(f"{path}: joint '{j.name}': unknown link '{end}'")
        if j.child in by_child:
            raise ModelError(f"{path}: link '{j.child}' has two parent joints")
        by_child[j.child] = j
        children[j.parent].append(j)
    roots = [n for n in link_names if n not in by_child]
    if len(roots) != 1:
        raise ModelError(f"{path}: the links must form one tree, found roots {roots}")
    order: list[str] = []
    stack = [roots[0]]
    while stack:  # depth-first, children in file order
        name = stack.pop()
        order.append(name)
        stack.extend(j.child for j in reversed(children[name]))
    if len(order) != len(link_names):
        raise ModelError(f"{path}: the joints form a cycle")
    links = {link.name: link for link in robot.links}
    return UrdfSpec(
        name=str(robot.name or path.stem),
        path=path,
        links=tuple(order),
        parent_joint=tuple(by_child.get(n) for n in order),
        collisions=tuple(tuple(_geometry(path, n, c) for c in links[n].collisions) for n in order),
    )
