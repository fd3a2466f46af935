"""The run options: one table for the run-file keys, the ``baornn run`` flags and their help.

Every key a run YAML file (``--config``), a sweep's ``base`` / ``grid`` or
``load_run_config`` overrides accept is one row of :data:`RUN_OPTIONS`: the key, the
dataclass field it sets, how its value is parsed (a parser of
:mod:`baornn_cli.inputs.option_values`), its flag and its help. The CLI builds
``baornn run``'s options from these rows, and the defaults come from the dataclasses in
:mod:`baornn_cli.inputs.config` (typer shows them), so nothing here restates a default.

To add a run option: add a field with a default to ``RunConfig`` (or ``ControllerParams``),
a range check in :mod:`baornn_cli.inputs.config_fields` if it needs one, and a row here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from baornn_cli.inputs.option_values import (
    BOOL,
    INT,
    NUMBER,
    STR,
    Parse,
    as_accel,
    as_controller,
    as_ee_offset,
    as_gains,
    as_path,
    as_paths,
    as_q0,
    as_traj,
    as_velocity_scale,
)
from baornn_cli.inputs.robots import as_robots, as_tasks

__all__ = ["OPTION_OF_KEY", "RUN_OPTIONS", "RunOption", "flag_name"]


@dataclass(frozen=True, slots=True)
class RunOption:
    """One run option: a run-file key and the ``baornn run`` flag that sets it.

    Attributes:
        key: Run-file key (``ee_link``).
        field: The ``RunConfig`` or ``ControllerParams`` field it sets (``ee_link``).
        parse: Checks and converts a value (see :data:`~baornn_cli.inputs.option_values.Parse`).
        help: The flag's help, without the default (typer shows it).
        kind: The flag's value type for the command line: ``float``, ``int``, ``str``,
            ``path``, ``bool`` (an on/off flag pair), ``paths`` or ``strs`` (repeatable).
        flag: The flag (``--ee-link``); for ``bool``, the on/off pair (``--x/--no-x``).
        metavar: What the flag's value looks like in the help; None = from its type.
        none: What a None default means (shown as the default), e.g. "the whole path".
        short: A one-letter flag too (``-o``), or None.
    """

    key: str
    field: str
    parse: Parse
    help: str
    kind: str
    flag: str = ""
    metavar: str | None = None
    none: str | None = None
    short: str | None = None

    @property
    def flags(self) -> tuple[str, ...]:
        """The flag names (one, or the on and off flags of a ``bool``)."""
        return tuple(self.flag.split("/"))

    @property
    def flags_with_short(self) -> tuple[str, ...]:
        """The flag (an on/off pair as one ``--x/--no-x``), then the short flag if any."""
        return (self.flag,) if self.short is None else (self.flag, self.short)


def _opt(key: str, field: str, parse: Parse, kind: str, help: str, **kw: Any) -> RunOption:
    flag = kw.pop("flag", None) or "--" + key.replace("_", "-")
    if kind == "bool" and "/" not in flag:
        flag = f"{flag}/--no-{flag[2:]}"
    return RunOption(key, field, parse, help, kind, flag, **kw)


RUN_OPTIONS: tuple[RunOption, ...] = (
    _opt(
        "traj",
        "traj",
        as_traj,
        "str",
        "Trajectory: a built-in name or a YAML/CSV trajectory file.",
        metavar="NAME|FILE",
    ),
    _opt(
        "duration",
        "duration",
        NUMBER,
        "float",
        "Run the first S seconds (0: step 0 only); past the path's end the reference holds "
        "its end point.",
        metavar="S",
        none="the whole path",
    ),
    _opt(
        "controller",
        "controller",
        as_controller,
        "str",
        "Controller: a built-in name, an installed plugin, MODULE:CLASS or FILE.py:CLASS.",
        metavar="NAME",
    ),
    _opt(
        "gains",
        "gains",
        as_gains,
        "strs",
        "Controller gain NAME=VALUE (repeatable).",
        flag="--gain",
        metavar="NAME=VALUE",
        none="each gain's own",
    ),
    _opt(
        "lambda",
        "Lambda",
        NUMBER,
        "float",
        "Obstacle-penalty weight Lambda, ≥ 0 (0: no avoidance).",
        metavar="L",
    ),
    _opt(
        "dmin",
        "dmin",
        NUMBER,
        "float",
        "Minimum link-obstacle distance d_min [m], ≥ 0.",
        metavar="M",
    ),
    _opt(
        "dmin_constraint",
        "dmin_constraint",
        BOOL,
        "bool",
        "Enforce d > d_min (off: collisions are allowed and recorded, as in the paper's Fig. 3).",
    ),
    _opt("beta", "beta", NUMBER, "float", "Penalty exponent beta, > 0.", metavar="B"),
    _opt(
        "c1",
        "c1",
        NUMBER,
        "float",
        "Antenna gain c1 > 0: lambda_k = c1 sqrt(g_k); ∝ Ts.",
        metavar="C1",
    ),
    _opt(
        "c2",
        "c2",
        NUMBER,
        "float",
        "Step ratio c2 in (0, 10]: delta_k = c2 lambda_k.",
        metavar="C2",
    ),
    _opt(
        "iterations",
        "iterations",
        INT,
        "int",
        "Search iterations per control step, ≥ 1.",
        metavar="N",
    ),
    _opt(
        "antenna_from_tracking",
        "antenna_from_tracking",
        BOOL,
        "bool",
        "Size the antennae from the tracking term only (no ripple from the penalty).",
        flag="--antenna-from-tracking/--antenna-from-objective",
    ),
    _opt("ts", "ts", NUMBER, "float", "Control period Ts [s] (1 ms = 0.001).", metavar="S"),
    _opt("seed", "seed", INT, "int", "Seed of the controller's random numbers, ≥ 0.", metavar="N"),
    _opt(
        "q0",
        "q0",
        as_q0,
        "str",
        "Start joint positions, comma-separated [rad; m for prismatic joints].",
        metavar="Q1,Q2,...",
        none="home: 0, or mid-range where 0 is outside the limits",
    ),
    _opt(
        "self_collision",
        "self_collision",
        BOOL,
        "bool",
        "Also keep the arm's non-adjacent links apart (link-link distances).",
    ),
    _opt(
        "dself_min",
        "dself_min",
        NUMBER,
        "float",
        "Minimum link-link distance [m] with --self-collision, ≥ 0.",
        metavar="M",
    ),
    _opt(
        "velocity_limits",
        "velocity_limits",
        BOOL,
        "bool",
        "Clip every executed step to the URDF's joint velocity limits (off: the paper's runs).",
    ),
    _opt(
        "velocity_scale",
        "velocity_scale",
        as_velocity_scale,
        "float",
        "Fraction of the URDF's velocity limits enforced, in (0, 1].",
        metavar="S",
    ),
    _opt(
        "accel_limits",
        "accel_limits",
        as_accel,
        "str",
        "Joint acceleration limit [rad/s²], one for every joint or one per joint: bounds "
        "|q_k+1 - 2 q_k + q_k-1| ≤ A Ts².",
        flag="--accel-limit",
        metavar="A|A1,A2,...",
        none="none",
    ),
    _opt(
        "urdf",
        "urdf",
        as_path,
        "path",
        "Robot URDF.",
        metavar="FILE",
        none="the shipped KUKA LBR iiwa 14",
    ),
    _opt(
        "ee_link",
        "ee_link",
        STR,
        "str",
        "End-effector link.",
        metavar="LINK",
        none="the tip of the longest actuated chain",
    ),
    _opt(
        "srdf",
        "srdf",
        as_path,
        "path",
        "MoveIt SRDF: its group's joints, end effector, named start pose and disabled pairs.",
        metavar="FILE",
        none="../srdf/NAME.srdf or NAME.srdf beside the URDF, if any",
    ),
    _opt(
        "group",
        "group",
        STR,
        "str",
        "SRDF planning group to control (others held).",
        metavar="NAME",
        none="the group whose end effector ends the longest chain",
    ),
    _opt(
        "state",
        "state",
        STR,
        "str",
        "SRDF group_state to start from (--q0 wins).",
        metavar="NAME",
        none="ready, home or default if the SRDF has one",
    ),
    _opt(
        "find_srdf",
        "find_srdf",
        BOOL,
        "bool",
        "Look for an SRDF beside the URDF (--no-srdf ignores one).",
        flag="--find-srdf/--no-srdf",
    ),
    _opt(
        "ee_offset",
        "ee_offset",
        as_ee_offset,
        "str",
        "Tool point and frame in the end-effector link: x,y,z [m],roll,pitch,yaw [rad] "
        "(the tracked point and, with an orientation, the tracked frame).",
        metavar="X,Y,Z,R,P,Y",
        none="the link frame itself",
    ),
    _opt(
        "orientation_weight",
        "orientation_weight",
        NUMBER,
        "float",
        "Orientation weight w_o > 0 [m/rad] of a trajectory with an orientation "
        "(the angle times w_o is the 6-D pose error's rotation part; 0.2: 1° weighs 3.5 mm).",
        metavar="W",
    ),
    _opt(
        "scene",
        "scene",
        as_path,
        "path",
        "Scene YAML of obstacles.",
        metavar="FILE",
        none="the shipped scene, one rock",
    ),
    _opt(
        "package_paths",
        "package_paths",
        as_paths,
        "paths",
        "Directory searched for package:// meshes (repeatable).",
        flag="--package-path",
        metavar="DIR",
        none="none; the URDF's own directory is always searched",
    ),
    _opt(
        "robots",
        "robots",
        as_robots,
        "path",
        "Several robots in one run: a YAML list of {name, urdf, base, q0, package_paths} "
        "(a file, or the run-file key robots:).",
        metavar="FILE",
        none="one robot, --urdf",
    ),
    _opt(
        "tasks",
        "tasks",
        as_tasks,
        "strs",
        "End effector EE_LINK follows path TRAJ (repeatable: one task per link).",
        flag="--task",
        metavar="EE_LINK=TRAJ",
        none="--ee-link on --traj",
    ),
    _opt(
        "engine",
        "engine",
        STR,
        "str",
        "Geometry engine: coal (pinocchio + coal) or fcl (certified python-fcl).",
        metavar="coal|fcl",
    ),
    _opt(
        "out",
        "out",
        as_path,
        "path",
        "Output log (.mcap).",
        metavar="FILE",
        short="-o",
        none="runs/<traj>-lambda<L>-seed<S>.mcap, with -<robot>, -<scene> and -<controller> "
        "after <traj> where not the shipped ones or baornn",
    ),
)
"""Every run option, in the order ``baornn run --help`` and ``RunConfig.to_dict()`` list them."""

OPTION_OF_KEY: dict[str, RunOption] = {o.key: o for o in RUN_OPTIONS}
"""Run-file key -> its row of :data:`RUN_OPTIONS`."""


def flag_name(key: str) -> str:
    """Return the ``baornn run`` flag of run-file key ``key`` (``ee_link`` -> ``--ee-link``).

    For an on/off pair, the "on" flag (``--dmin-constraint``).
    """
    return OPTION_OF_KEY[key].flags[0] if key in OPTION_OF_KEY else "--" + key.replace("_", "-")
