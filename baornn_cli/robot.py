"""The robot: a URDF compiled into a fast kinematic chain plus per-link collision geometry.

``load_robot()`` reads a URDF once (:mod:`baornn_cli.urdf_loader`), loads its
collision geometry (:mod:`baornn_cli.link_geometry`) and compiles the chain from
the root to the end-effector link (:mod:`baornn_cli.kinematics`). Actuated joints
off that chain are held at 0 (clipped into their limits) and folded into constants.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baornn_cli.cache import cached
from baornn_cli.errors import ModelError
from baornn_cli.kinematics import KinematicChain
from baornn_cli.link_geometry import LinkGeometry, link_geometry, resolve_mesh
from baornn_cli.resources import default_urdf
from baornn_cli.urdf_loader import JointSpec, UrdfSpec, read_urdf

__all__ = ["Joint", "LinkGeometry", "Robot", "load_robot"]


@dataclass(frozen=True, slots=True)
class Joint:
    """An actuated joint.

    Attributes:
        name: URDF joint name.
        type: ``"revolute"``, ``"continuous"`` or ``"prismatic"``.
        lower: Lower position limit [rad] or [m]; -inf for continuous joints.
        upper: Upper position limit [rad] or [m]; +inf for continuous joints.
        velocity: Velocity limit [rad/s] or [m/s]; inf if the URDF gives none.
    """

    name: str
    type: str
    lower: float
    upper: float
    velocity: float


@dataclass(frozen=True, slots=True)
class Robot:
    """A manipulator ready for control: fast FK, Jacobians, limits, link geometry.

    Attributes:
        name: Robot name from the URDF.
        urdf_path: The URDF file it was loaded from.
        joints: The m actuated joints from the root to ``ee_link``, chain order.
        frame_names: Every URDF link, topological order (root first); index of ``fk`` poses.
        collision_links: Links with collision geometry, in frame order; this is the
            order of link distances everywhere.
        collision_frames: Index into ``frame_names`` of each collision link, shape (L,).
        ee_link: End-effector link; the end effector is its frame origin.
        ee_frame: Index of ``ee_link`` in ``frame_names``.
        lower: Lower joint limits [rad] or [m], shape (m,).
        upper: Upper joint limits [rad] or [m], shape (m,).
        velocity: Joint velocity limits [rad/s] or [m/s], shape (m,).
        home: Zeros clipped into the limits, shape (m,).
        shoulder: World position of the first actuated joint at home [m], shape (3,).
        reach: Upper bound on ``||x_ee - shoulder||`` over all configurations [m].
        chain: The compiled kinematics.
    """

    name: str
    urdf_path: Path
    joints: tuple[Joint, ...]
    frame_names: tuple[str, ...]
    collision_links: tuple[LinkGeometry, ...]
    collision_frames: np.ndarray
    ee_link: str
    ee_frame: int
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    home: np.ndarray
    shoulder: np.ndarray
    reach: float
    chain: KinematicChain

    @property
    def n_joints(self) -> int:
        """Number m of actuated joints."""
        return len(self.joints)

    def fk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return every frame's world pose and the end-effector position.

        Args:
            q: Joint values [rad] or [m], shape (m,).

        Returns:
            ``(poses, x_ee)``: poses of ``frame_names``, shape (F, 4, 4); end-effector
            position [m], shape (3,).
        """
        P = self.chain.fk(q)
        return P, P[self.ee_frame, :3, 3].copy()

    def fk_batch(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return :meth:`fk` for N configurations at once.

        Args:
            Q: Joint values [rad] or [m], shape (N, m).

        Returns:
            ``(poses, x_ee)`` of shapes (N, F, 4, 4) and (N, 3).
        """
        P = self.chain.fk_batch(Q)
        return P, P[:, self.ee_frame, :3, 3].copy()

    def point_jacobian(
        self, q: np.ndarray, frame: int, p_world: np.ndarray, *, poses: np.ndarray | None = None
    ) -> np.ndarray:
        """Return the position Jacobian of a point rigidly attached to frame ``frame``.

        Args:
            q: Joint values [rad] or [m], shape (m,).
            frame: Index into ``frame_names`` of the frame the point moves with.
            p_world: World position of the point at ``q`` [m], shape (3,).
            poses: ``fk(q)[0]`` if already computed (saves one FK), shape (F, 4, 4).

        Returns:
            d p_world / d q, shape (3, m).
        """
        P = self.chain.fk(q) if poses is None else poses
        return self.chain.point_jacobian(P, frame, p_world)

    def ee_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Return the end-effector position Jacobian d x_ee / d q, shape (3, m)."""
        P = self.chain.fk(q)
        return self.chain.point_jacobian(P, self.ee_frame, P[self.ee_frame, :3, 3])


def _default_ee(spec: UrdfSpec) -> int:
    """Return the frame index of the tip of the longest actuated chain.

    Most actuated joints from the root wins; ties go to the deepest link, then to
    the first in topological order.
    """
    index = {n: i for i, n in enumerate(spec.links)}
    actuated = [0] * len(spec.links)
    depth = [0] * len(spec.links)
    for i, j in enumerate(spec.parent_joint):
        if j is not None:
            p = index[j.parent]
            actuated[i] = actuated[p] + (j.type != "fixed")
            depth[i] = depth[p] + 1
    return max(range(len(spec.links)), key=lambda i: (actuated[i], depth[i], -i))


def _held(j: JointSpec) -> float:
    return float(np.clip(0.0, j.lower, j.upper))


def _local_constant(j: JointSpec, value: float) -> np.ndarray:
    """Return the local transform of joint ``j`` held at ``value``, shape (4, 4)."""
    M = np.eye(4)
    if j.type == "prismatic":
        M[:3, 3] = value * j.axis
    elif j.type != "fixed":
        k = j.axis
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        M[:3, :3] = np.eye(3) + math.sin(value) * K + (1 - math.cos(value)) * K @ K
    return j.origin @ M


def _reach(spec: UrdfSpec, frames: Sequence[int], home_0: float) -> float:
    """Return an upper bound on ||x_ee - shoulder|| [m].

    Args:
        spec: The parsed URDF.
        frames: Frames from the ee link back to the shoulder frame (inclusive).
        home_0: Home value of the first actuated joint.
    """
    # x_ee - shoulder is a sum of rotated link offsets after the shoulder frame; a
    # prismatic joint adds at most its travel (the first one: relative to home).
    total = 0.0
    for f in frames:
        joint = spec.parent_joint[f]
        assert joint is not None
        first = f == frames[-1]
        if not first:
            total += float(np.linalg.norm(joint.origin[:3, 3]))
        if joint.type == "prismatic":
            h = home_0 if first else 0.0
            total += max(abs(joint.lower - h), abs(joint.upper - h))
    return total


def compile_robot(
    spec: UrdfSpec, ee_link: str | None = None, package_paths: Sequence[Path] = ()
) -> Robot:
    """Build a :class:`Robot` from a parsed URDF (see :func:`load_robot`)."""
    path, names = spec.path, spec.links
    index = {n: i for i, n in enumerate(names)}
    if ee_link is None:
        ee = _default_ee(spec)
    elif ee_link in index:
        ee = index[ee_link]
    else:
        raise ModelError(
            f"{path}: ee link '{ee_link}' is not a link of the URDF (links: {', '.join(names)})"
        )
    parents = np.array([-1] + [index[j.parent] for j in spec.parent_joint[1:] if j], np.int64)
    path_frames: list[int] = []
    f = ee
    while f > 0:
        path_frames.append(f)
        f = int(parents[f])
    chain_frames = [f for f in reversed(path_frames) if spec.parent_joint[f].type != "fixed"]  # type: ignore[union-attr]
    if not chain_frames:
        raise ModelError(
            f"{path}: no actuated joints between root '{names[0]}' and ee link '{names[ee]}'"
        )
    chain_joints = [spec.parent_joint[f] for f in chain_frames]
    js: list[JointSpec] = [j for j in chain_joints if j is not None]
    for j in js:
        if j.mimic:
            raise ModelError(
                f"{path}: joint '{j.name}': mimic joints on the ee chain are unsupported"
            )
    constant = np.tile(np.eye(4), (len(names), 1, 1))
    for i, pj in enumerate(spec.parent_joint):
        if pj is not None and i not in chain_frames:
            constant[i] = _local_constant(pj, _held(pj))
    chain = KinematicChain(
        parents=parents,
        constant=constant,
        joint_frames=np.array(chain_frames),
        origins=np.array([j.origin for j in js]),
        axes=np.array([j.axis for j in js]),
        prismatic=np.array([j.type == "prismatic" for j in js]),
    )
    joints = tuple(Joint(j.name, j.type, j.lower, j.upper, j.velocity) for j in js)
    lower = np.array([j.lower for j in joints])
    upper = np.array([j.upper for j in joints])
    home = np.clip(np.zeros(len(joints)), lower, upper)
    P_home = chain.fk(home)
    shoulder = P_home[chain_frames[0], :3, 3].copy()
    reach = _reach(spec, path_frames[: path_frames.index(chain_frames[0]) + 1], home[0])
    collision = tuple(
        link_geometry(names[i], spec.collisions[i], path, package_paths)
        for i in range(len(names))
        if spec.collisions[i]
    )
    return Robot(
        name=spec.name,
        urdf_path=path,
        joints=joints,
        frame_names=names,
        collision_links=collision,
        collision_frames=np.array([index[g.name] for g in collision], dtype=np.int64),
        ee_link=names[ee],
        ee_frame=ee,
        lower=lower,
        upper=upper,
        velocity=np.array([j.velocity for j in joints]),
        home=home,
        shoulder=shoulder,
        reach=reach,
        chain=chain,
    )


def load_robot(
    urdf: Path | None = None, ee_link: str | None = None, package_paths: Sequence[Path] = ()
) -> Robot:
    """Load a robot from a URDF file.

    Args:
        urdf: The URDF file; None loads the shipped KUKA LBR iiwa 14 R820.
        ee_link: End-effector link name; None picks the tip of the longest actuated
            chain (most actuated joints from the root; ties: the deepest link).
        package_paths: Extra directories searched for ``package://NAME/...`` meshes.

    The compiled robot is kept in the load cache (:mod:`baornn_cli.cache`), keyed by the
    arguments and validated by the URDF's and meshes' sizes and modification times.

    Raises:
        ModelError: The URDF or one of its meshes cannot be used; one line naming
            the file and the reason.
    """
    path = Path(urdf) if urdf is not None else default_urdf()

    def build() -> tuple[Robot, list[Path]]:
        spec = read_urdf(path)
        meshes = [
            resolve_mesh(g.filename, path, package_paths)
            for specs in spec.collisions
            for g in specs
            if g.kind == "mesh"
        ]
        return compile_robot(spec, ee_link, package_paths), [path, *meshes]

    args = (str(path.resolve()), ee_link, tuple(str(Path(p).resolve()) for p in package_paths))
    return dataclasses.replace(cached("robot", args, build), urdf_path=path)
