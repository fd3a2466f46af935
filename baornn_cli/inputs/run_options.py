"""The run options: one table for the run-file keys, the ``baornn run`` flags and their help.

Every key a run YAML file (``--config``), a sweep's ``base`` / ``grid`` or
``load_run_config`` overrides accept is one row of :data:`RUN_OPTIONS`: the key, the
dataclass field it sets, how its value is parsed, its flag and its help. The CLI builds
``baornn run``'s options from these rows, and the defaults come from the dataclasses in
:mod:`baornn_cli.inputs.config` (typer shows them), so nothing here restates a default.

To add a run option: add a field with a default to ``RunConfig`` (or ``ControllerParams``),
a range check there if it needs one, and a row here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from baornn_cli.errors import ConfigError
from baornn_cli.inputs.userfiles import as_bool, as_int, as_mapping, as_number, as_str

_E = ConfigError
Parse = Callable[[Any, str, Path | None], Any]
"""``parse(value, where, base_dir)``: the checked value, or ConfigError naming ``where``."""


def _scalar(check: Callable[[Any, str, type[ConfigError]], Any]) -> Parse:
    return lambda v, where, base: check(v, where, _E)


def as_path(value: Any, where: str, base: Path | None) -> Path:
    """A path; relative ones are relative to ``base`` (a run file's directory) if given."""
    p = Path(value).expanduser() if isinstance(value, Path) else Path(as_str(value, where, _E))
    return p if base is None or p.is_absolute() else base / p.expanduser()


def _as_traj(value: Any, where: str, base: Path | None) -> str:
    from baornn_cli.inputs.trajectory import is_builtin_name  # deferred: keeps config light

    text = str(value) if isinstance(value, Path) else as_str(value, where, _E)
    if isinstance(value, str) and is_builtin_name(text):
        return text
    return str(as_path(text, where, base))


def _as_controller(value: Any, where: str, base: Path | None) -> str:
    """A controller name or ``MODULE:CLASS``; a ``FILE.py:CLASS`` is relative to ``base``."""
    text = as_str(value, where, _E).strip()
    module, sep, cls = text.rpartition(":")
    if sep and module.endswith(".py") and base is not None:
        return f"{as_path(module, where, base)}:{cls}"
    return text


def _as_q0(value: Any, where: str, base: Path | None) -> tuple[float, ...]:
    if isinstance(value, str):
        try:
            return tuple(float(v) for v in value.replace(",", " ").split())
        except ValueError:
            raise _E(
                f"{where}: expected comma-separated numbers (e.g. 0,0.5,0,-1,0,1,0), got {value!r}"
            ) from None
    if not isinstance(value, list | tuple) or not value:
        raise _E(f"{where}: expected a list of joint values, got {value!r}")
    return tuple(as_number(v, f"{where}[{i}]", _E) for i, v in enumerate(value))


def _as_gains(value: Any, where: str, base: Path | None) -> dict[str, float]:
    if isinstance(value, list | tuple):  # command line: ["K=20", ...]
        pairs: dict[str, Any] = {}
        for item in value:
            name, sep, number = str(item).partition("=")
            if not sep or not name.strip():
                raise _E(f"{where}: expected NAME=VALUE, got {item!r}")
            try:
                pairs[name.strip()] = float(number)
            except ValueError:
                raise _E(f"{where}: {name.strip()}: expected a number, got {number!r}") from None
        value = pairs
    data = as_mapping(value, where, _E)
    return {str(k): as_number(v, f"{where}: {k}", _E) for k, v in data.items()}


def _as_paths(value: Any, where: str, base: Path | None) -> tuple[Path, ...]:
    items = value if isinstance(value, list | tuple) else [value]
    return tuple(as_path(v, f"{where}[{i}]", base) for i, v in enumerate(items))


_NUMBER, _INT, _BOOL, _STR = _scalar(as_number), _scalar(as_int), _scalar(as_bool), _scalar(as_str)


@dataclass(frozen=True, slots=True)
class RunOption:
    """One run option: a run-file key and the ``baornn run`` flag that sets it.

    Attributes:
        key: Run-file key (``ee_link``).
        field: The ``RunConfig`` or ``ControllerParams`` field it sets (``ee_link``).
        parse: Checks and converts a value (see :data:`Parse`).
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
        _as_traj,
        "str",
        "Trajectory: a built-in name or a YAML/CSV trajectory file.",
        metavar="NAME|FILE",
    ),
    _opt(
        "duration",
        "duration",
        _NUMBER,
        "float",
        "Run the first S seconds (0: step 0 only); past the path's end the reference holds "
        "its end point.",
        metavar="S",
        none="the whole path",
    ),
    _opt(
        "controller",
        "controller",
        _as_controller,
        "str",
        "Controller: a built-in name, an installed plugin, MODULE:CLASS or FILE.py:CLASS.",
        metavar="NAME",
    ),
    _opt(
        "gains",
        "gains",
        _as_gains,
        "strs",
        "Controller gain NAME=VALUE (repeatable).",
        flag="--gain",
        metavar="NAME=VALUE",
        none="each gain's own",
    ),
    _opt(
        "lambda",
        "Lambda",
        _NUMBER,
        "float",
        "Obstacle-penalty weight Lambda, ≥ 0 (0: no avoidance).",
        metavar="L",
    ),
    _opt(
        "dmin",
        "dmin",
        _NUMBER,
        "float",
        "Minimum link-obstacle distance d_min [m], ≥ 0.",
        metavar="M",
    ),
    _opt(
        "dmin_constraint",
        "dmin_constraint",
        _BOOL,
        "bool",
        "Enforce d > d_min (off: collisions are allowed and recorded, as in the paper's Fig. 3).",
    ),
    _opt("beta", "beta", _NUMBER, "float", "Penalty exponent beta, > 0.", metavar="B"),
    _opt(
        "c1",
        "c1",
        _NUMBER,
        "float",
        "Antenna gain c1 > 0: lambda_k = c1 sqrt(g_k); ∝ Ts.",
        metavar="C1",
    ),
    _opt(
        "c2",
        "c2",
        _NUMBER,
        "float",
        "Step ratio c2 in (0, 10]: delta_k = c2 lambda_k.",
        metavar="C2",
    ),
    _opt(
        "iterations",
        "iterations",
        _INT,
        "int",
        "Search iterations per control step, ≥ 1.",
        metavar="N",
    ),
    _opt(
        "antenna_from_tracking",
        "antenna_from_tracking",
        _BOOL,
        "bool",
        "Size the antennae from the tracking term only (no ripple from the penalty).",
        flag="--antenna-from-tracking/--antenna-from-objective",
    ),
    _opt("ts", "ts", _NUMBER, "float", "Control period Ts [s] (1 ms = 0.001).", metavar="S"),
    _opt("seed", "seed", _INT, "int", "Seed of the controller's random numbers, ≥ 0.", metavar="N"),
    _opt(
        "q0",
        "q0",
        _as_q0,
        "str",
        "Start joint positions, comma-separated [rad; m for prismatic joints].",
        metavar="Q1,Q2,...",
        none="home: 0, or mid-range where 0 is outside the limits",
    ),
    _opt(
        "self_collision",
        "self_collision",
        _BOOL,
        "bool",
        "Also keep the arm's non-adjacent links apart (link-link distances).",
    ),
    _opt(
        "dself_min",
        "dself_min",
        _NUMBER,
        "float",
        "Minimum link-link distance [m] with --self-collision, ≥ 0.",
        metavar="M",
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
        _STR,
        "str",
        "End-effector link.",
        metavar="LINK",
        none="the tip of the longest actuated chain",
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
        _as_paths,
        "paths",
        "Directory searched for package:// meshes (repeatable).",
        flag="--package-path",
        metavar="DIR",
        none="none; the URDF's own directory is always searched",
    ),
    _opt(
        "engine",
        "engine",
        _STR,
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
