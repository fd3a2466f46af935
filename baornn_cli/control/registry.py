"""Controllers by name: the single place that maps ``--controller NAME`` to a class."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from baornn_cli.control.baornn import Baornn, BaornnGains
from baornn_cli.control.base import Controller
from baornn_cli.control.gains import build_gains, gain_names
from baornn_cli.control.jmpi import Jmpi, JmpiGains, JmpiNullspace, NullspaceGains
from baornn_cli.control.objective import Objective
from baornn_cli.control.qp import Qp, QpGains
from baornn_cli.errors import ConfigError

if TYPE_CHECKING:
    from baornn_cli.sim.loop import Experiment

CONTROLLER_NAMES: tuple[str, ...] = ("baornn", "jmpi", "jmpi-nullspace", "qp")
"""Names ``--controller`` accepts; ``baornn`` (the paper's method) is the default."""

GAIN_NAMES: dict[str, tuple[str, ...]] = {
    "baornn": (),
    "jmpi": gain_names(JmpiGains),
    "jmpi-nullspace": gain_names(NullspaceGains),
    "qp": gain_names(QpGains),
}
"""Gain names each controller accepts in ``gains:`` / ``--gain NAME=VALUE``. BAORNN's
parameters are the run's own options (``--c1``, ``--c2``, ...), not gains."""


def check_gains(controller: str, gains: Mapping[str, float]) -> None:
    """Raise :class:`ConfigError` if ``gains`` holds a name ``controller`` does not accept.

    Args:
        controller: One of :data:`CONTROLLER_NAMES`.
        gains: Gain name -> value.
    """
    allowed = GAIN_NAMES[controller]
    for name in gains:
        if name not in allowed:
            raise ConfigError(
                f"gains: {name}: unknown gain for controller '{controller}' "
                f"(allowed: {', '.join(allowed) or 'none; use its own options'})"
            )


def make_controller(exp: Experiment, objective: Objective) -> Controller:
    """Build the controller the experiment's config names, seeded from its config.

    Args:
        exp: The prepared experiment.
        objective: The objective bound to the experiment (shared with the loop's logging).

    Raises:
        ConfigError: A gain the controller does not accept, or one out of range.
    """
    cfg = exp.config
    gains: Mapping[str, float] = getattr(cfg, "gains", None) or {}
    return build_controller(cfg.controller, exp, objective, gains)


def build_controller(
    name: str, exp: Experiment, objective: Objective, gains: Mapping[str, float]
) -> Controller:
    """Build controller ``name`` for ``exp`` with ``gains``, whatever the config names.

    Args:
        name: One of :data:`CONTROLLER_NAMES`.
        exp: The prepared experiment (sampling time, seed, BAORNN parameters).
        objective: The objective bound to the experiment.
        gains: Gain name -> value; unspecified gains keep their defaults.

    Raises:
        ConfigError: Unknown controller, a gain it does not accept, or one out of range.
    """
    cfg = exp.config
    if name not in CONTROLLER_NAMES:
        raise ConfigError(f"controller: unknown {name!r} (allowed: {', '.join(CONTROLLER_NAMES)})")
    check_gains(name, gains)
    if name == "jmpi":
        return Jmpi(objective, build_gains(JmpiGains, gains, name), cfg.ts)
    if name == "jmpi-nullspace":
        return JmpiNullspace(objective, build_gains(NullspaceGains, gains, name), cfg.ts)
    if name == "qp":
        return Qp(objective, build_gains(QpGains, gains, name), cfg.ts)
    p = cfg.params
    bg = BaornnGains(p.c1, p.c2, p.iterations, p.antenna_from_tracking)
    return Baornn(objective, bg, np.random.default_rng(cfg.seed))
