"""Which link is the end effector: the default rules, and a warning for a finger.

The default (:func:`choose_ee`) is the link after the last revolute (or continuous) joint
of the longest chain, with two exceptions that keep a tool's joints out of the arm:

- **palm**: the chain stops at the first link, after its first actuated joint, where it
  branches into two or more actuated sub-chains none of which has more (non-mimic)
  actuated joints than the chain above it: a hand with fingers stops at its palm;
- **tool**: a final revolute joint whose name or child link's name contains one of
  :data:`TOOL_WORDS` (case-insensitive) is part of the gripper: the chain stops at its
  parent link.

From there it follows fixed joints down to a hand or its tool frame: the only fixed child,
or where fixed children branch, the one named first by :data:`FLANGE_NAMES` (REP 199 names
the flange ``tool0``). :func:`prismatic_tail` warns when a given end effector puts gripper
fingers into the controlled chain.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from baornn_cli.robot.urdf import UrdfSpec

_ROTARY = ("revolute", "continuous")

#: Words in a final revolute joint's (or its child link's) name that make it a tool's joint.
TOOL_WORDS = ("gripper", "jaw", "finger", "hand")

#: Where fixed children branch, the preferred one: the exact name ``tool0`` first (the
#: ROS-Industrial flange, REP 199), then the first child whose name contains one of the rest.
FLANGE_NAMES = ("tool0", "tcp", "flange", "tool", "ee_link")


@dataclass(frozen=True, slots=True)
class EeChoice:
    """The default end effector and how it was chosen.

    Attributes:
        frame: Its frame index.
        reason: Why, one phrase (the rules applied, naming joints and links).
        rule: The rule: ``last-revolute``, ``palm``, ``tool`` or ``tip``.
        left_out: Actuated joints below the chain that the palm or tool rule left out.
    """

    frame: int
    reason: str
    rule: str
    left_out: tuple[str, ...] = ()


def _children(spec: UrdfSpec) -> list[list[int]]:
    index = {n: i for i, n in enumerate(spec.links)}
    children: list[list[int]] = [[] for _ in spec.links]
    for i, j in enumerate(spec.parent_joint):
        if j is not None:
            children[index[j.parent]].append(i)
    return children


def _flange(spec: UrdfSpec, options: list[int]) -> int | None:
    names = [spec.links[c].lower() for c in options]
    for k, word in enumerate(FLANGE_NAMES):
        for c, n in zip(options, names, strict=True):
            if (n == word) if k == 0 else (word in n):
                return c
    return None


def _down_fixed(spec: UrdfSpec, children: list[list[int]], frame: int) -> tuple[list[int], str]:
    """Frames reached from ``frame`` down fixed joints (``frame`` first), and a note.

    A link is left through a fixed joint when it is its only fixed child joint (actuated
    children, such as gripper fingers, are no branch), or where fixed children branch,
    through the child :data:`FLANGE_NAMES` prefers (the note says which); else the walk
    stops. ``children`` is :func:`_children` of ``spec``.
    """
    path, note = [frame], ""
    while True:
        fixed = [c for c in children[path[-1]] if spec.parent_joint[c].type == "fixed"]  # type: ignore[union-attr]
        if len(fixed) == 1:
            path.append(fixed[0])
            continue
        pick = _flange(spec, fixed) if fixed else None
        if pick is None:
            return path, note
        note = (
            f"; of the fixed children {', '.join(spec.links[c] for c in fixed)} of "
            f"{spec.links[path[-1]]}, {spec.links[pick]} by name (preferred: "
            f"{', '.join(FLANGE_NAMES)}; tool0 is the REP 199 flange)"
        )
        path.append(pick)


def _subtree_joints(spec: UrdfSpec, children: list[list[int]], frame: int) -> tuple[int, list[str]]:
    """Most non-mimic actuated joints on a path below ``frame`` (its own included), and all."""
    j = spec.parent_joint[frame]
    own = j is not None and j.type != "fixed"
    names = [j.name] if own and j is not None else []
    best = 0
    for c in children[frame]:
        d, n = _subtree_joints(spec, children, c)
        best, names = max(best, d), names + n
    return best + (own and not j.mimic), names  # type: ignore[union-attr]


def _palm(
    spec: UrdfSpec, children: list[list[int]], path: list[int]
) -> tuple[int, list[str]] | None:
    """The first link of ``path`` (root first) where it branches into finger-like sub-chains."""
    above = 0
    for f in path:
        j = spec.parent_joint[f]
        above += j is not None and j.type != "fixed" and not j.mimic
        if above == 0:
            continue
        subs = [_subtree_joints(spec, children, c) for c in children[f]]
        subs = [s for s in subs if s[0] > 0]
        if len(subs) >= 2 and all(d <= above for d, _ in subs):
            return f, [n for _, names in subs for n in names]
    return None


def _is_tool(spec: UrdfSpec, frame: int) -> bool:
    j = spec.parent_joint[frame]
    assert j is not None
    text = f"{j.name} {spec.links[frame]}".lower()
    return j.type == "revolute" and any(w in text for w in TOOL_WORDS)


def default_ee(spec: UrdfSpec) -> tuple[int, str]:
    """Return the default end-effector frame and why it was chosen (:func:`choose_ee`)."""
    choice = choose_ee(spec)
    return choice.frame, choice.reason


def choose_ee(spec: UrdfSpec) -> EeChoice:
    """Return the default end-effector frame, the rule that chose it and why.

    The link after the last revolute or continuous joint of the longest chain (most
    actuated joints from the root; ties go to the deepest result, then to the first in
    topological order), unless the palm or tool rule (module docstring) stops the chain
    earlier, then followed down fixed joints (:func:`_down_fixed`). So a gripper's
    prismatic fingers are not part of the chain: its hand (or tool frame) is. A robot
    without revolute joints gets the tip of its longest actuated chain.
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
        return EeChoice(
            tip, "default: the tip of the longest actuated chain (no revolute joints)", "tip"
        )
    children = _children(spec)
    ends = {i: _down_fixed(spec, children, i)[0] for i in rotary}
    after = max(rotary, key=lambda i: (actuated[i], depth[ends[i][-1]], -i))
    chain = [after]
    while spec.parent_joint[chain[-1]] is not None:
        chain.append(index[spec.parent_joint[chain[-1]].parent])  # type: ignore[union-attr]
    chain.reverse()
    palm = _palm(spec, children, chain)
    if palm is not None:
        f, left_out = palm
        path, note = _down_fixed(spec, children, f)
        why = (
            f"default (palm rule): the chain stops at {spec.links[f]}, where it branches into "
            f"sub-chains no longer than the arm (a hand's fingers: {len(left_out)} joints held)"
        )
        return EeChoice(path[-1], why + _fixed_note(spec, path, note), "palm", tuple(left_out))
    last = spec.parent_joint[after]
    assert last is not None
    if _is_tool(spec, after):
        f = index[last.parent]
        path, note = _down_fixed(spec, children, f)
        why = (
            f"default (tool rule): {last.name} -> {spec.links[after]} is the gripper's joint "
            f"(its name has one of {', '.join(TOOL_WORDS)}); the chain stops at {last.parent}"
        )
        left = tuple(_subtree_joints(spec, children, after)[1])
        return EeChoice(path[-1], why + _fixed_note(spec, path, note), "tool", left)
    path, note = _down_fixed(spec, children, after)
    why = f"default: the link after {last.name}, the last {last.type} joint of the longest chain"
    return EeChoice(path[-1], why + _fixed_note(spec, path, note), "last-revolute")


def _fixed_note(spec: UrdfSpec, path: list[int], note: str) -> str:
    if len(path) == 1:
        return note
    fixed = ", ".join(spec.parent_joint[f].name for f in path[1:])  # type: ignore[union-attr]
    return f", then fixed joint{'s' if len(path) > 2 else ''} {fixed}{note}"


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
    hand = spec.links[_down_fixed(spec, _children(spec), spec.links.index(last.child))[0][-1]]
    s = "s" if len(tail) > 1 else ""
    return (
        f"end effector '{spec.links[ee]}': the controlled joints end in the prismatic "
        f"joint{s} {', '.join(tail)} after the last {last.type} joint {last.name} (a gripper "
        "finger?);"
        f" the controller moves {'them' if s else 'it'} like an arm joint to track the path "
        f"(--ee-link {hand} ends the chain at the hand)"
    )
