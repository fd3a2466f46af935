"""The robot: a URDF compiled into a fast kinematic chain plus per-link collision geometry.

``load_robot()`` reads a URDF once (:mod:`baornn_cli.robot.urdf`), loads its
collision geometry (:mod:`baornn_cli.robot.link_geometry`) and compiles the chain from
the root to the end-effector link (:mod:`baornn_cli.robot.kinematics`). Actuated joints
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
from baornn_cli.inputs.resources import default_urdf
from baornn_cli.robot.kinematics import KinematicChain
from baornn_cli.robot.link_geometry import LinkGeometry, link_geometry, resolve_mesh
from baornn_cli.robot.urdf import JointSpec, UrdfSpec, read_urdf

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
        ee_reason: Why ``ee_link`` is the end effector (one phrase: given, or which default
            rule chose it; see :func:`load_robot`).
        held: Actuated joints off the chain (e.g. gripper fingers) and the value they are
            held at [rad] or [m]: 0 clipped into their limits.
        warnings: Things about the chain the user should know (one line each, without the
            URDF file that users prefix), e.g. a prismatic joint after the last revolute one
            (an ``ee_link`` on a finger).
        lower: Lower joint limits [rad] or [m], shape (m,).
        upper: Upper joint limits [rad] or [m], shape (m,).
        velocity: Joint velocity limits [rad/s] or [m/s], shape (m,).
        home: The default start pose (:func:`default_start`): 0 where 0 lies strictly
            inside the limits, else the middle of the limits [rad] or [m], shape (m,).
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
    ee_reason: str
    held: tuple[tuple[str, float], ...]
    warnings: tuple[str, ...]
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


_ROTARY = ("revolute", "continuous")


def _children(spec: UrdfSpec) -> list[list[int]]:
    index = {n: i for i, n in enumerate(spec.links)}
    children: list[list[int]] = [[] for _ in spec.links]
    for i, j in enumerate(spec.parent_joint):
        if j is not None:
            children[index[j.parent]].append(i)
    return children


def _down_fixed(spec: UrdfSpec, children: list[list[int]], frame: int) -> list[int]:
    """Frames reached from ``frame`` down unbranched fixed joints (``frame`` first).

    A link is left through a fixed joint when it is its only fixed child joint (actuated
    children, such as gripper fingers, are no branch): a hand, then its tool frame.
    ``children`` is :func:`_children` of ``spec``.
    """
    path = [frame]
    while True:
        fixed = [c for c in children[path[-1]] if spec.parent_joint[c].type == "fixed"]  # type: ignore[union-attr]
        if len(fixed) != 1:
            return path
        path.append(fixed[0])


def _default_ee(spec: UrdfSpec) -> tuple[int, str]:
    """Return the default end-effector frame and why it was chosen (one phrase).

    The link after the last revolute or continuous joint of the longest chain (most
    actuated joints from the root), followed down unbranched fixed joints
    (:func:`_down_fixed`); ties go to the deepest result, then to the first in topological
    order. So a gripper's prismatic fingers are not part of the chain: its hand (or tool
    frame) is. A robot without revolute joints gets the tip of its longest actuated chain.
    """
    index = {n: i for i, n in enumerate(spec.links)}
    actuated = [0] * len(spec.links)
    depth = [0] * len(spec.links)
    for i, j in enumerate(spec.parent_joint):
        if j is not None:
            p = index[j.parent]
            actuated[i] = actuated[p] + (j.type != "fixed")
            depth[i] = depth[p] + 1
    rotary = [i for i, j in enumerate(spec.parent_joint) if j is not None and j.type in _ROTARY]
    if not rotary:
        tip = max(range(len(spec.links)), key=lambda i: (actuated[i], depth[i], -i))
        return tip, "default: the tip of the longest actuated chain (no revolute joints)"
    children = _children(spec)
    ends = {i: _down_fixed(spec, children, i) for i in rotary}
    after = max(rotary, key=lambda i: (actuated[i], depth[ends[i][-1]], -i))
    path = ends[after]
    last = spec.parent_joint[after]
    assert last is not None
    why = f"default: the link after {last.name}, the last {last.type} joint of the longest chain"
    if len(path) > 1:
        fixed = ", ".join(spec.parent_joint[f].name for f in path[1:])  # type: ignore[union-attr]
        why += f", then fixed joint{'s' if len(path) > 2 else ''} {fixed}"
    return path[-1], why


def _prismatic_tail(spec: UrdfSpec, path_frames: Sequence[int], ee: int) -> str | None:
    """A warning when the ee chain ends in prismatic joints after its last revolute one.

    Args:
        spec: The parsed URDF.
        path_frames: Frames from the ee link back to the root (exclusive), ee first.
        ee: The end-effector frame.
    """
    joints = [spec.parent_joint[f] for f in reversed(path_frames)]
    kinds = [j.type if j is not None else "fixed" for j in joints]
    rotary = [k for k, kind in enumerate(kinds) if kind in _ROTARY]
    if not rotary:
        return None  # a gantry: its slides are the arm
    after = range(rotary[-1] + 1, len(joints))
    tail = [joints[k].name for k in after if kinds[k] == "prismatic"]  # type: ignore[union-attr]
    if not tail:
        return None
    last = joints[rotary[-1]]
    assert last is not None
    hand = spec.links[_down_fixed(spec, _children(spec), spec.links.index(last.child))[-1]]
    s = "s" if len(tail) > 1 else ""
    return (
        f"end effector '{spec.links[ee]}': the controlled joints end in the prismatic "
        f"joint{s} {', '.join(tail)} after the last {last.type} joint {last.name} (a gripper "
        "finger?);"
        f" the controller moves {'them' if s else 'it'} like an arm joint to track the path "
        f"(--ee-link {hand} ends the chain at the hand)"
    )


def _held(j: JointSpec) -> float:
    return float(np.clip(0.0, j.lower, j.upper))


def default_start(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Return the default start pose: 0 where 0 lies strictly inside the limits, else mid-range.

    Continuous joints (infinite limits) start at 0; a joint with only one finite limit
    that excludes 0 starts on that limit.

    Args:
        lower: Lower joint limits [rad] or [m], shape (m,).
        upper: Upper joint limits [rad] or [m], shape (m,).

    Returns:
        Joint values [rad] or [m], shape (m,).
    """
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    inside = (lower < 0.0) & (upper > 0.0)
    bounded = np.isfinite(lower) & np.isfinite(upper)
    with np.errstate(invalid="ignore"):
        middle = np.where(bounded, 0.5 * (lower + upper), np.clip(0.0, lower, upper))
    return np.where(inside, 0.0, middle)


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
        ee, ee_reason = _default_ee(spec)
    elif ee_link in index:
        ee, ee_reason = index[ee_link], "given (--ee-link, run-file key ee_link)"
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
    held: list[tuple[str, float]] = []
    for i, pj in enumerate(spec.parent_joint):
        if pj is not None and i not in chain_frames:
            constant[i] = _local_constant(pj, _held(pj))
            if pj.type != "fixed":
                held.append((pj.name, _held(pj)))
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
    home = default_start(lower, upper)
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
        ee_reason=ee_reason,
        held=tuple(held),
        warnings=tuple(w for w in [_prismatic_tail(spec, path_frames, ee)] if w),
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
        ee_link: End-effector link name; None picks the link after the last revolute
            (or continuous) joint of the longest chain (most actuated joints from the
            root; ties: the deepest link), followed down unbranched fixed joints (a hand,
            its tool frame); a robot without revolute joints gets the tip of its longest
            actuated chain. The controlled joints are those between the root and it.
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
