"""Read a MoveIt SRDF file into plain records, and find one beside a URDF.

An SRDF names what a URDF leaves implicit: planning groups (a chain, joints, links or
other groups), end effectors (``<end_effector parent_link=...>``), named poses
(``<group_state>``) and link pairs that never collide (``<disable_collisions>``).
:mod:`baornn_cli.robot.semantics` resolves these records against a parsed URDF.

Parsed here with lxml (already a dependency for URDFs, and it gives line numbers): no
maintained SRDF parser is on PyPI, and pinocchio's (``loadReferenceConfigurations``,
``removeCollisionPairs``) needs a pinocchio model of the URDF, which our loader does not
build (it compiles its own chain), and answers a missing name with a C++ exception
rather than the name.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from baornn_cli.errors import ModelError

__all__ = ["Group", "GroupState", "Srdf", "find_srdf", "read_srdf"]


@dataclass(frozen=True, slots=True)
class Group:
    """One ``<group>``: its members as written (resolved against the URDF elsewhere).

    Attributes:
        name: Group name.
        joints: ``<joint name>`` members, file order.
        links: ``<link name>`` members (each brings its parent joint), file order.
        chains: ``<chain base_link tip_link>`` members as (base, tip).
        subgroups: ``<group name>`` members (other groups, included whole).
    """

    name: str
    joints: tuple[str, ...] = ()
    links: tuple[str, ...] = ()
    chains: tuple[tuple[str, str], ...] = ()
    subgroups: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class GroupState:
    """One ``<group_state>``: a named pose of a group.

    Attributes:
        name: State name (``ready``, ``home``, ...).
        group: The group it is a pose of ("" when the file names none).
        values: Joint name -> value [rad] or [m] (the first value of each joint).
    """

    name: str
    group: str
    values: tuple[tuple[str, float], ...]


@dataclass(frozen=True, slots=True)
class Srdf:
    """A parsed SRDF.

    Attributes:
        path: The SRDF file.
        groups: The groups, file order.
        states: The named poses, file order.
        end_effectors: ``(name, parent_link, group, parent_group)`` of each
            ``<end_effector>`` ("" for an attribute the file leaves out).
        disabled: Link pairs whose collisions are disabled, as written.
    """

    path: Path
    groups: tuple[Group, ...]
    states: tuple[GroupState, ...]
    end_effectors: tuple[tuple[str, str, str, str], ...]
    disabled: tuple[tuple[str, str], ...]

    def group(self, name: str) -> Group | None:
        """The group called ``name``, or None."""
        return next((g for g in self.groups if g.name == name), None)


def _attr(path: Path, el: object, name: str) -> str:
    value = el.get(name)  # type: ignore[attr-defined]
    if not value:
        line = el.sourceline  # type: ignore[attr-defined]
        raise ModelError(f"{path}: line {line}: <{el.tag}> without {name}=")  # type: ignore[attr-defined]
    return str(value)


def read_srdf(path: Path) -> Srdf:
    """Parse an SRDF file.

    Args:
        path: The SRDF file.

    Raises:
        ModelError: Unreadable file, malformed XML (with line number), a root other than
            ``<robot>``, a required attribute missing or a state value that is not a number.
    """
    from lxml import etree

    try:
        root = etree.parse(str(path)).getroot()
    except OSError as exc:
        raise ModelError(f"{path}: cannot read SRDF file ({exc})") from None
    except etree.XMLSyntaxError as exc:
        raise ModelError(f"{path}: line {exc.lineno}: malformed XML: {exc.msg}") from None
    if root.tag != "robot":
        raise ModelError(f"{path}: not an SRDF: the root element is <{root.tag}>, not <robot>")
    groups = []
    for g in root.iterfind("group"):
        groups.append(
            Group(
                name=_attr(path, g, "name"),
                joints=tuple(_attr(path, e, "name") for e in g.iterfind("joint")),
                links=tuple(_attr(path, e, "name") for e in g.iterfind("link")),
                chains=tuple(
                    (_attr(path, e, "base_link"), _attr(path, e, "tip_link"))
                    for e in g.iterfind("chain")
                ),
                subgroups=tuple(_attr(path, e, "name") for e in g.iterfind("group")),
            )
        )
    states = []
    for s in root.iterfind("group_state"):
        values: dict[str, float] = {}
        for e in s.iterfind("joint"):
            text = _attr(path, e, "value").split()[0]
            try:
                values[_attr(path, e, "name")] = float(text)
            except ValueError:
                raise ModelError(
                    f"{path}: line {e.sourceline}: group_state '{s.get('name')}': joint "
                    f"'{e.get('name')}': value {text!r} is not a number"
                ) from None
        states.append(
            GroupState(_attr(path, s, "name"), s.get("group") or "", tuple(values.items()))
        )
    ees = tuple(
        (
            e.get("name") or "",
            _attr(path, e, "parent_link"),
            e.get("group") or "",
            e.get("parent_group") or "",
        )
        for e in root.iterfind("end_effector")
    )
    disabled = tuple(
        (_attr(path, e, "link1"), _attr(path, e, "link2"))
        for e in root.iterfind("disable_collisions")
    )
    return Srdf(path, tuple(groups), tuple(states), ees, disabled)


def find_srdf(urdf: Path) -> Path | None:
    """Return the SRDF that the usual package layouts put beside ``urdf``, or None.

    Looked for, in order: ``../srdf/<stem>.srdf`` (a ROS description package's ``urdf/``
    and ``srdf/`` folders), then ``<stem>.srdf`` next to the URDF.
    """
    for candidate in (urdf.parent.parent / "srdf" / f"{urdf.stem}.srdf", urdf.with_suffix(".srdf")):
        if candidate.is_file():
            return candidate
    return None
