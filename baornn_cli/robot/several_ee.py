"""One URDF, several end effectors: the chains of every task joined, the arms below the branch.

:func:`compile_several` compiles a robot whose controlled joints are the union of the chains
from the root to each end effector, so a joint on two chains (a torso's waist) is one
coordinate that serves both hands. Each end effector's chain is compiled alone first
(:func:`~baornn_cli.robot.loader.compile_robot`: its checks and messages apply); the joints
of the union are then actuated and every other one held as there.

The arms: the branching link is the deepest link on every end effector's chain; arm j is every
collision link below it on end effector j's side (its chain and what hangs from it: a hand,
fingers). Links of different arms form the arm–arm pairs; the torso and whatever is above the
branch belongs to no arm.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from baornn_cli.errors import ModelError
from baornn_cli.robot.kinematics import KinematicChain
from baornn_cli.robot.loader import compile_robot, default_start
from baornn_cli.robot.model import Joint, Robot
from baornn_cli.robot.urdf import UrdfSpec

__all__ = ["compile_several"]


def _path(parents: np.ndarray, frame: int) -> list[int]:
    """Frames from ``frame`` up to the root (inclusive), ``frame`` first."""
    out = [frame]
    while parents[out[-1]] >= 0:
        out.append(int(parents[out[-1]]))
    return out


def compile_several(
    spec: UrdfSpec, ee_links: Sequence[str], package_paths: Sequence[Path] = ()
) -> Robot:
    """A robot of one URDF with every link of ``ee_links`` an end effector (module doc).

    Raises:
        ModelError: A link that is not in the URDF, or an end effector on another's chain
            (then they are not two arms).
    """
    alone = [compile_robot(spec, link, package_paths) for link in ee_links]
    first = alone[0]
    chain0 = first.chain
    links = chain0.links()
    parents = np.array([-1] + [p for _, p, _, _ in links], dtype=np.int64)
    paths = [_path(parents, r.ee_frame) for r in alone]
    for i, r in enumerate(alone):
        for k, other in enumerate(alone):
            if k != i and r.ee_frame in paths[k]:
                raise ModelError(
                    f"{spec.path}: ee link '{r.ee_link}' is on the chain of '{other.ee_link}' "
                    "(several end effectors must be on different branches)"
                )
    by_name = {j.name: (j, r) for r in alone for j in r.joints}
    actuated: dict[int, Joint] = {}
    for r in alone:
        jf = [f for f, _, j, _ in r.chain.links() if j >= 0]
        for f, joint in zip(jf, r.joints, strict=True):
            actuated[f] = joint
    frames = sorted(actuated)
    constant = np.tile(np.eye(4), (len(parents), 1, 1))
    for f, _, j, T in links:  # held or fixed in the first chain: its constant
        if j < 0:
            constant[f] = T
    origins, axes, prismatic = [], [], []
    for f in frames:
        pj = spec.parent_joint[f]
        assert pj is not None
        origins.append(pj.origin)
        axes.append(pj.axis)
        prismatic.append(pj.type == "prismatic")
    chain = KinematicChain(
        parents=parents,
        constant=constant,
        joint_frames=np.array(frames, dtype=np.int64),
        origins=np.array(origins),
        axes=np.array(axes),
        prismatic=np.array(prismatic, dtype=bool),
    )
    joints = tuple(actuated[f] for f in frames)
    lower = np.array([j.lower for j in joints])
    upper = np.array([j.upper for j in joints])
    names = set(by_name)
    return dataclasses.replace(
        first,
        joints=joints,
        held=tuple((n, v) for n, v in first.held if n not in names),
        lower=lower,
        upper=upper,
        velocity=np.array([j.velocity for j in joints]),
        home=default_start(lower, upper),
        chain=chain,
        arm_of=_arms(first, parents, paths),
        ee_frames=tuple(r.ee_frame for r in alone),
        warnings=tuple(w for r in alone for w in r.warnings),
    )


def _arms(robot: Robot, parents: np.ndarray, paths: list[list[int]]) -> tuple[int, ...]:
    """Arm (end-effector index) of each collision link below the branch, else -1."""
    common = set(paths[0]).intersection(*paths[1:])
    branch = max(common)  # the deepest: frames are in topological order
    tops = {path[path.index(branch) - 1]: k for k, path in enumerate(paths)}
    out = []
    for f in robot.collision_frames.tolist():
        arm = -1
        for g in _path(parents, int(f)):
            if g in tops:
                arm = tops[g]
                break
        out.append(arm)
    return tuple(out)
