"""Load a robot: a URDF compiled into a fast kinematic chain plus per-link collision geometry.

``load_robot()`` reads a URDF once (:mod:`baornn_cli.robot.urdf`), loads its
collision geometry (:mod:`baornn_cli.robot.link_geometry`), picks the end effector
(:mod:`baornn_cli.robot.end_effector`) and compiles the chain from the root to it
(:mod:`baornn_cli.robot.kinematics`) into a :class:`~baornn_cli.robot.model.Robot`.
Actuated joints off that chain are held at 0 (clipped into their limits) and folded
into constants.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.cache import cached
from baornn_cli.errors import ModelError
from baornn_cli.inputs.resources import default_urdf
from baornn_cli.inputs.shapes import rpy_matrix
from baornn_cli.robot.end_effector import EeChoice, choose_ee, prismatic_tail
from baornn_cli.robot.kinematics import KinematicChain
from baornn_cli.robot.link_geometry import link_geometry, resolve_mesh
from baornn_cli.robot.model import Joint, Robot
from baornn_cli.robot.semantics import Semantics, resolve
from baornn_cli.robot.srdf import find_srdf, read_srdf
from baornn_cli.robot.urdf import JointSpec, UrdfSpec, read_urdf

__all__ = ["compile_robot", "default_start", "load_robot"]


def _held(j: JointSpec, values: dict[str, float]) -> float:
    return float(np.clip(values.get(j.name, 0.0), j.lower, j.upper))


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


def _left_out(choice: EeChoice) -> str | None:
    if not choice.left_out:
        return None
    s = "s" if len(choice.left_out) > 1 else ""
    return (
        f"the default end effector leaves out the "
        f"{'finger' if choice.rule == 'palm' else 'gripper'} joint{s} "
        f"{', '.join(choice.left_out)} (held; --ee-link or an SRDF group chooses otherwise)"
    )


def _tool_frame(spec: UrdfSpec, ee: int, offset: Sequence[float]) -> UrdfSpec:
    """``spec`` with a fixed frame ``<ee link>_tcp`` at ``offset`` (x y z roll pitch yaw) in it."""
    name = f"{spec.links[ee]}_tcp"
    while name in spec.links:
        name += "_"
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(np.asarray(offset[3:], float))
    T[:3, 3] = offset[:3]
    joint = JointSpec(name=f"{name}_joint", type="fixed", parent=spec.links[ee], child=name,
                      origin=T, axis=np.array([1.0, 0.0, 0.0]), lower=0.0, upper=0.0,
                      velocity=math.inf, mimic="")  # fmt: skip
    return dataclasses.replace(
        spec,
        links=(*spec.links, name),
        parent_joint=(*spec.parent_joint, joint),
        collisions=(*spec.collisions, ()),
    )


def compile_robot(
    spec: UrdfSpec,
    ee_link: str | None = None,
    package_paths: Sequence[Path] = (),
    *,
    semantics: Semantics | None = None,
    srdf_note: str = "",
    ee_offset: Sequence[float] | None = None,
) -> Robot:
    """Build a :class:`Robot` from a parsed URDF (see :func:`load_robot`).

    Args:
        spec: The parsed URDF.
        ee_link: End-effector link; None: the SRDF group's, else :func:`choose_ee`.
        package_paths: Extra directories searched for ``package://`` meshes.
        ee_offset: A tool point and frame in the end-effector link (see :func:`load_robot`).
        semantics: The SRDF group to control (:func:`~baornn_cli.robot.semantics.resolve`):
            its joints upstream of the end effector are controlled, every other actuated
            joint is held (at its state value, else 0 clipped into its limits), its state
            is the start pose and its disabled pairs leave the self pairs.
        srdf_note: How the SRDF was found (given, or found beside the URDF), for messages.
        ee_offset: A tool point and frame on the end effector (see :func:`load_robot`).
    """
    if ee_offset is not None:
        base = ee_link
        if base is None:
            base = semantics.ee_link if semantics is not None else spec.links[choose_ee(spec).frame]
        if base in spec.links:
            spec = _tool_frame(spec, spec.links.index(base), ee_offset)
            ee_link = spec.links[-1]
    path, names = spec.path, spec.links
    index = {n: i for i, n in enumerate(names)}
    warnings: list[str] = []
    rule = "given"
    if ee_link is None and semantics is not None:
        ee, ee_reason, rule = index[semantics.ee_link], semantics.ee_reason, "srdf"
    elif ee_link is None:
        choice = choose_ee(spec)
        ee, ee_reason, rule = choice.frame, choice.reason, choice.rule
        warnings += [w for w in [_left_out(choice)] if w]
    elif ee_link in index:
        ee, ee_reason = index[ee_link], "given (--ee-link, run-file key ee_link)"
    else:
        close = difflib.get_close_matches(ee_link, names, n=3)
        hint = f"did you mean {', '.join(close)}?" if close else f"links: {', '.join(names)}"
        raise ModelError(f"{path}: ee link '{ee_link}' is not a link of the URDF ({hint})")
    parents = np.array([-1] + [index[j.parent] for j in spec.parent_joint[1:] if j], np.int64)
    path_frames: list[int] = []
    f = ee
    while f > 0:
        path_frames.append(f)
        f = int(parents[f])
    chain_frames = [f for f in reversed(path_frames) if spec.parent_joint[f].type != "fixed"]  # type: ignore[union-attr]
    values: dict[str, float] = {}
    if semantics is not None:
        group = set(semantics.joints)
        off = [n for n in semantics.joints if index[_child(spec, n)] not in path_frames]
        chain_frames = [f for f in chain_frames if spec.parent_joint[f].name in group]  # type: ignore[union-attr]
        if off:
            warnings.append(
                f"group {semantics.group}: joint{'s' * (len(off) > 1)} {', '.join(off)} "
                f"do{'es' * (len(off) == 1)} not move the end effector {names[ee]}: held"
            )
        values = dict(semantics.values)
        warnings += list(semantics.warnings)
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
            constant[i] = _local_constant(pj, _held(pj, values))
            if pj.type != "fixed":
                held.append((pj.name, _held(pj, values)))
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
    home = np.array([values.get(jt.name, h) for jt, h in zip(joints, home, strict=True)])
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
        warnings=tuple(warnings + [w for w in [prismatic_tail(spec, path_frames, ee)] if w]),
        lower=lower,
        upper=upper,
        velocity=np.array([j.velocity for j in joints]),
        home=home,
        shoulder=shoulder,
        reach=reach,
        chain=chain,
        ee_rule=rule,
        srdf=srdf_description(semantics, srdf_note),
        disabled_pairs=frozenset() if semantics is None else semantics.disabled,
    )


def _child(spec: UrdfSpec, joint: str) -> str:
    return next(j.child for j in spec.parent_joint if j is not None and j.name == joint)


def srdf_description(semantics: Semantics | None, note: str) -> dict[str, str] | None:
    """What the robot took from its SRDF, for inspect and the run summary (None: no SRDF)."""
    if semantics is None:
        return None
    return {
        "file": note,
        "group": semantics.group,
        "group_reason": semantics.group_reason,
        "state": semantics.state,
        "state_reason": semantics.state_reason
        or "no ready, home or default state: the rule without an SRDF",
        "disabled_pairs": str(len(semantics.disabled)),
    }


def load_robot(
    urdf: Path | None = None,
    ee_link: str | None = None,
    package_paths: Sequence[Path] = (),
    *,
    srdf: Path | None = None,
    group: str | None = None,
    state: str | None = None,
    discover_srdf: bool = True,
    ee_offset: Sequence[float] | None = None,
) -> Robot:
    """Load a robot from a URDF file, and its SRDF if it has one.

    Args:
        urdf: The URDF file; None loads the shipped KUKA LBR iiwa 14 R820.
        ee_link: End-effector link name; None takes the SRDF group's end effector, else
            the default of :mod:`baornn_cli.robot.end_effector` (the link after the last
            revolute joint of the longest chain, unless a hand's palm or a gripper's jaw
            joint ends the arm earlier, then down fixed joints to a tool frame). Without an
            SRDF the controlled joints are the actuated ones between the root and it.
        package_paths: Extra directories searched for ``package://NAME/...`` meshes.
        srdf: MoveIt SRDF file; None looks beside the URDF
            (:func:`~baornn_cli.robot.srdf.find_srdf`) when ``discover_srdf``.
        group: SRDF group to control; None: the default of
            :func:`~baornn_cli.robot.semantics.resolve`.
        state: SRDF ``group_state`` to start from; None: the first of ready, home, default.
        discover_srdf: Look for an SRDF beside the URDF when ``srdf`` is None.
        ee_offset: A tool point and frame in the end-effector link, ``x, y, z`` [m] and
            ``roll, pitch, yaw`` [rad]: it becomes a fixed frame ``<ee link>_tcp`` on that
            link, and the end effector (``ee_link``, ``ee_frame``). None: the link itself.

    The compiled robot is kept in the load cache (:mod:`baornn_cli.cache`), keyed by the
    arguments and validated by the URDF's, SRDF's and meshes' sizes and modification times.

    Raises:
        ModelError: The URDF, SRDF or one of its meshes cannot be used, or ``group`` or
            ``state`` without an SRDF; one line naming the file and the reason.
    """
    path = Path(urdf) if urdf is not None else default_urdf()
    note = "" if srdf is None else f"given: {srdf}"
    if srdf is None and discover_srdf and urdf is not None:
        srdf = find_srdf(path)
        note = "" if srdf is None else f"found beside the URDF: {srdf}"
    if srdf is None and (group is not None or state is not None):
        what = "--group" if group is not None else "--state"
        raise ModelError(
            f"{path}: {what} needs an SRDF (--srdf FILE; none found beside the URDF as "
            f"../srdf/{path.stem}.srdf or {path.stem}.srdf)"
        )

    def build() -> tuple[Robot, list[Path]]:
        spec = read_urdf(path)
        meshes = [
            resolve_mesh(g.filename, path, package_paths)
            for specs in spec.collisions
            for g in specs
            if g.kind == "mesh"
        ]
        semantics = None if srdf is None else resolve(spec, read_srdf(srdf), group, state)
        robot = compile_robot(
            spec, ee_link, package_paths, semantics=semantics, srdf_note=note, ee_offset=ee_offset
        )
        return robot, [path, *meshes, *([] if srdf is None else [srdf])]

    args: tuple[object, ...] = (
        str(path.resolve()),
        ee_link,
        tuple(str(Path(p).resolve()) for p in package_paths),
        *(() if srdf is None else (str(srdf.resolve()), group, state, note)),
    )
    if ee_offset is not None:
        args += (tuple(float(v) for v in ee_offset),)
    return dataclasses.replace(cached("robot", args, build), urdf_path=path)


def load_robot_of(cfg: Mapping[str, Any]) -> Robot:
    """Load the robot of a run configuration (run-file keys, as a log's metadata records them).

    Args:
        cfg: The run's resolved configuration (``urdf``, ``ee_link``, ``package_paths``,
            ``srdf``, ``group``, ``state``, ``find_srdf``, ``ee_offset``; missing keys take
            their defaults).
    """
    srdf = cfg.get("srdf")
    return load_robot(
        Path(cfg["urdf"]) if cfg.get("urdf") else None,
        cfg.get("ee_link"),
        tuple(Path(p) for p in cfg.get("package_paths") or ()),
        srdf=Path(srdf) if srdf else None,
        group=cfg.get("group"),
        state=cfg.get("state"),
        discover_srdf=cfg.get("find_srdf", True),
        ee_offset=cfg.get("ee_offset"),
    )
