"""Run configuration: controller parameters and everything ``baornn run`` needs.

Values come from a run YAML file (``--config``) whose keys are the command-line
flag names with underscores (``lambda``, ``dmin``, ``ee_link``, ...), then from
command-line overrides, which win. Relative paths in a run file are relative to
that file, except ``traj`` when it is a built-in name such as ``circle``.
Defaults are the paper's, and our choices where it is silent (docs/method.md, "Defaults
and why").

The keys, their flags and help are one table, :data:`~baornn_cli.inputs.run_options.RUN_OPTIONS`;
to add an option, add a field with a default here (a range check in
:data:`~baornn_cli.inputs.config_fields.RANGES` if it needs one) and a row there. The
fields' type and range checks are in :mod:`baornn_cli.inputs.config_fields`, the options'
value parsers in :mod:`baornn_cli.inputs.option_values`. Controllers are listed in
:mod:`baornn_cli.control.registry`.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from baornn_cli.errors import ConfigError
from baornn_cli.inputs.config_fields import FieldError, validate_fields
from baornn_cli.inputs.option_values import as_accel
from baornn_cli.inputs.orientation import DEFAULT_ORIENTATION_WEIGHT
from baornn_cli.inputs.robots import RobotEntry, TaskEntry
from baornn_cli.inputs.run_options import OPTION_OF_KEY, RUN_OPTIONS, flag_name
from baornn_cli.inputs.userfiles import as_mapping, read_yaml

__all__ = [
    "DMIN_PLAUSIBLE",
    "ENGINES",
    "RUN_DEFAULTS",
    "RUN_KEYS",
    "TS_DESIGN_RANGE",
    "ControllerParams",
    "RunConfig",
    "flag_name",
    "load_run_config",
    "run_command",
]

ENGINES: tuple[str, ...] = ("coal", "fcl")
"""Geometry engines ``RunConfig.engine`` may take (see :mod:`baornn_cli.geometry.engine`)."""

TS_DESIGN_RANGE: tuple[float, float] = (1e-5, 0.05)
"""Control periods Ts [s] the controllers are meant for; a run outside is warned about.
BAORNN's gains are tuned for Ts = 1 ms (c1 ∝ Ts); 1 s is usually 1 ms typed as 1."""

PENALTY_DESIGN_RANGE: tuple[float, float] = (1e-4, 10.0)
"""The penalty Lambda / d^beta [m] at d = :data:`PENALTY_REF_D` a run is meant for: the
tracking term it is weighed against runs from a settled millimetre to a path's metre, and
a Lambda whose penalty lies outside this range (a decade beyond either end) is warned about
(``--lambda 5``, 0.005 typed in thousandths: the penalty swamps tracking)."""
PENALTY_REF_D = 0.1
"""Clearance [m] at which :data:`PENALTY_DESIGN_RANGE` is checked (a typical one)."""

DMIN_PLAUSIBLE = 1.0
"""Largest d_min [m] that is not taken for a unit slip (also capped by the arm's reach)."""


@dataclass(frozen=True, slots=True)
class ControllerParams:
    """Parameters of the BAORNN controller (eqs. 13, 16, 22, 23; docs/method.md).

    Attributes:
        Lambda: Weight of the obstacle penalty ``Lambda / d^beta``, ≥ 0; 0 turns
            avoidance off. Default 0.005 (the paper's circle runs).
        beta: Exponent of the penalty, > 0.
        dmin: Hard lower bound on every link–obstacle distance [m], ≥ 0.
        dmin_constraint: Enforce ``d_i > dmin`` (False: the paper's Fig. 3 runs).
        c1: Antenna gain, ``lambda_k = c1 sqrt(g_k)``, > 0 (∝ Ts).
        c2: Step ratio, ``delta_k = c2 lambda_k``, in (0, 10]; the paper suggests [1, 3].
        iterations: Optimiser iterations per control step, ≥ 1.
        antenna_from_tracking: Size the antennae from the tracking term alone.

    """

    Lambda: float = 0.005
    beta: float = 1.0
    dmin: float = 0.02
    dmin_constraint: bool = True
    c1: float = 0.002
    c2: float = 2.0
    iterations: int = 1
    antenna_from_tracking: bool = False

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True, slots=True)
class RunConfig:
    """Everything one ``baornn run`` needs, validated.

    Attributes:
        traj: Built-in trajectory name (``"circle"``) or path to a trajectory file.
        urdf: Robot URDF; None = the shipped iiwa14.
        ee_link: End-effector link; None = the SRDF group's, else the URDF's default.
        srdf: MoveIt SRDF of the robot; None = one found beside the URDF (``find_srdf``).
        group: SRDF group to control; None = the default group.
        state: SRDF ``group_state`` to start from; None = ready, home or default.
        find_srdf: Look for an SRDF beside the URDF when ``srdf`` is None.
        scene: Scene YAML; None = the shipped default scene.
        package_paths: Directories searched for ``package://`` meshes.
        controller: A controller of :mod:`baornn_cli.control.registry`: a built-in or
            plugin name, or ``MODULE:CLASS`` / ``FILE.py:CLASS`` (checked when the run
            is prepared, not here).
        params: Controller parameters.
        ts: Control period Ts [s], > 0.
        seed: Seed of the controller's random generator, ≥ 0.
        q0: Start configuration [rad or m], shape (m,); None = home. Its length
            is checked against the robot by the run, not here.
        duration: Run only the first ``duration`` seconds [s] (≥ 0; 0 runs step 0 only);
            None = whole path.
        out: Output MCAP; None = :func:`default_output`.
        gains: Controller-specific gains by name (baseline controllers; see
            ``baornn_cli.control.registry.GAIN_NAMES``).
        engine: Geometry engine, one of :data:`ENGINES`.
        self_collision: Also keep the arm's non-adjacent links apart (link–link pairs).
        dself_min: Minimum link–link distance [m] with ``self_collision``, ≥ 0.
        robots: Several robots in one run (:mod:`baornn_cli.inputs.robots`), composed into
            one; empty = the one robot of ``urdf``.
        tasks: End effectors and their paths; empty = one task, ``ee_link`` on ``traj``
            (with ``robots``: each robot's end effector on ``traj`` in its base frame).
        ee_offset: Tool point and frame in the end-effector link, ``x, y, z`` [m] and
            ``roll, pitch, yaw`` [rad]; None = the link frame.
        orientation_weight: ``w_o`` [m/rad] of a trajectory's orientation, > 0.
        velocity_limits: Clip every executed step to ``velocity_scale`` times the URDF's
            joint velocity limits (:mod:`baornn_cli.control.limits`); False: the paper's runs.
        velocity_scale: Fraction of the URDF's velocity limits enforced, in (0, 1].
        accel_limits: Joint acceleration limits [rad/s² or m/s²]: one value for every joint
            or one per joint (checked against the robot by the run); None: none.
        origins: Where each value was set, by run-file key: the message prefix naming it
            (``"command line: --dmin"``, ``"run.yaml: dmin"``); keys left at their
            defaults are absent. Not part of the config's value (ignored by ``==``).

    """

    traj: str
    urdf: Path | None = None
    ee_link: str | None = None
    srdf: Path | None = None
    group: str | None = None
    state: str | None = None
    find_srdf: bool = True
    scene: Path | None = None
    package_paths: tuple[Path, ...] = ()
    controller: str = "baornn"
    params: ControllerParams = field(default_factory=ControllerParams)
    ts: float = 0.001
    seed: int = 0
    q0: tuple[float, ...] | None = None
    duration: float | None = None
    out: Path | None = None
    gains: Mapping[str, float] = field(default_factory=dict)
    engine: str = "coal"
    self_collision: bool = False
    dself_min: float = 0.005
    robots: tuple[RobotEntry, ...] = ()
    tasks: tuple[TaskEntry, ...] = ()
    ee_offset: tuple[float, ...] | None = None
    orientation_weight: float = DEFAULT_ORIENTATION_WEIGHT
    velocity_limits: bool = True
    velocity_scale: float = 1.0
    accel_limits: tuple[float, ...] | None = None
    origins: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.traj, str) or not self.traj.strip():
            raise FieldError("RunConfig", "traj", "expected a trajectory name or file path")
        if not isinstance(self.controller, str) or not self.controller.strip():
            raise FieldError("RunConfig", "controller", "expected a controller name")
        if self.engine not in ENGINES:
            raise FieldError(
                "RunConfig", "engine", f"unknown {self.engine!r} (allowed: {', '.join(ENGINES)})"
            )
        if self.q0 is not None:
            q0 = tuple(self.q0)
            if not q0 or not all(
                not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)
                for v in q0
            ):
                raise FieldError(
                    "RunConfig", "q0", f"{self.q0!r} (allowed: a non-empty list of finite numbers)"
                )
            object.__setattr__(self, "q0", tuple(float(v) for v in q0))
        if self.ee_offset is not None:
            off = tuple(self.ee_offset)
            if len(off) != 6 or not all(
                not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)
                for v in off
            ):
                raise FieldError(
                    "RunConfig", "ee_offset",
                    f"{self.ee_offset!r} (allowed: six finite numbers x y z roll pitch yaw)",
                )  # fmt: skip
            object.__setattr__(self, "ee_offset", tuple(float(v) for v in off))
        object.__setattr__(self, "package_paths", tuple(Path(p) for p in self.package_paths))
        if self.accel_limits is not None:
            accel = as_accel(self.accel_limits, "RunConfig: accel_limits", None)
            object.__setattr__(self, "accel_limits", accel)
        if not isinstance(self.params, ControllerParams):
            raise FieldError("RunConfig", "params", "expected ControllerParams")
        validate_fields(self)

    def origin(self, key: str) -> str:
        """Return where run-file key ``key`` was set, as a message prefix (``--dmin``, ...).

        ``"command line: --dmin"`` or ``"run.yaml: dmin"``; just ``key`` for a default.
        """
        return self.origins.get(key, key)

    def to_dict(self) -> dict[str, Any]:
        """Return the config as run-file keys, JSON-able (paths as strings).

        ``RunConfig.from_dict(cfg.to_dict()) == cfg``.
        """
        out: dict[str, Any] = {}
        for key, (name, _) in _KEYS.items():
            value = getattr(self.params if name in _PARAM_FIELDS else self, name)
            if isinstance(value, Path):
                value = str(value)
            elif isinstance(value, tuple):
                value = [
                    str(v) if isinstance(v, Path) else v.to_dict() if hasattr(v, "to_dict") else v
                    for v in value
                ]
            elif isinstance(value, Mapping):
                value = dict(value)
            out[key] = value
        return out

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any], source: str = "config", base_dir: Path | None = None
    ) -> RunConfig:
        """Build a config from run-file keys, e.g. a parsed run YAML or ``to_dict()``.

        Args:
            data: Mapping of run-file keys to values; missing keys take defaults.
            source: Name of where the values came from, for error messages.
            base_dir: Directory that relative paths are relative to; None = as given.

        Raises:
            ConfigError: Unknown key, wrong type or value out of range.

        """
        return _build({k: (v, source, k, base_dir) for k, v in data.items()}, source)


_E = ConfigError
_PARAM_FIELDS = {f.name for f in dataclasses.fields(ControllerParams)}
_KEYS = {o.key: (o.field, o.parse) for o in RUN_OPTIONS}
"""Run-file key -> (dataclass field, parser)."""
RUN_KEYS: tuple[str, ...] = tuple(_KEYS)
"""Keys a run YAML file (and ``load_run_config`` overrides) may use."""

RUN_DEFAULTS: Mapping[str, Any] = {
    k: v for k, v in RunConfig(traj="-").to_dict().items() if k != "traj"
}
"""The default of every run-file key but ``traj`` (required), from the dataclasses above;
None where the default is decided at run time (shipped robot and scene, home, whole path,
:func:`~baornn_cli.sim.runner.default_output`)."""


def _build(entries: Mapping[str, tuple[Any, str, str, Path | None]], source: str) -> RunConfig:
    """Build a RunConfig from key -> (value, source, label, base dir)."""
    params: dict[str, Any] = {}
    run: dict[str, Any] = {}
    labels: dict[str, tuple[str, str]] = {}
    origins: dict[str, str] = {}
    for key, (value, src, label, base) in entries.items():
        if key not in _KEYS:
            raise _E(f"{src}: {label}: unknown key (allowed: {', '.join(RUN_KEYS)})")
        name, parse = _KEYS[key]
        parsed = None if value is None else parse(value, f"{src}: {label}", base)
        (params if name in _PARAM_FIELDS else run)[name] = parsed
        labels[name] = (src, label)
        origins[key] = f"{src}: {label}"
    if run.get("traj") is None:
        label = "--traj" if source == "command line" else "traj"
        raise _E(f"{source}: {label}: missing (required: a built-in name or a trajectory file)")
    if run.get("package_paths", ()) is None:
        run["package_paths"] = ()
    try:
        return RunConfig(**run, params=ControllerParams(**params), origins=origins)
    except FieldError as exc:
        src, label = labels.get(exc.name, (source, exc.name))
        raise ConfigError(f"{src}: {label}: {exc.problem}") from None


def load_run_config(path: Path | None, overrides: Mapping[str, Any]) -> RunConfig:
    """Read a run YAML file, then apply overrides (the command line), which win.

    Args:
        path: Run YAML file (keys: :data:`RUN_KEYS`), or None for defaults only.
        overrides: Run-file keys to values; None values (flags not given) and
            empty sequences are ignored. Relative paths here are relative to the
            current directory; labelled ``--flag-name`` in errors.

    Raises:
        ConfigError: One line naming the file (or "command line") and the key.

    """
    entries: dict[str, tuple[Any, str, str, Path | None]] = {}
    if path is not None:
        data = read_yaml(path, _E)
        data = {} if data is None else as_mapping(data, str(path), _E)
        entries = {k: (v, str(path), k, path.parent) for k, v in data.items()}
    for key, value in overrides.items():
        if value is None or (isinstance(value, list | tuple) and not value and key != "q0"):
            continue
        entries[key] = (value, "command line", flag_name(key), None)
    return _build(entries, str(path) if path is not None else "command line")


def run_command(config: RunConfig) -> list[str]:
    """Return a ``baornn run`` command line that makes ``config`` (its non-default options).

    ``load_run_config(None, <that command line's options>) == config``; a sweep records it
    in each run's metadata, so a single run of the sweep can be redone by hand.
    """
    argv = ["baornn", "run"]
    default = RunConfig(traj=config.traj).to_dict()
    for key, value in config.to_dict().items():
        if value == default[key] and key != "traj":
            continue
        opt = OPTION_OF_KEY[key]
        if opt.kind == "bool":
            argv.append(opt.flags[0] if value else opt.flags[1])
        elif key == "gains":
            argv += [a for name, v in value.items() for a in (opt.flag, f"{name}={v!r}")]
        elif key == "tasks":
            argv += [a for t in value for a in (opt.flag, f"{t['ee_link']}={t['traj']}")]
        elif key == "robots":
            argv += [opt.flag, json.dumps(value)]
        elif key == "package_paths":
            argv += [a for p in value for a in (opt.flag, p)]
        elif key in ("q0", "accel_limits"):
            argv += [opt.flag, ",".join(repr(v) for v in value)]
        else:
            argv += [opt.flag, repr(value) if isinstance(value, float) else str(value)]
    return argv
