"""Several robots as one: their compiled chains joined under a root frame, names prefixed.

Each ``robots:`` entry (:class:`~baornn_cli.inputs.robots.RobotEntry`) is loaded alone by
:func:`~baornn_cli.robot.loader.load_robot` (its end-effector rules, cache and any further
loader keyword apply per robot); :func:`compose_robots` then joins them into one
:class:`~baornn_cli.robot.model.Robot`. Frame 0 is :data:`ROOT` at the world origin; each
robot's root hangs from it by a fixed joint at its base pose; every joint, frame and
collision link is named ``<robot>/<own name>``. Joints are stacked robot after robot
(``q = [q_left, q_right]``), so after loading the rest of the code sees one robot, one engine
and one ``q``. Each collision link remembers its robot (:attr:`Robot.arm_of`): links of
different robots form the arm–arm pairs (:mod:`baornn_cli.geometry.arm_pairs`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from baornn_cli.inputs.robots import RobotEntry
from baornn_cli.robot.kinematics import KinematicChain
from baornn_cli.robot.loader import load_robot
from baornn_cli.robot.model import Joint, LinkGeometry, Robot, RobotPart

__all__ = ["ROOT", "compose_robots", "load_parts"]

#: Name of the composed robot's root frame (at the world origin; ``/tf`` hangs it from
#: ``world``).
ROOT = "robots"


def load_parts(entries: Sequence[RobotEntry]) -> list[tuple[RobotEntry, Robot]]:
    """Load each entry's robot alone (the loader's keywords passed through)."""
    return [
        (e, load_robot(e.urdf, package_paths=e.package_paths, **dict(e.loader))) for e in entries
    ]


def _chain(parts: Sequence[tuple[Robot, np.ndarray]]) -> KinematicChain:
    """One chain of ``(robot, base pose)`` parts under a world root (frame 0)."""
    parents, constant = [-1], [np.eye(4)]
    joint_frames, origins, axes, prismatic = [], [], [], []
    for robot, base in parts:
        f0 = len(parents)
        parents.append(0)
        constant.append(base)  # the robot's root: fixed at its base pose
        chain = robot.chain
        for f, p, j, T in chain.links():
            parents.append(f0 + p)
            constant.append(T if j < 0 else np.eye(4))
            if j >= 0:
                joint_frames.append(f0 + f)
                origins.append(T)
                axes.append(chain.axes[j])
                prismatic.append(bool(chain.prismatic[j]))
    return KinematicChain(
        parents=np.array(parents),
        constant=np.array(constant),
        joint_frames=np.array(joint_frames, dtype=np.int64),
        origins=np.array(origins).reshape(-1, 4, 4),
        axes=np.array(axes).reshape(-1, 3),
        prismatic=np.array(prismatic, dtype=bool),
    )


def compose_robots(loaded: Sequence[tuple[RobotEntry, Robot]]) -> Robot:
    """Join robots placed at their bases into one robot with prefixed names (see module doc).

    Args:
        loaded: Each entry and its robot as loaded alone (:func:`load_parts`).

    Returns:
        The composed robot: ``joints``, ``lower``, ``upper``, ``home`` stacked robot after
        robot; ``ee_link`` the first robot's end effector and ``ee_frames`` every robot's;
        ``shoulder`` and ``reach`` the first robot's (each task checks its own robot's).
    """
    chain = _chain([(r, e.base) for e, r in loaded])
    names, frames, arm_of, ee_frames = [ROOT], [], [], []
    joints: list[Joint] = []
    links: list[LinkGeometry] = []
    held: list[tuple[str, float]] = []
    disabled: set[tuple[str, str]] = set()
    warnings: list[str] = []
    parts: list[RobotPart] = []
    for arm, (e, r) in enumerate(loaded):
        p = f"{e.name}/"
        f0, j0, l0 = len(names), len(joints), len(links)
        names += [p + n for n in r.frame_names]
        joints += [dataclasses.replace(j, name=p + j.name) for j in r.joints]
        links += [dataclasses.replace(g, name=p + g.name) for g in r.collision_links]
        frames += (f0 + r.collision_frames).tolist()
        held += [(p + n, v) for n, v in r.held]
        disabled.update((p + x, p + y) for x, y in r.disabled_pairs)  # its SRDF's, within it
        warnings += [f"robot {e.name}: {w}" for w in r.warnings]
        arm_of += [arm] * len(r.collision_links)
        ee_frames.append(f0 + r.ee_frame)
        parts.append(
            RobotPart(
                name=e.name,
                robot=r,
                base=e.base,
                joints=slice(j0, len(joints)),
                frames=slice(f0, len(names)),
                links=slice(l0, len(links)),
            )
        )
    first = loaded[0][1]
    base0 = loaded[0][0].base
    return Robot(
        name="+".join(e.name for e, _ in loaded),
        urdf_path=first.urdf_path,
        joints=tuple(joints),
        frame_names=tuple(names),
        collision_links=tuple(links),
        collision_frames=np.array(frames, dtype=np.int64),
        ee_link=names[ee_frames[0]],
        ee_frame=ee_frames[0],
        ee_reason=first.ee_reason,
        held=tuple(held),
        warnings=tuple(warnings),
        lower=np.concatenate([r.lower for _, r in loaded]),
        upper=np.concatenate([r.upper for _, r in loaded]),
        velocity=np.concatenate([r.velocity for _, r in loaded]),
        home=np.concatenate([r.home for _, r in loaded]),
        shoulder=base0[:3, :3] @ first.shoulder + base0[:3, 3],
        reach=first.reach,
        chain=chain,
        parts=tuple(parts),
        arm_of=tuple(arm_of),
        ee_frames=tuple(ee_frames),
        disabled_pairs=frozenset(disabled),
    )
