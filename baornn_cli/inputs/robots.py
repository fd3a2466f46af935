"""The ``robots:`` and ``tasks:`` run-file keys: several robots in one run, several end effectors.

A ``robots:`` entry places one robot in the world::

    robots:
      - name: left                  # prefix of its joint and link names: left/joint_1
        urdf: iiwa14.urdf           # default: the shipped iiwa 14
        base: {position: [0, 0, 0], rpy: [0, 0, 0]}   # or quaternion: [x, y, z, w]
        q0: [0, 0, 0, 0, 0, 0, 0]   # its start pose (default: its home)
        package_paths: [meshes]     # as the run's package_paths, for this URDF
        ee_link: tool0              # any other key goes to the robot loader as it is

A ``tasks:`` entry is one end effector and its path: ``{ee_link, traj,
orientation_weight?}``; on the command line ``--task EE_LINK=TRAJ`` (repeatable). Both are
parsed here into frozen records; :mod:`baornn_cli.robot.compose` builds the robot and
:mod:`baornn_cli.control.tasks` the paths.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.errors import ConfigError
from baornn_cli.inputs.shapes import quaternion_matrix, rpy_matrix
from baornn_cli.inputs.userfiles import as_mapping, as_number, as_str, read_yaml

__all__ = ["ROBOT_KEYS", "TASK_KEYS", "RobotEntry", "TaskEntry", "as_robots", "as_tasks"]

_E = ConfigError
ROBOT_KEYS = ("name", "urdf", "base", "q0", "package_paths")
"""Keys of a ``robots:`` entry read here; any other key is passed to the robot loader."""
LOADER_KEYS = ("ee_link", "ee_offset", "srdf", "group", "state", "find_srdf")
"""Robot-loader keys a ``robots:`` entry may set, as the run's keys of those names (its SRDF,
group and state, found beside its URDF unless ``find_srdf: false``)."""
TASK_KEYS = ("ee_link", "traj", "orientation_weight")
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


@dataclass(frozen=True, slots=True)
class RobotEntry:
    """One ``robots:`` entry, checked.

    Attributes:
        name: Prefix of the robot's joint and link names (letters, digits, ``_ . -``).
        urdf: Its URDF; None = the shipped iiwa 14.
        position: Base position in the world [m], shape (3,).
        rotation: Base orientation in the world, shape (3, 3).
        q0: Its start pose [rad or m]; None = its home.
        package_paths: Directories searched for its ``package://`` meshes.
        loader: Further keyword arguments of the robot loader (``ee_link``, ...).
    """

    name: str
    urdf: Path | None = None
    position: tuple[float, ...] = (0.0, 0.0, 0.0)
    rotation: tuple[tuple[float, ...], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    q0: tuple[float, ...] | None = None
    package_paths: tuple[Path, ...] = ()
    loader: Mapping[str, Any] = field(default_factory=dict)

    @property
    def base(self) -> np.ndarray:
        """The base pose in the world, shape (4, 4)."""
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self.rotation, self.position
        return T

    def to_dict(self) -> dict[str, Any]:
        """The entry as run-file keys (JSON-able; the rotation as a quaternion)."""
        from scipy.spatial.transform import Rotation

        out: dict[str, Any] = {"name": self.name}
        if self.urdf is not None:
            out["urdf"] = str(self.urdf)
        quat = Rotation.from_matrix(np.array(self.rotation)).as_quat()
        out["base"] = {"position": list(self.position), "quaternion": quat.tolist()}
        if self.q0 is not None:
            out["q0"] = list(self.q0)
        if self.package_paths:
            out["package_paths"] = [str(p) for p in self.package_paths]
        return {**out, **self.loader}


@dataclass(frozen=True, slots=True)
class TaskEntry:
    """One ``tasks:`` entry: an end-effector link and the path it follows.

    Attributes:
        ee_link: The link (``right/link_7`` in a run of several robots).
        traj: Built-in trajectory name or trajectory file.
        orientation_weight: Weight of an orientation term (0: position only).
    """

    ee_link: str
    traj: str
    orientation_weight: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """The entry as run-file keys."""
        out: dict[str, Any] = {"ee_link": self.ee_link, "traj": self.traj}
        if self.orientation_weight:
            out["orientation_weight"] = self.orientation_weight
        return out


def _list(value: Any, where: str, base: Path | None) -> list[Any]:
    if isinstance(value, Path | str) and not isinstance(value, list):
        text = str(value)
        path = Path(text) if base is None or Path(text).is_absolute() else base / text
        value = read_yaml(path, _E) if path.is_file() else _inline(text, where)
    if not isinstance(value, list | tuple) or not value:
        raise _E(f"{where}: expected a non-empty list, got {value!r}")
    return list(value)


def _inline(text: str, where: str) -> Any:
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        raise _E(f"{where}: {text!r} is neither a file nor a YAML list") from None


def _vector(value: Any, where: str, n: int) -> tuple[float, ...]:
    if not isinstance(value, list | tuple) or len(value) != n:
        raise _E(f"{where}: expected a list of {n} numbers, got {value!r}")
    return tuple(as_number(v, f"{where}[{i}]", _E) for i, v in enumerate(value))


def _rotation(base: Mapping[str, Any], where: str) -> np.ndarray:
    if "rpy" in base and "quaternion" in base:
        raise _E(f"{where}: give rpy or quaternion, not both")
    if "quaternion" in base:
        q = np.array(_vector(base["quaternion"], f"{where}.quaternion", 4))
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > 1e-3:
            raise _E(f"{where}.quaternion: norm {norm:.6g} is not 1 (order x, y, z, w)")
        return quaternion_matrix(q / norm)
    return rpy_matrix(np.array(_vector(base.get("rpy", [0, 0, 0]), f"{where}.rpy", 3)))


def _robot(item: Any, where: str, base_dir: Path | None) -> RobotEntry:
    from baornn_cli.inputs.option_values import as_path, as_paths, as_q0

    data = as_mapping(item, where, _E)
    if "name" not in data:
        raise _E(f"{where}.name: missing (required: the prefix of its joint and link names)")
    name = as_str(data["name"], f"{where}.name", _E)
    if not _NAME.match(name):
        raise _E(f"{where}.name: {name!r} (allowed: letters, digits, '_', '.', '-')")
    unknown = [k for k in data if k not in ROBOT_KEYS and k not in LOADER_KEYS]
    if unknown:
        allowed = ", ".join((*ROBOT_KEYS, *LOADER_KEYS))
        raise _E(f"{where}.{unknown[0]}: unknown key (allowed: {allowed})")
    base = as_mapping(data.get("base", {}), f"{where}.base", _E)
    for k in base:
        if k not in ("position", "rpy", "quaternion"):
            raise _E(f"{where}.base.{k}: unknown key (allowed: position, rpy, quaternion)")
    R = _rotation(base, f"{where}.base")
    urdf = data.get("urdf")
    q0 = data.get("q0")
    return RobotEntry(
        name=name,
        urdf=None if urdf is None else as_path(urdf, f"{where}.urdf", base_dir),
        position=_vector(base.get("position", [0, 0, 0]), f"{where}.base.position", 3),
        rotation=tuple(tuple(float(v) for v in row) for row in R),
        q0=None if q0 is None else as_q0(q0, f"{where}.q0", base_dir),
        package_paths=as_paths(data.get("package_paths", []), f"{where}.package_paths", base_dir),
        loader=_loader(data, where, base_dir),
    )


def _loader(data: Mapping[str, Any], where: str, base_dir: Path | None) -> dict[str, Any]:
    """The entry's robot-loader keyword arguments (:func:`~baornn_cli.robot.loader.load_robot`)."""
    from baornn_cli.inputs.option_values import as_path

    out = {k: data[k] for k in ("ee_link", "ee_offset") if k in data}
    for k in ("group", "state"):
        if k in data:
            out[k] = as_str(data[k], f"{where}.{k}", _E)
    if "srdf" in data:
        out["srdf"] = as_path(data["srdf"], f"{where}.srdf", base_dir)
    if "find_srdf" in data:
        if not isinstance(data["find_srdf"], bool):
            raise _E(f"{where}.find_srdf: {data['find_srdf']!r} (allowed: true, false)")
        out["discover_srdf"] = data["find_srdf"]
    return out


def as_robots(value: Any, where: str, base: Path | None) -> tuple[RobotEntry, ...]:
    """The ``robots:`` key: a list of entries, or a YAML file (or inline YAML) of one.

    Raises:
        ConfigError: Not a list, a bad entry (naming it and its key) or two robots of one
            name.
    """
    if isinstance(value, list | tuple) and all(isinstance(v, RobotEntry) for v in value):
        return tuple(value)  # also the empty list of a recorded config: one robot
    entries = tuple(
        _robot(item, f"{where}[{i}]", base) for i, item in enumerate(_list(value, where, base))
    )
    names = [e.name for e in entries]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise _E(f"{where}[{i}].name: duplicate robot name {n!r} (each robot needs its own)")
    return entries


def _task(item: Any, where: str, base: Path | None) -> TaskEntry:
    from baornn_cli.inputs.option_values import as_traj

    if isinstance(item, TaskEntry):
        return item
    if isinstance(item, str):  # the command line's EE_LINK=TRAJ
        link, sep, traj = item.partition("=")
        if not sep or not link.strip() or not traj.strip():
            raise _E(f"{where}: expected EE_LINK=TRAJ, got {item!r}")
        item = {"ee_link": link.strip(), "traj": traj.strip()}
    data = as_mapping(item, where, _E)
    unknown = [k for k in data if k not in TASK_KEYS]
    if unknown:
        raise _E(f"{where}.{unknown[0]}: unknown key (allowed: {', '.join(TASK_KEYS)})")
    for key in ("ee_link", "traj"):
        if data.get(key) is None:
            what = "an end-effector link" if key == "ee_link" else "a trajectory name or file"
            raise _E(f"{where}.{key}: missing (required: {what})")
    weight = as_number(data.get("orientation_weight", 0.0), f"{where}.orientation_weight", _E)
    if weight < 0:
        raise _E(f"{where}.orientation_weight: {weight:g} (allowed: >= 0)")
    return TaskEntry(
        ee_link=as_str(data["ee_link"], f"{where}.ee_link", _E),
        traj=as_traj(data["traj"], f"{where}.traj", base),
        orientation_weight=weight,
    )


def as_tasks(value: Any, where: str, base: Path | None) -> tuple[TaskEntry, ...]:
    """The ``tasks:`` key: a list of ``{ee_link, traj}`` (or ``EE_LINK=TRAJ`` strings).

    An empty list (a recorded config's) is no tasks: the run's ``ee_link`` on ``traj``.

    Raises:
        ConfigError: A bad entry, a missing ``traj`` or two tasks on one link.
    """
    items = value if isinstance(value, list | tuple) else [value]
    tasks = tuple(_task(item, f"{where}[{i}]", base) for i, item in enumerate(items))
    links = [t.ee_link for t in tasks]
    for i, link in enumerate(links):
        if link in links[:i]:
            raise _E(
                f"{where}[{i}].ee_link: {link!r} already has a task ({where}[{links.index(link)}]);"
                " one task per link"
            )
    return tasks
