"""The run loop: a trajectory, a controller and a sink, one call per control step.

:func:`prepare` loads and validates everything a run needs before the first step (so bad
input fails with exit code 2 and nothing written); :func:`simulate` runs the loop. The loop
knows a sink (the recorder, or nothing), not a file format.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from baornn_cli.control.base import Controller
from baornn_cli.control.objective import Objective, ObjectiveParams
from baornn_cli.control.registry import check_gains, make_controller
from baornn_cli.errors import ConfigError, InfeasibleError
from baornn_cli.geometry.engine import Engine, make_engine
from baornn_cli.inputs.config import DMIN_PLAUSIBLE, TS_DESIGN_RANGE, RunConfig
from baornn_cli.inputs.resources import foreign_robot_scene
from baornn_cli.inputs.scene import Scene, load_scene
from baornn_cli.inputs.trajectory import Trajectory, check_reach, check_workspace, load_trajectory
from baornn_cli.robot.model import Robot, load_robot
from baornn_cli.robot.workspace import workspace
from baornn_cli.sim.runstats import RunStats

#: Control steps whose reference is sampled at once (bounded memory on long runs).
REFERENCE_CHUNK = 4096
#: Steps between polls of ``should_stop`` (a stop request ends the run within ~16 ms of sim).
STOP_POLL = 16


class StepSink(Protocol):
    """Where the loop sends each step (the recorder implements this)."""

    def frame_due(self, t: float) -> bool:
        """Whether a visual frame (poses, closest points) is wanted at time ``t``."""
        ...

    def write_step(
        self,
        step: int,
        t: float,
        q: np.ndarray,
        x_ref: np.ndarray,
        x_ee: Sequence[float],
        error: float,
        min_distance: float,
        link_distances: np.ndarray,
        objective: float,
        accepted: bool,
        antenna_length: float,
        step_size: float,
        compute_us: float,
        poses: np.ndarray | None = None,
        closest: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Record one control step (fields as in the ``/baornn/step`` message)."""
        ...


class NullSink:
    """A sink that records nothing (benchmarks, quick checks)."""

    def frame_due(self, t: float) -> bool:  # noqa: D102
        return False

    def write_step(self, *args: object, **fields: object) -> None:  # noqa: D102
        pass


@dataclass(frozen=True, slots=True)
class Experiment:
    """Everything a run needs, loaded and validated.

    Attributes:
        config: The resolved run configuration.
        robot: Kinematic model.
        scene: Obstacles.
        engine: Geometry engine of robot and scene (``config.engine``).
        trajectory: Reference path.
        q0: Start configuration, shape (m,).
        times: Control-step times ``t_k = k * Ts`` [s], shape (K,).
        warnings: Things the user should know before the run starts (one line each, no
            "warning:" prefix): the run goes ahead; the command line prints them.
    """

    config: RunConfig
    robot: Robot
    scene: Scene
    engine: Engine
    trajectory: Trajectory
    q0: np.ndarray
    times: np.ndarray
    warnings: tuple[str, ...] = ()

    def objective(self) -> Objective:
        """The objective of this experiment: its engine and weights."""
        p = self.config.params
        return Objective(self.engine, ObjectiveParams(p.Lambda, p.beta, p.dmin, p.dmin_constraint))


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


def _start_configuration(config: RunConfig, robot: Robot) -> tuple[np.ndarray, list[str]]:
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


def prepare(config: RunConfig) -> Experiment:
    """Load and validate the robot, scene, trajectory and start pose of a run.

    Args:
        config: The run configuration.

    Raises:
        InputError: Bad files or values (one line naming file and field).
        InfeasibleError: The start pose collides or is closer than ``dmin``.
    """
    check_gains(config.controller, config.gains)
    warnings: list[str] = []  # checks that do not stop the run append one line each
    robot = load_robot(config.urdf, config.ee_link, config.package_paths)
    scene = load_scene(config.scene)
    engine = make_engine(config.engine, robot, scene)
    trajectory = load_trajectory(config.traj)
    label = trajectory.source or config.traj
    check_reach(trajectory, robot.shoulder, robot.reach, label)
    warnings += [f"{robot.urdf_path}: {w}" for w in robot.warnings]
    foreign = foreign_robot_scene(config.urdf, config.scene)
    if foreign is not None:
        warnings.append(f"{config.origins.get('urdf', 'urdf')}: the run uses {foreign}")
    q0, start_warnings = _start_configuration(config, robot)
    warnings += start_warnings
    duration = trajectory.duration if config.duration is None else config.duration
    ws = workspace(robot)
    far = None if ws is None else check_workspace(trajectory, ws, duration, label)
    if far is not None:
        warnings.append(far)
    n_steps = math.floor(duration / config.ts + 1e-9) + 1
    times = np.arange(n_steps) * config.ts
    warnings += _unit_warnings(config, robot, trajectory)
    exp = Experiment(config, robot, scene, engine, trajectory, q0, times, tuple(warnings))
    _check_start(exp)
    return exp


def _check_start(exp: Experiment) -> None:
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
        slip = _dmin_slip(p.dmin, exp.robot.reach)
        if slip is not None:
            raise InfeasibleError(
                f"{label}: {value} {slip} (at the start, {clearance}; allowed: dmin < {d[i]:.4f} m)"
            )
        raise InfeasibleError(
            f"{label}: {value} is more than the start's clearance: {clearance} "
            f"(allowed: dmin < {d[i]:.4f} m; or move the obstacle, or set --q0)"
        )


def _dmin_slip(dmin: float, reach: float) -> str | None:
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


def _unit_warnings(config: RunConfig, robot: Robot, trajectory: Trajectory) -> list[str]:
    """Values that are allowed but probably not meant: unit slips, a run past the path's end."""
    out: list[str] = []
    p = config.params
    slip = _dmin_slip(p.dmin, robot.reach)
    if slip is not None:  # a start closer than dmin fails in _check_start with this hint
        out.append(f"{config.origin('dmin')}: {p.dmin:g} m {slip}")
    lo, hi = TS_DESIGN_RANGE
    if not lo <= config.ts <= hi:
        out.append(
            f"{config.origin('ts')}: Ts = {config.ts:g} s is outside {lo:g} to {hi:g} s, the range "
            "the controllers are designed for (BAORNN's gain c1 ∝ Ts is tuned for Ts = 1 ms); "
            "Ts is in seconds: 1 ms = 0.001"
        )
    if config.duration is not None and config.duration > trajectory.duration:
        end = ", ".join(f"{v:.3f}" for v in trajectory.sample(trajectory.duration))
        out.append(
            f"{config.origin('duration')}: {config.duration:g} s is longer than the path "
            f"({trajectory.name}: {trajectory.duration:g} s); after t = {trajectory.duration:g} s "
            f"the reference holds the path's end point [{end}] for the remaining "
            f"{config.duration - trajectory.duration:g} s"
        )
    return out


@dataclass(frozen=True, slots=True)
class RunResult:
    """How a run ended.

    Attributes:
        status: "complete" or "interrupted".
        steps: Control steps executed.
        wall_s: Wall time of the loop [s].
        stats: Streaming summary statistics.
        q_final: Last configuration, shape (m,).
    """

    status: str
    steps: int
    wall_s: float
    stats: RunStats
    q_final: np.ndarray


def simulate(
    exp: Experiment,
    sink: StepSink,
    controller: Controller | None = None,
    progress: Callable[[int, int], None] | None = None,
    should_stop: Callable[[], bool] = lambda: False,
    progress_every: int = 1000,
) -> RunResult:
    """Run the controller along the trajectory, sending every step to ``sink``.

    Args:
        exp: The prepared experiment.
        sink: Receives every control step (and frames when it asks for them).
        controller: Controller to run; by default the one the config names.
        progress: Called as ``progress(done, total)`` every ``progress_every`` steps.
        should_stop: Polled every :data:`STOP_POLL` steps; True ends the run as "interrupted".
        progress_every: Steps between progress calls.
    """
    objective = exp.objective()
    engine = exp.engine
    if controller is None:
        controller = make_controller(exp, objective)
    x_ref_all = xdot_ref_all = np.zeros((0, 3))
    t_all: list[float] = []
    x_list: list[list[float]] = []
    q = exp.q0.copy()
    stats = RunStats()
    total = len(exp.times)
    status = "complete"
    perf = time.perf_counter_ns
    moved = True  # the state's x_ee and distances are computed for the first step
    state = objective.state(q)
    d_links, link, d_min = np.zeros(0), -1, math.inf
    wall0 = time.perf_counter()
    for k in range(total):
        i = k % REFERENCE_CHUNK
        if i == 0:  # sampled in chunks: memory does not grow with steps
            chunk = exp.times[k : k + REFERENCE_CHUNK]
            x_ref_all = exp.trajectory.sample(chunk)
            xdot_ref_all = exp.trajectory.velocity(chunk)
            t_all, x_list = chunk.tolist(), x_ref_all.tolist()
        if k % STOP_POLL == 0 and should_stop():
            status = "interrupted"
            break
        t, x_ref = t_all[i], x_ref_all[i]
        c0 = perf()
        out = controller.step(q, x_ref, xdot_ref_all[i])
        compute_us = (perf() - c0) * 1e-3
        if out.q is not q:  # a step that did not move keeps its state and distances
            q, moved = out.q, True
            state = out.state if out.state is not None else objective.state(q)
        if moved:
            moved = False
            d_links = engine.link_distances(q)
            link = int(d_links.argmin()) if d_links.size else -1
            d_min = float(d_links[link]) if link >= 0 else math.inf
        err = objective.tracking(state, x_list[i])
        poses = closest = None
        if sink.frame_due(t):
            poses = engine.poses(q)
            if link >= 0 and math.isfinite(d_min):
                closest = engine.closest_points(q, link)[:2]
        sink.write_step(
            step=k,
            t=t,
            q=q,
            x_ref=x_ref,
            x_ee=state.x_ee,
            error=err,
            min_distance=d_min,
            link_distances=d_links,
            objective=out.objective,
            accepted=out.accepted,
            antenna_length=out.antenna_length,
            step_size=out.step_size,
            compute_us=compute_us,
            poses=poses,
            closest=closest,
        )
        stats.add(t, err, d_min, link, out.accepted, compute_us)
        if progress is not None and (k + 1) % progress_every == 0:
            progress(k + 1, total)
    if progress is not None:
        progress(stats.steps, total)
    return RunResult(status, stats.steps, time.perf_counter() - wall0, stats, q.copy())
