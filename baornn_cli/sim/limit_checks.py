"""The run's joint limits before and during the loop: option checks, warnings, a plugin's clip.

:func:`check_limits` runs when a run is prepared (bad ``accel_limits``: exit 2, nothing
written; joints the URDF leaves unlimited: a warning); :func:`limit_step` is what the loop
does to the steps of a controller that does not apply the limits itself
(:data:`~baornn_cli.control.limits.LIMIT_AWARE`).
"""

from __future__ import annotations

import math

import numpy as np

from baornn_cli.control.base import StepOutput
from baornn_cli.control.limits import Limits, StepLimiter
from baornn_cli.errors import ConfigError
from baornn_cli.inputs.config import RunConfig
from baornn_cli.robot.model import Robot

__all__ = ["check_limits", "limit_step", "unlimited_joints"]


def unlimited_joints(robot: Robot) -> list[str]:
    """The controlled joints whose URDF gives no velocity limit (they stay unlimited)."""
    return [j.name for j in robot.joints if not math.isfinite(j.velocity)]


def check_limits(config: RunConfig, robot: Robot, applies_limits: bool) -> list[str]:
    """Check a run's limit options against its robot and controller; return its warnings.

    Args:
        config: The run configuration.
        robot: The loaded robot.
        applies_limits: Whether the run's controller applies the limits itself.

    Raises:
        ConfigError: ``accel_limits`` of the wrong length, or acceleration limits for a
            controller that does not apply the limits itself (one line naming the option).
    """
    Limits.of_run(robot.lower, robot.upper, robot.velocity, config)  # the length check
    if config.accel_limits is not None and not applies_limits:
        from baornn_cli.control.registry import CONTROLLER_NAMES  # deferred: registry -> sim

        raise ConfigError(
            f"{config.origin('accel_limits')}: controller {config.controller!r} does not "
            "apply the run's limits itself, so it cannot honour acceleration limits "
            f"(allowed: {', '.join(CONTROLLER_NAMES)}, or a controller class with "
            "applies_limits = True; or no acceleration limit)"
        )
    free = unlimited_joints(robot)
    if not config.velocity_limits or not free:
        return []
    return [
        f"{robot.urdf_path}: {', '.join(free)}: no <limit velocity> in the URDF; "
        "unlimited (velocity limits apply to the other joints)"
    ]


def limit_step(limiter: StepLimiter, q: np.ndarray, out: StepOutput) -> StepOutput:
    """Clip the step ``q -> out.q`` of a controller that does not into the run's limits.

    The clipped configuration's state is the loop's to compute (``state=None``); a step
    that is already inside comes back unchanged.
    """
    limiter.start(q)
    if out.q is q:
        return out
    q_next = limiter.clip(out.q.copy())
    if np.array_equal(q_next, out.q):
        return out
    dq = q_next - q
    return out._replace(q=q_next, state=None, step_size=math.sqrt(float(dq @ dq)))
