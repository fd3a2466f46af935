"""Controllers by name: the one table of the controllers and their gains.

:data:`CONTROLLERS` lists the built-in controllers, each with the gains dataclass whose
fields ``--gain NAME=VALUE`` / ``gains:`` accept and the function building it from a
:class:`~baornn_cli.control.base.Setup`. ``--controller`` also takes an installed plugin's
name (entry-point group ``baornn.controllers``) or a class, ``MODULE:CLASS`` or
``FILE.py:CLASS`` (:mod:`baornn_cli.control.plugins`); :func:`resolve` turns any of these
into the same kind of entry.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from baornn_cli.control.baornn import Baornn, BaornnGains
from baornn_cli.control.base import Controller, Setup
from baornn_cli.control.gains import build_gains, gain_names
from baornn_cli.control.jmpi import Jmpi, JmpiGains, JmpiNullspace, NullspaceGains
from baornn_cli.control.objective import Objective
from baornn_cli.control.plugins import installed, is_spec, load_entry_point, load_spec
from baornn_cli.control.qp import Qp, QpGains
from baornn_cli.control.uses import USES, unused_params
from baornn_cli.errors import ConfigError

if TYPE_CHECKING:
    from baornn_cli.inputs.config import RunConfig
    from baornn_cli.sim.loop import Experiment


@dataclass(frozen=True, slots=True)
class ControllerEntry:
    """One controller ``--controller`` can name.

    Attributes:
        name: What ``--controller`` was given (a built-in name, plugin name or class spec).
        summary: One line for ``baornn run --help``.
        gains: Its gains dataclass (the names ``--gain`` accepts), or None: no gains.
        build: Builds the controller for one run.
        uses: The BAORNN parameters it reads (:mod:`~baornn_cli.control.uses`); None:
            undeclared, taken as all.
    """

    name: str
    summary: str
    gains: type | None
    build: Callable[[Setup], Controller]
    uses: frozenset[str] | None = None

    @property
    def unused(self) -> frozenset[str]:
        """The report parameters (``Lambda``, ``c1``, ``c2``) this controller ignores."""
        return unused_params(self.name, self.uses)

    @property
    def gain_names(self) -> tuple[str, ...]:
        """The gain names ``--gain NAME=VALUE`` accepts, in declaration order."""
        return () if self.gains is None else gain_names(self.gains)


def _baornn(s: Setup) -> Controller:
    p = s.params
    return Baornn(
        s.objective, BaornnGains(p.c1, p.c2, p.iterations, p.antenna_from_tracking), s.rng
    )


CONTROLLERS: dict[str, ControllerEntry] = {
    "baornn": ControllerEntry(
        "baornn",
        "the paper's beetle-antennae search; options --c1, --c2, ...",
        None,
        _baornn,
        USES["baornn"],
    ),
    "jmpi": ControllerEntry(
        "jmpi",
        "Jacobian pseudoinverse tracking, no avoidance",
        JmpiGains,
        lambda s: Jmpi(s.objective, s.gains, s.ts),
        USES["jmpi"],
    ),
    "jmpi-nullspace": ControllerEntry(
        "jmpi-nullspace",
        "pseudoinverse with obstacle avoidance in the null space",
        NullspaceGains,
        lambda s: JmpiNullspace(s.objective, s.gains, s.ts),
        USES["jmpi-nullspace"],
    ),
    "qp": ControllerEntry(
        "qp",
        "velocity QP with distance constraints",
        QpGains,
        lambda s: Qp(s.objective, s.gains, s.ts),
        USES["qp"],
    ),
}
"""The built-in controllers by name; ``baornn`` (the paper's method) is the default."""

CONTROLLER_NAMES: tuple[str, ...] = tuple(CONTROLLERS)
"""Built-in names ``--controller`` accepts."""

GAIN_NAMES: dict[str, tuple[str, ...]] = {n: e.gain_names for n, e in CONTROLLERS.items()}
"""Gain names each built-in controller accepts (from :data:`CONTROLLERS`)."""


def resolve(spec: str, where: str = "controller") -> ControllerEntry:
    """Return the controller ``spec`` names: built-in, installed plugin, or class spec.

    Args:
        spec: A built-in name, an entry-point name of group ``baornn.controllers``,
            ``MODULE:CLASS`` or ``FILE.py:CLASS``.
        where: Prefix of error messages (``command line: --controller``).

    Raises:
        ConfigError: Unknown name, or a plugin that does not load (one line).
    """
    if spec in CONTROLLERS:
        return CONTROLLERS[spec]
    cls = load_spec(spec, where) if is_spec(spec) else load_entry_point(spec, where)
    if cls is None:
        plugins = installed()
        extra = f", installed plugins ({', '.join(plugins)})" if plugins else ""
        raise ConfigError(
            f"{where}: unknown {spec!r} (allowed: {', '.join(CONTROLLERS)}{extra}, "
            "or a class as MODULE:CLASS or FILE.py:CLASS)"
        )
    gains = getattr(cls, "gains", None)
    if gains is not None and not (isinstance(gains, type) and dataclasses.is_dataclass(gains)):
        raise ConfigError(f"{where}: {spec}: its gains attribute must be a dataclass or None")
    doc = (cls.__doc__ or "").strip().splitlines()
    build: Callable[[Setup], Controller] = cls.from_setup  # type: ignore[attr-defined]
    uses = getattr(cls, "uses", None)
    uses = None if uses is None else frozenset(str(u) for u in uses)
    return ControllerEntry(spec, doc[0] if doc else cls.__name__, gains, build, uses)


def check_gains(
    controller: str | ControllerEntry, gains: Mapping[str, float], where: str = "gains"
) -> Any:
    """Return ``controller``'s gains dataclass filled from ``gains`` (None if it has none).

    Args:
        controller: A name :func:`resolve` accepts, or its entry.
        gains: Gain name -> value.
        where: Prefix of error messages: the file key or flag (``run.yaml: gains``, ``--gain``).

    Raises:
        ConfigError: A gain the controller does not accept, or one out of range.
    """
    entry = controller if isinstance(controller, ControllerEntry) else resolve(controller)
    try:
        return build_gains(entry.gains, gains, entry.name)
    except (ConfigError, ValueError, TypeError) as exc:  # messages "[gains: ]NAME: ..."
        text = " ".join(str(exc).split())
        raise ConfigError(f"{where}: {text.removeprefix('gains: ')}") from None


def check_controller(config: RunConfig) -> ControllerEntry:
    """Resolve a run's controller and check its gains, naming the file or flag that set them.

    Raises:
        ConfigError: ``run.yaml: controller: ...``, ``command line: --gain: K: ...``, ...
    """
    return _checked(config)[0]


def _checked(config: RunConfig) -> tuple[ControllerEntry, Any]:
    """A run's controller entry and its gains dataclass (errors name the file or flag)."""
    entry = resolve(config.controller, config.origin("controller"))
    return entry, check_gains(entry, config.gains, config.origin("gains"))


def setup(exp: Experiment, objective: Objective, gains: Any) -> Setup:
    """Return the :class:`Setup` controllers of ``exp`` are built from."""
    cfg = exp.config
    return Setup(objective, cfg.ts, np.random.default_rng(cfg.seed), cfg.params, gains)


def make_controller(exp: Experiment, objective: Objective) -> Controller:
    """Build the controller the experiment's config names, seeded from its config.

    Args:
        exp: The prepared experiment.
        objective: The objective bound to the experiment (shared with the loop's logging).

    Raises:
        ConfigError: A gain the controller does not accept, or one out of range.
    """
    entry, gains = _checked(exp.config)
    return entry.build(setup(exp, objective, gains))


def build_controller(
    name: str, exp: Experiment, objective: Objective, gains: Mapping[str, float]
) -> Controller:
    """Build controller ``name`` for ``exp`` with ``gains``, whatever the config names.

    Args:
        name: A name :func:`resolve` accepts.
        exp: The prepared experiment (sampling time, seed, BAORNN parameters).
        objective: The objective bound to the experiment.
        gains: Gain name -> value; unspecified gains keep their defaults.

    Raises:
        ConfigError: Unknown controller, a gain it does not accept, or one out of range.
    """
    entry = resolve(name)
    return entry.build(setup(exp, objective, check_gains(entry, gains)))


def short_name(spec: str) -> str:
    """A controller's name for file names: the class of ``MODULE:CLASS``, else ``spec``."""
    return spec.rpartition(":")[2] if is_spec(spec) else spec
