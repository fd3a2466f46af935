"""Pre-run checks: the start pose, the start's clearance, and values that look like slips.

Each either raises the one-line error of a bad input (exit 2, nothing written) or returns
warnings (one line each, no "warning:" prefix) that the run goes ahead with. The run loop
(:mod:`baornn_cli.sim.loop`) calls them from ``prepare``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from baornn_cli.errors import ConfigError, InfeasibleError
from baornn_cli.inputs.config import (
    DMIN_PLAUSIBLE,
    PENALTY_DESIGN_RANGE,
    PENALTY_REF_D,
    TS_DESIGN_RANGE,
    RunConfig,
)
from baornn_cli.inputs.trajectory import Trajectory
from baornn_cli.robot.model import Robot

if TYPE_CHECKING:
    from baornn_cli.sim.loop import Experiment

#: A start value this close to a joint limit [rad] or [m] is "on the limit" (a warning).
ON_LIMIT = 1e-6


def _unit(joint_type: str) -> str:
    return "m" if joint_type == "prismatic" else "rad"


def _looks_like_degrees(robot: Robot, q0: np.ndarray, i: int) -> bool:
    """Whether the value of joint ``i`` in ``q0`` looks like degrees typed for radians.

    Yes for a revolute joint's value beyond 2 pi, or when every value is an integer and one
    is beyond pi (never for a prismatic joint, in m).
    """
    if robot.joints[i].type == "prismatic":
        return False
    if abs(q0[i]) > 2 * math.pi:
        return True
    return bool(np.all(q0 == np.round(q0)) and np.any(np.abs(q0) > math.pi))


def start_configuration(config: RunConfig, robot: Robot) -> tuple[np.ndarray, list[str]]:
    """Return the start pose (``config.q0`` or the robot's default) and warnings about it.

    Raises:
        ConfigError: ``q0`` has the wrong length or a value outside its joint's limits
            (naming the option, the joint and the unit; degrees are recognised).
    """
    given = config.q0 is not None
    label = config.origins.get("q0", "--q0") if given else "default start pose"
    q0 = robot.home.copy() if config.q0 is None else np.asarray(config.q0, dtype=float)
    m = len(robot.joints)
    if q0.shape != (m,):
        raise ConfigError(
            f"{label}: has {q0.size} values, the robot has {m} controlled joints "
            f"({', '.join(j.name for j in robot.joints)}; rad, or m for prismatic joints)"
        )
    outside = (q0 < robot.lower) | (q0 > robot.upper)
    if outside.any():
        i = int(np.argmax(outside))
        j = robot.joints[i]
        u = _unit(j.type)
        hint = ""
        if _looks_like_degrees(robot, q0, i):
            hint = (
                f"; {q0[i]:g} looks like degrees; {label.rpartition(' ')[2]} takes radians "
                f"({q0[i]:g}° = {math.radians(q0[i]):.4f} rad)"
            )
        raise ConfigError(
            f"{label}: joint {j.name} = {q0[i]:.6g} {u} is outside its limits "
            f"[{j.lower:.6g}, {j.upper:.6g}] {u}{hint}"
        )
    on = [
        f"{j.name} = {v:.6g} {_unit(j.type)} on its {side} limit"
        for j, v in zip(robot.joints, q0, strict=True)
        for side, limit in (("lower", j.lower), ("upper", j.upper))
        if abs(v - limit) <= ON_LIMIT
    ]
    warnings = []
    if on:
        warnings.append(
            f"{label}: {', '.join(on)}: the controller's steps are clipped there, so the arm "
            "can only move that joint away from the limit (start inside the limits: --q0)"
        )
    return q0, warnings


def check_start(exp: Experiment) -> None:
    """Check the start pose against the obstacles at t = 0 and, if on, the self pairs.

    Raises:
        InfeasibleError: A link collides at the start, or is closer than ``dmin`` (with
            the constraint), or a self pair is closer than ``dself_min`` (self-collision on).
    """
    exp.engine.set_time(0.0)
    _check_self_start(exp)
    if not exp.engine.n_links or not exp.scene.obstacles:
        return
    d = exp.engine.link_distances(exp.q0)
    i = int(np.argmin(d))
    link = exp.robot.collision_links[i].name
    p = exp.config.params
    if d[i] <= 0.0:  # a scene error whatever the constraint: the run would start inside
        raise InfeasibleError(
            f"{exp.scene.path or 'scene'}: link '{link}' collides with an obstacle at the start "
            "configuration (move the obstacle or set --q0)"
        )
    if p.dmin_constraint and d[i] <= p.dmin:  # name the option: dmin is as likely wrong
        origin = exp.config.origins.get("dmin")
        label = origin or "dmin"
        value = f"{p.dmin:g} m" + ("" if origin else " (the default)")
        clearance = f"link '{link}' is {d[i]:.4f} m from an obstacle of {exp.scene.path or 'scene'}"
        slip = dmin_slip(p.dmin, exp.robot.reach)
        if slip is not None:
            raise InfeasibleError(
                f"{label}: {value} {slip} (at the start, {clearance}; allowed: dmin < {d[i]:.4f} m)"
            )
        raise InfeasibleError(
            f"{label}: {value} is more than the start's clearance: {clearance} "
            f"(allowed: dmin < {d[i]:.4f} m; or move the obstacle, or set --q0)"
        )


def pair_names(exp: Experiment) -> list[tuple[str, str]]:
    """Link names of the engine's self pairs (in ``engine.self_distances`` order)."""
    links = exp.robot.collision_links
    return [(links[a].name, links[b].name) for a, b in exp.engine.self_pairs]


def _check_self_start(exp: Experiment) -> None:
    if not exp.config.self_collision or not len(exp.engine.self_pairs):
        return
    d = np.asarray(exp.engine.self_distances(exp.q0), dtype=float)
    i = int(np.argmin(d))
    limit = exp.config.dself_min
    if d[i] > limit:
        return
    a, b = pair_names(exp)[i]
    label = exp.config.origins.get("dself_min", "--dself-min")
    raise InfeasibleError(
        f"{label}: {limit:g} m is more than the start's self clearance: links '{a}' and '{b}' "
        f"are {d[i]:.4f} m apart (allowed: dself_min < {d[i]:.4f} m; or set --q0)"
    )


def dmin_slip(dmin: float, reach: float) -> str | None:
    """Why ``dmin`` [m] looks like a unit slip (mm typed as m), or None if it is plausible."""
    if dmin > reach:
        limit = f"the arm's reach ({reach:.3f} m)"
    elif dmin > DMIN_PLAUSIBLE:
        limit = f"{DMIN_PLAUSIBLE:g} m"
    else:
        return None
    return (
        f"is larger than {limit}: dmin is in metres, did you mean {dmin:g} mm = {dmin / 1000:g} m?"
    )


def unit_warnings(config: RunConfig, robot: Robot, trajectory: Trajectory) -> list[str]:
    """Values that are allowed but probably not meant: unit slips, a run past the path's end."""
    out: list[str] = []
    p = config.params
    slip = dmin_slip(p.dmin, robot.reach)
    if slip is not None:  # a start closer than dmin fails in check_start with this hint
        out.append(f"{config.origin('dmin')}: {p.dmin:g} m {slip}")
    lo, hi = TS_DESIGN_RANGE
    if not lo <= config.ts <= hi:
        out.append(
            f"{config.origin('ts')}: Ts = {config.ts:g} s is outside {lo:g} to {hi:g} s, the range "
            "the controllers are designed for (BAORNN's gain c1 ∝ Ts is tuned for Ts = 1 ms); "
            "Ts is in seconds: 1 ms = 0.001"
        )
    lam = lambda_warning(config)
    if lam is not None:
        out.append(lam)
    if config.duration is not None and config.duration > trajectory.duration:
        end = ", ".join(f"{v:.3f}" for v in trajectory.sample(trajectory.duration))
        out.append(
            f"{config.origin('duration')}: {config.duration:g} s is longer than the path "
            f"({trajectory.name}: {trajectory.duration:g} s); after t = {trajectory.duration:g} s "
            f"the reference holds the path's end point [{end}] for the remaining "
            f"{config.duration - trajectory.duration:g} s"
        )
    return out


def lambda_warning(config: RunConfig) -> str | None:
    """Why the run's Lambda looks unmeant, or None (Lambda = 0 and controllers without it: None).

    The penalty ``Lambda / d^beta`` at ``d = PENALTY_REF_D`` is compared with
    :data:`~baornn_cli.inputs.config.PENALTY_DESIGN_RANGE` [m], the scale of the tracking term.
    """
    from baornn_cli.control.uses import unused_params

    p = config.params
    if p.Lambda == 0 or "Lambda" in unused_params(config.controller):
        return None
    penalty = p.Lambda / PENALTY_REF_D**p.beta
    lo, hi = PENALTY_DESIGN_RANGE
    if lo <= penalty <= hi:
        return None
    lam_lo, lam_hi = (v * PENALTY_REF_D**p.beta for v in PENALTY_DESIGN_RANGE)
    return (
        f"{config.origin('lambda')}: Lambda = {p.Lambda:g} is outside {lam_lo:.3g} to "
        f"{lam_hi:.3g}: its penalty Lambda/d^beta at d = {PENALTY_REF_D:g} m is {penalty:.3g} m, "
        f"{'far above' if penalty > hi else 'far below'} the tracking error it is weighed "
        "against (mm to m); the paper's values are 0.002 and 0.005"
    )
