"""Which link is the end effector: the default rule, and a warning for a finger.

The default is the link after the last revolute (or continuous) joint of the longest chain,
followed down unbranched fixed joints to a hand or its tool frame
(:func:`default_ee`); :func:`prismatic_tail` warns when a given end effector puts gripper
fingers into the controlled chain.
"""

from __future__ import annotations

from collections.abc import Sequence

from baornn_cli.robot.urdf import UrdfSpec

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


def default_ee(spec: UrdfSpec) -> tuple[int, str]:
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


def prismatic_tail(spec: UrdfSpec, path_frames: Sequence[int], ee: int) -> str | None:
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
