"""The robot and the paths of a run of several robots or several tasks (``robots:``, ``tasks:``).

:func:`assemble` loads each ``robots:`` entry, gives a robot the end effector a task names
(``right/link_7`` is link ``link_7`` of robot ``right``), composes them
(:mod:`baornn_cli.robot.compose`) and pairs each end effector with its path:

- ``tasks:`` given: each task's path, in the world frame;
- ``tasks:`` absent: each robot's end effector (its loader's default rule, or its
  ``ee_link``) follows the run's ``traj`` in that robot's base frame: what it would do
  alone.

A run of one robot with ``tasks:`` gives each task's link as an end effector: one is the
run's ``ee_link``; several are compiled together (:mod:`baornn_cli.robot.several_ee`), their
chains joined (a shared waist joint is one coordinate) and the links below the branch the
arms.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from baornn_cli.control.task_set import TaskPaths, in_frame
from baornn_cli.control.tasks import DEFAULT_ORIENTATION_WEIGHT, Task
from baornn_cli.errors import ConfigError, ModelError
from baornn_cli.inputs.config import RunConfig
from baornn_cli.inputs.reach import check_reach
from baornn_cli.inputs.resources import default_urdf
from baornn_cli.inputs.robots import RobotEntry
from baornn_cli.inputs.trajectory import load_trajectory
from baornn_cli.robot.compose import compose_robots, load_parts
from baornn_cli.robot.loader import load_robot, load_robot_of
from baornn_cli.robot.model import Robot
from baornn_cli.robot.several_ee import compile_several
from baornn_cli.robot.srdf import find_srdf, read_srdf
from baornn_cli.robot.urdf import read_urdf

__all__ = ["Assembly", "assemble", "is_multi", "load_own_robot"]


@dataclass(frozen=True, slots=True)
class Assembly:
    """The robot, tasks and start pose of a run of several robots or tasks.

    Attributes:
        robot: The composed robot (``ee_frames``: every task's end effector).
        tasks: The tasks, in the order of the log's per-task fields.
        reasons: Why each task's end effector and path (given, or the default rule).
        paths: Every task's path, sampled at once.
        config: The run config, with ``q0`` the robots' own start poses stacked where any
            robot gives one (and the run's ``q0`` does not).
    """

    robot: Robot
    tasks: tuple[Task, ...]
    reasons: tuple[str, ...]
    paths: TaskPaths
    config: RunConfig


def is_multi(config: RunConfig) -> bool:
    """Whether the run has several robots or a ``tasks:`` list."""
    return bool(config.robots or config.tasks)


def _suggest(link: str, names: list[str]) -> str:
    close = difflib.get_close_matches(link, names, n=3, cutoff=0.5)
    return f"did you mean {', '.join(close)}? " if close else ""


def _missing(where: str, link: str, names: list[str]) -> ConfigError:
    return ConfigError(
        f"{where}: {link!r} is not a link of the robots ({_suggest(link, names)}"
        f"links: {', '.join(names)})"
    )


def _own_ee(config: RunConfig) -> dict[str, tuple[str, int]]:
    """Robot name -> (its link a task names, the task's index); errors name the task."""
    names = [e.name for e in config.robots]
    out: dict[str, tuple[str, int]] = {}
    for i, task in enumerate(config.tasks):
        where = f"{config.origin('tasks')}[{i}].ee_link"
        robot, sep, link = task.ee_link.partition("/")
        if not sep or robot not in names:
            raise ConfigError(
                f"{where}: {task.ee_link!r} names no robot (write ROBOT/LINK; robots: "
                f"{', '.join(names)})"
            )
        if robot in out:
            raise ConfigError(
                f"{where}: robot {robot!r} already has a task (tasks[{out[robot][1]}]); "
                "one task per robot in a run of several robots"
            )
        out[robot] = (link, i)
    return out


def _entries(config: RunConfig) -> tuple[RobotEntry, ...]:
    """The robots: the ``robots:`` entries, or the run's own robot as the one entry."""
    if config.robots:
        return config.robots
    return (RobotEntry(name="", urdf=config.urdf, package_paths=config.package_paths),)


def assemble(config: RunConfig) -> Assembly:
    """Load and compose the robots and build the tasks of ``config`` (see module doc).

    Raises:
        ConfigError: A task on a link that does not exist (with suggestions), on a robot
            that has a task already, or a ``robots:`` entry its loader rejects.
        ModelError: A URDF that cannot be used.
        TrajectoryError: A path that cannot be used, or out of its robot's reach.
    """
    if not config.robots:  # one robot: one task, the run's ee_link on the task's path
        return _single(config)
    own = _own_ee(config)
    entries = [
        dataclasses.replace(e, loader={**e.loader, "ee_link": own[e.name][0]})
        if e.name in own
        else e
        for e in config.robots
    ]
    try:
        loaded = load_parts(entries)
    except ModelError as exc:  # a task's link the robot does not have: name the task
        if not own or "ee link" not in str(exc):
            raise
        robot = compose_robots(load_parts(config.robots))
        link, i = next(
            (f"{e.name}/{own[e.name][0]}", own[e.name][1]) for e in entries if e.name in own
        )
        raise _missing(
            f"{config.origin('tasks')}[{i}].ee_link", link, list(robot.frame_names)
        ) from None
    robot = compose_robots(loaded)
    tasks, frames, reasons = [], [], []
    order = sorted(range(len(entries)), key=lambda k: own.get(entries[k].name, ("", k))[1])
    for k in order if config.tasks else range(len(entries)):
        e, r = loaded[k]
        frame = robot.parts[k].frames.start + r.ee_frame
        if config.tasks:
            spec = config.tasks[own[e.name][1]]
            traj, weight, reason = load_trajectory(spec.traj), spec.orientation_weight, "given"
        else:
            traj = in_frame(load_trajectory(config.traj), e.base, e.name)
            weight, reason = 0.0, f"{r.ee_reason}; the run's path in its base frame"
        shoulder = e.base[:3, :3] @ r.shoulder + e.base[:3, 3]
        check_reach(traj, shoulder, r.reach, f"robot {e.name}: {traj.label}")
        tasks.append(Task(traj, robot.frame_names[frame], weight or DEFAULT_ORIENTATION_WEIGHT))
        frames.append(frame)
        reasons.append(reason)
    _check_tasks(config, tasks)
    robot = dataclasses.replace(
        robot, ee_frame=frames[0], ee_link=robot.frame_names[frames[0]], ee_frames=tuple(frames)
    )
    config = _with_q0(config, loaded)
    return Assembly(robot, tuple(tasks), tuple(reasons), TaskPaths(tasks), config)


def _with_q0(config: RunConfig, loaded: list[tuple[RobotEntry, Robot]]) -> RunConfig:
    if config.q0 is not None or all(e.q0 is None for e, _ in loaded):
        return config
    q0 = np.concatenate([r.home if e.q0 is None else np.array(e.q0) for e, r in loaded])
    origins = {**config.origins, "q0": f"{config.origin('robots')}: q0"}
    return dataclasses.replace(config, q0=tuple(q0.tolist()), origins=origins)


def _single(config: RunConfig) -> Assembly:
    """One robot: one task (its ee_link and path), or several end effectors of one URDF."""
    names = list(load_robot(config.urdf, None, config.package_paths).frame_names)
    for i, task in enumerate(config.tasks):
        if task.ee_link not in names:
            raise _missing(f"{config.origin('tasks')}[{i}].ee_link", task.ee_link, names)
    links = [t.ee_link for t in config.tasks]
    if len(links) == 1:
        robot = load_own_robot(config, links[0])
        traj = load_trajectory(config.tasks[0].traj)
        check_reach(traj, robot.shoulder, robot.reach, traj.source or config.tasks[0].traj)
    else:
        urdf = config.urdf if config.urdf is not None else default_urdf()
        robot = _srdf_pairs(compile_several(read_urdf(urdf), links, config.package_paths), config)
    tasks = tuple(
        Task(load_trajectory(t.traj), t.ee_link, t.orientation_weight or DEFAULT_ORIENTATION_WEIGHT)
        for t in config.tasks
    )
    _check_tasks(config, tasks)
    return Assembly(robot, tasks, ("given",) * len(tasks), TaskPaths(tasks), config)


def load_own_robot(config: RunConfig, ee_link: str | None) -> Robot:
    """The run's own robot (``urdf``, its SRDF keys, ``ee_offset``) with ``ee_link``."""
    return load_robot_of({**config.to_dict(), "ee_link": ee_link})


def _srdf_pairs(robot: Robot, config: RunConfig) -> Robot:
    """``robot`` with its SRDF's disabled pairs (self and arm–arm pairs then leave them out).

    Several end effectors of one URDF: the SRDF's group and state are not used (the tasks
    choose the joints), only its disabled pairs whose links both exist.
    """
    srdf = config.srdf
    if srdf is None and config.find_srdf and config.urdf is not None:
        srdf = find_srdf(config.urdf)
    if srdf is None:
        return robot
    links = set(robot.frame_names)
    pairs = frozenset(
        (min(a, b), max(a, b)) for a, b in read_srdf(srdf).disabled if a in links and b in links
    )
    return dataclasses.replace(robot, disabled_pairs=pairs)


def _check_tasks(config: RunConfig, tasks: Sequence[Task]) -> None:
    """Several tasks track positions only: refuse a path with an orientation."""
    oriented = [i for i, t in enumerate(tasks) if t.oriented]
    if len(tasks) > 1 and oriented:
        raise ConfigError(
            f"{config.origin('tasks')}[{oriented[0]}].traj: {tasks[oriented[0]].trajectory.label} "
            "has an orientation; several tasks track positions only (allowed: a path without "
            "orientation)"
        )
