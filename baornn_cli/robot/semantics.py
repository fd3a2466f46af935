"""An SRDF resolved against its URDF: the group's joints, end effector, start pose and pairs.

:func:`resolve` turns a parsed :class:`~baornn_cli.robot.srdf.Srdf` and a group and state
name (None: the defaults below) into a :class:`Semantics`: the controlled joints, the
default end-effector link, the start values of the named state and the disabled link
pairs, each with the reason it was chosen. Names the URDF lacks are errors with
suggestions, except in ``<disable_collisions>``: SRDFs drift from their URDFs (a link
renamed or removed upstream), and a pair that names no link disables nothing, so it is
a warning.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass

from baornn_cli.errors import ModelError
from baornn_cli.robot.srdf import Group, GroupState, Srdf
from baornn_cli.robot.urdf import UrdfSpec

__all__ = ["STATE_NAMES", "Semantics", "resolve"]

#: Named states tried, in order, when no state is asked for.
STATE_NAMES = ("ready", "home", "default")


@dataclass(frozen=True, slots=True)
class Semantics:
    """What an SRDF says about one group of a URDF.

    Attributes:
        group: The group used.
        group_reason: Why it was used (given, or the default rule).
        joints: Its actuated (non-mimic) joints, URDF topological order.
        ee_link: Its end effector (``<end_effector parent_link>``, else its chain's tip).
        ee_reason: Which element named ``ee_link``.
        state: The named state used for the start pose, or "" (none).
        state_reason: Why that state (given, or the first of :data:`STATE_NAMES`).
        values: Joint name -> start value of ``state`` [rad] or [m].
        disabled: Disabled link pairs whose links both exist, sorted names per pair.
        warnings: One line each (naming the SRDF, not the URDF that users prefix), e.g. a
            disabled pair naming a missing link.
    """

    group: str
    group_reason: str
    joints: tuple[str, ...]
    ee_link: str
    ee_reason: str
    state: str
    state_reason: str
    values: tuple[tuple[str, float], ...]
    disabled: frozenset[tuple[str, str]]
    warnings: tuple[str, ...]


def _unknown(srdf: Srdf, what: str, name: str, known: Iterable[str], where: str = "") -> ModelError:
    known = list(known)
    close = difflib.get_close_matches(name, known, n=3)
    hint = f"did you mean {', '.join(close)}?" if close else f"{what}s: {', '.join(known)}"
    file = "SRDF" if what in ("group", "group_state") else "URDF"
    return ModelError(f"{srdf.path}: {where}{what} '{name}' is not in the {file} ({hint})")


def _path(spec: UrdfSpec, link: str) -> list[int]:
    """Frames from the root to ``link`` (inclusive), root first."""
    index = {n: i for i, n in enumerate(spec.links)}
    out, f = [], index[link]
    while True:
        out.append(f)
        j = spec.parent_joint[f]
        if j is None:
            return out[::-1]
        f = index[j.parent]


def _group_joints(srdf: Srdf, spec: UrdfSpec, group: Group, seen: tuple[str, ...] = ()) -> set[str]:
    links = set(spec.links)
    joints = {j.name: j for j in spec.parent_joint if j is not None}
    names: set[str] = set()
    for n in group.joints:
        if n not in joints:
            raise _unknown(srdf, "joint", n, joints, f"group '{group.name}': ")
        names.add(n)
    for n in group.links:
        if n not in links:
            raise _unknown(srdf, "link", n, links, f"group '{group.name}': ")
        pj = spec.parent_joint[spec.links.index(n)]
        if pj is not None:
            names.add(pj.name)
    for base, tip in group.chains:
        for n in (base, tip):
            if n not in links:
                raise _unknown(srdf, "link", n, links, f"group '{group.name}': chain: ")
        up, down = _path(spec, base), _path(spec, tip)
        if up != down[: len(up)]:
            raise ModelError(
                f"{srdf.path}: group '{group.name}': chain: '{base}' is not an ancestor of '{tip}'"
            )
        names.update(spec.parent_joint[f].name for f in down[len(up) :])  # type: ignore[union-attr]
    for sub in group.subgroups:
        g = srdf.group(sub)
        if g is None:
            raise _unknown(srdf, "group", sub, [x.name for x in srdf.groups])
        if sub not in seen:
            names |= _group_joints(srdf, spec, g, (*seen, group.name))
    return names


def _actuated(spec: UrdfSpec, names: set[str]) -> tuple[str, ...]:
    return tuple(
        j.name
        for j in spec.parent_joint
        if j is not None and j.name in names and j.type != "fixed" and not j.mimic
    )


def _group_ee(srdf: Srdf, spec: UrdfSpec, group: Group, joints: tuple[str, ...]) -> tuple[str, str]:
    for by in ("parent_group", "group"):
        for name, link, g, pg in srdf.end_effectors:
            if (pg if by == "parent_group" else g) == group.name:
                if link not in spec.links:
                    raise _unknown(srdf, "link", link, spec.links, f"end_effector '{name}': ")
                return link, f"SRDF end_effector '{name}' ({by} {group.name})"
    if group.chains:
        return group.chains[-1][1], f"SRDF group {group.name}: the tip of its chain"
    if not joints:
        raise ModelError(f"{srdf.path}: group '{group.name}' has no actuated joints")
    last = [j for j in spec.parent_joint if j is not None and j.name in joints][-1]
    return last.child, f"SRDF group {group.name}: the child link of its last joint {last.name}"


def _depth(spec: UrdfSpec, link: str) -> int:
    return sum(
        spec.parent_joint[f].type != "fixed"  # type: ignore[union-attr]
        for f in _path(spec, link)[1:]
    )


def _default_group(srdf: Srdf, spec: UrdfSpec) -> tuple[Group, str]:
    owners = {pg or g for _, _, g, pg in srdf.end_effectors}
    scored = []
    for i, g in enumerate(srdf.groups):
        joints = _actuated(spec, _group_joints(srdf, spec, g))
        if not joints:
            continue
        link, _ = _group_ee(srdf, spec, g, joints)
        scored.append(((g.name in owners, _depth(spec, link), len(joints), -i), g, link))
    if not scored:
        raise ModelError(f"{srdf.path}: no group with actuated joints of the URDF")
    key, g, link = max(scored, key=lambda s: s[0])
    owner = "it owns an end effector and " if key[0] else ""
    return g, (
        f"default: {owner}its end effector {link} ends the longest chain of the groups "
        f"({key[1]} actuated joints from the root)"
    )


def _state(
    srdf: Srdf, spec: UrdfSpec, name: str | None, group: str
) -> tuple[GroupState | None, str]:
    if name is not None:
        found = [s for s in srdf.states if s.name == name]
        if not found:
            raise _unknown(srdf, "group_state", name, [s.name for s in srdf.states])
        mine = [s for s in found if s.group == group]
        return (mine or found)[0], "given (--state, run-file key state)"
    for n in STATE_NAMES:
        found = [s for s in srdf.states if s.name == n]
        if found:
            mine = [s for s in found if s.group == group]
            return (mine or found)[0], f"default: the first of {', '.join(STATE_NAMES)} in the SRDF"
    return None, ""


def resolve(spec: UrdfSpec, srdf: Srdf, group: str | None, state: str | None) -> Semantics:
    """Resolve ``srdf``'s group ``group`` and state ``state`` against ``spec``.

    Args:
        spec: The parsed URDF.
        srdf: The parsed SRDF.
        group: Group name; None: the group that owns an end effector, then the one whose
            end effector is deepest (most actuated joints from the root), then the one with
            most joints, then the first in the file.
        state: ``group_state`` name; None: the first of :data:`STATE_NAMES` that exists
            (one of the group's own first), else no state.

    Raises:
        ModelError: A group, state, joint or link that does not exist (with suggestions),
            or a state value outside its joint's limits.
    """
    if group is None:
        g, group_reason = _default_group(srdf, spec)
    else:
        found = srdf.group(group)
        if found is None:
            raise _unknown(srdf, "group", group, [x.name for x in srdf.groups])
        g, group_reason = found, "given (--group, run-file key group)"
    joints = _actuated(spec, _group_joints(srdf, spec, g))
    if not joints:
        raise ModelError(f"{srdf.path}: group '{g.name}' has no actuated joints")
    ee_link, ee_reason = _group_ee(srdf, spec, g, joints)
    st, state_reason = _state(srdf, spec, state, g.name)
    by_name = {j.name: j for j in spec.parent_joint if j is not None}
    values = () if st is None else st.values
    for n, v in values:
        j = by_name.get(n)
        if j is None:
            raise _unknown(srdf, "joint", n, by_name, f"group_state '{st.name}': ")  # type: ignore[union-attr]
        if not j.lower - 1e-9 <= v <= j.upper + 1e-9:
            raise ModelError(
                f"{srdf.path}: group_state '{st.name}': joint '{n}': value {v:g} is outside "  # type: ignore[union-attr]
                f"its limits [{j.lower:g}, {j.upper:g}]"
            )
    links = set(spec.links)
    disabled, warnings = set(), []
    missing = [(a, b) for a, b in srdf.disabled if a not in links or b not in links]
    for a, b in srdf.disabled:
        if a in links and b in links:
            disabled.add((min(a, b), max(a, b)))
    if missing:
        shown = ", ".join(f"{a}|{b}" for a, b in missing[:5])
        more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
        warnings.append(
            f"SRDF {srdf.path.name}: {len(missing)} disable_collisions "
            f"pair{'s' * (len(missing) > 1)} name{'s' * (len(missing) == 1)} a link the URDF "
            f"lacks ({shown}{more}): ignored "
            "(the SRDF may be older or newer than the URDF)"
        )
    return Semantics(
        group=g.name,
        group_reason=group_reason,
        joints=joints,
        ee_link=ee_link,
        ee_reason=ee_reason,
        state="" if st is None else st.name,
        state_reason=state_reason,
        values=tuple(values),
        disabled=frozenset(disabled),
        warnings=tuple(warnings),
    )
