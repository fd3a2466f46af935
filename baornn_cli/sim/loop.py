"""The run loop: a trajectory, a controller and a sink, one call per control step.

:func:`prepare` loads and validates everything a run needs before the first step (so bad
input fails with exit code 2 and nothing written); :func:`simulate` runs the loop. The loop
knows a sink (the recorder, or nothing), not a file format. In a scene that moves, the
engine is set to ``t_k`` before step k's evaluations (``engine.set_time``), so the controller
and the logged distances see the obstacles where they are at that step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from baornn_cli.control.base import Controller
from baornn_cli.control.limits import Limits, StepLimiter, applies_limits
from baornn_cli.control.objective import Objective, ObjectiveParams
from baornn_cli.control.oriented import OrientedObjective, make_objective
from baornn_cli.control.registry import check_controller, make_controller
from baornn_cli.control.task_set import TaskObjective
from baornn_cli.control.tasks import Task
from baornn_cli.geometry.engine import Engine, pose_transforms
from baornn_cli.geometry.engines import make_engine
from baornn_cli.inputs.config import RunConfig
from baornn_cli.inputs.reach import check_reach, check_workspace
from baornn_cli.inputs.resources import foreign_robot_scene
from baornn_cli.inputs.scene import Scene, load_scene
from baornn_cli.inputs.trajectory import Trajectory, load_trajectory
from baornn_cli.robot.model import Robot
from baornn_cli.robot.workspace import workspace
from baornn_cli.sim.arms_checks import check_arms_start
from baornn_cli.sim.assembly import assemble, is_multi, load_own_robot
from baornn_cli.sim.checks import check_start, start_configuration, unit_warnings
from baornn_cli.sim.limit_checks import check_limits, limit_step
from baornn_cli.sim.motion_stats import MotionStats
from baornn_cli.sim.orientation_log import OrientationLog
from baornn_cli.sim.runstats import RunStats

#: Control steps whose reference is sampled at once (bounded memory on long runs).
REFERENCE_CHUNK = 4096
#: Steps between polls of ``should_stop`` (a stop request ends the run within ~16 ms of sim).
STOP_POLL = 16


class StepSink(Protocol):
    """Where the loop sends each step (the recorder implements this)."""

    def frame_due(self, t: float) -> bool:
        """Whether a visual frame (frame transforms, closest points) is wanted at time ``t``."""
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
        transforms: np.ndarray | None = None,
        closest: tuple[np.ndarray, np.ndarray] | None = None,
        obstacle_distances: np.ndarray | None = None,
        self_distance: float = math.inf,
        obstacle_transforms: np.ndarray | None = None,
        arm_distance: float | None = None,
        tasks: tuple[Sequence[float], Sequence[float]] | None = None,
    ) -> None:
        """Record one control step (fields as in the ``/baornn/step`` message).

        ``x_ref`` and ``x_ee`` are the first task's; a run of several robots also gives the
        arm–arm minimum ``arm_distance``, one of several tasks every task's reference and
        end effector as ``tasks`` (``3 T`` floats each); None: not written.

        ``transforms``: the robot frames' :meth:`Engine.transforms` (F, 7) on a frame step,
        else None; ``obstacle_transforms``: the moving obstacles' (``Scene.moving`` order),
        shape (M, 7), with ``transforms`` on a frame step of a moving scene, else None.
        """
        ...

    def write_orientation(
        self, ref_quat: Sequence[float], ee_quat: Sequence[float], orientation_error: float
    ) -> None:
        """Give the next :meth:`write_step` its orientation fields (runs with an orientation).

        Quaternions ``[x, y, z, w]`` of the reference and end-effector frames, the angle
        between them [rad].
        """
        ...


class NullSink:
    """A sink that records nothing (benchmarks, quick checks)."""

    def frame_due(self, t: float) -> bool:  # noqa: D102
        return False

    def write_orientation(self, *args: object) -> None:  # noqa: D102
        pass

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
        task_set: The tasks of a run of several end effectors (``trajectory`` then samples
            them all, :class:`~baornn_cli.control.task_set.TaskPaths`); empty for one.
    """

    config: RunConfig
    robot: Robot
    scene: Scene
    engine: Engine
    trajectory: Trajectory
    q0: np.ndarray
    times: np.ndarray
    warnings: tuple[str, ...] = ()
    task_set: tuple[Task, ...] = ()

    @property
    def tasks(self) -> tuple[Task, ...]:
        """What the objective tracks: :attr:`task_set`, else one task (the end effector's)."""
        if self.task_set:
            return self.task_set
        c = self.config
        offset = c.ee_offset if c.ee_offset is not None else (0.0,) * 6
        return (Task(self.trajectory, self.robot.ee_link, c.orientation_weight, offset),)

    def objective(self) -> Objective:
        """The objective of this experiment: its engine, weights and tasks (summed)."""
        p, c = self.config.params, self.config
        params = ObjectiveParams(
            p.Lambda, p.beta, p.dmin, p.dmin_constraint, c.self_collision, c.dself_min
        )
        if self.task_set:  # several end effectors: the tracking terms summed
            return TaskObjective(self.engine, params, self.task_set)
        return make_objective(self.engine, params, self.tasks)

    def limits(self) -> Limits:
        """The feasible set of this experiment's executed steps (robot limits, run options)."""
        r = self.robot
        return Limits.of_run(r.lower, r.upper, r.velocity, self.config)


def prepare(config: RunConfig) -> Experiment:
    """Load and validate the robot, scene, trajectory and start pose of a run.

    Args:
        config: The run configuration.

    Raises:
        ConfigError: An unknown controller or a gain it does not accept, naming the file
            key, flag or ``baornn_cli.run()`` keyword that set it.
        InputError: Bad files or values (one line naming file and field).
        InfeasibleError: The start pose collides or is closer than ``dmin`` (obstacles at
            t = 0), or with self-collision a self pair is closer than ``dself_min``.
    """
    entry = check_controller(config)  # names the key or flag that set a bad controller or gain
    warnings: list[str] = []  # checks that do not stop the run append one line each
    asm = assemble(config) if is_multi(config) else None
    if asm is not None:  # several robots or tasks: composed, each task's path checked
        robot, config = asm.robot, asm.config
    else:
        robot = load_own_robot(config, config.ee_link)
    warnings += check_limits(config, robot, entry.applies_limits)
    scene = load_scene(config.scene)
    engine = make_engine(config.engine, robot, scene, self_collision=config.self_collision)
    if asm is not None:
        trajectory: Trajectory = asm.paths if len(asm.tasks) > 1 else asm.tasks[0].trajectory  # type: ignore[assignment]
    else:
        trajectory = load_trajectory(config.traj)
        check_reach(trajectory, robot.shoulder, robot.reach, trajectory.source or config.traj)
    label = trajectory.source or config.traj
    warnings += [f"{robot.urdf_path}: {w}" for w in robot.warnings]
    foreign = foreign_robot_scene(config.urdf, config.scene)
    if foreign is not None:
        warnings.append(f"{config.origins.get('urdf', 'urdf')}: the run uses {foreign}")
    q0, start_warnings = start_configuration(config, robot)
    warnings += start_warnings
    duration = trajectory.duration if config.duration is None else config.duration
    ws = workspace(robot) if asm is None else None
    far = None if ws is None else check_workspace(trajectory, ws, duration, label)
    if far is not None:
        warnings.append(far)
    n_steps = math.floor(duration / config.ts + 1e-9) + 1
    times = np.arange(n_steps) * config.ts
    warnings += unit_warnings(config, robot, trajectory)
    task_set = asm.tasks if asm is not None and len(asm.tasks) > 1 else ()
    exp = Experiment(config, robot, scene, engine, trajectory, q0, times, tuple(warnings), task_set)
    check_start(exp)
    check_arms_start(exp)
    return exp


@dataclass(frozen=True, slots=True)
class RunResult:
    """How a run ended.

    Attributes:
        status: "complete" or "interrupted".
        steps: Control steps executed.
        wall_s: Wall time of the loop [s].
        stats: Streaming summary statistics.
        q_final: Last configuration, shape (m,).
        motion: Peak joint speeds against the URDF's velocity limits.
    """

    status: str
    steps: int
    wall_s: float
    stats: RunStats
    q_final: np.ndarray
    motion: MotionStats | None = None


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
    limits = exp.limits()  # a controller that does not apply them has its steps clipped here
    limiter = None if applies_limits(controller) or not limits.active else StepLimiter(limits)
    x_ref_all = xdot_ref_all = np.zeros((0, 3))
    t_all: list[float] = []
    x_list: list[list[float]] = []
    q = exp.q0.copy()
    stats = RunStats()
    motion = MotionStats(exp.q0, exp.robot.velocity, exp.config.ts, REFERENCE_CHUNK)
    q_rows = motion.buffer  # step k's q in row k % REFERENCE_CHUNK, reduced chunk by chunk
    total = len(exp.times)
    status = "complete"
    perf = time.perf_counter_ns
    moving = engine.moving  # obstacles at t_k: every step's distances are new
    shown = [j for j, o in enumerate(exp.scene.obstacles) if o.moving]  # their /tf frames
    self_on = exp.config.self_collision
    tasks, arms = bool(exp.task_set), bool(engine.arm_pairs)
    multi = tasks or arms  # writes the arm-arm and per-task step fields
    extra: dict[str, Any] = {}
    d_arm: float | None = None
    moved_arm: np.ndarray | None = None
    if moving:
        engine.set_time(float(exp.times[0]) if total else 0.0)
    orient = (
        OrientationLog(objective, exp.tasks[0])
        if isinstance(objective, OrientedObjective)
        else None
    )
    moved = True  # the state's x_ee and distances are computed for the first step
    state = objective.state(q)
    n_links, n_obst = engine.n_links, len(exp.scene.obstacles)
    d_links, d_obst = np.full(n_links, math.inf), np.zeros(0)
    link, d_min, d_self = -1, math.inf, math.inf
    wall0 = time.perf_counter()
    for k in range(total):
        i = k % REFERENCE_CHUNK
        if i == 0:  # sampled in chunks: memory does not grow with steps
            motion.add(k - motion.steps)
            chunk = exp.times[k : k + REFERENCE_CHUNK]
            x_ref_all = exp.trajectory.sample(chunk)
            xdot_ref_all = exp.trajectory.velocity(chunk)
            t_all, x_list = chunk.tolist(), x_ref_all.tolist()
            if orient is not None:
                orient.chunk(chunk)
        if k % STOP_POLL == 0 and should_stop():
            status = "interrupted"
            break
        t, x_ref = t_all[i], x_ref_all[i]
        if moving:  # q_k's distances at t_k, now: the controller's first query (at q_k) reuses it
            engine.set_time(t)
            d_links, d_obst, link, d_min = _distances(engine, q, n_links, n_obst)
        if orient is not None:  # the objective's orientation reference of this step
            orient.step(i)
        c0 = perf()
        out = controller.step(q, x_ref, xdot_ref_all[i])
        compute_us = (perf() - c0) * 1e-3
        if limiter is not None:
            out = limit_step(limiter, q, out)
        if out.q is not q:  # a step that did not move keeps its state and distances
            q, moved = out.q, True
            state = out.state if out.state is not None else objective.state(q)
        if moved:  # the accepted state's distances, once (the candidate's query: reused)
            moved = False
            d_links, d_obst, link, d_min = _distances(engine, q, n_links, n_obst)
            d_self = state.self_distance if self_on else math.inf
        err = objective.position_error(state, x_list[i])
        if orient is not None:
            theta = orient.record(i, state)
            sink.write_orientation(*theta)
            stats.add_orientation(theta[2])
        q_rows[i] = q
        if multi:  # several robots or tasks: the first task's fields, then everyone's
            if d_arm is None or moved_arm is not q:
                d_arm, moved_arm = engine.arm_distance(q), q
            if arms:
                stats.add_arm(t, d_arm)
            x_ee = state.x_ee
            extra = {
                "arm_distance": d_arm if arms else None,
                "tasks": (x_list[i], x_ee) if tasks else None,
            }
            x_ref, x_ee = x_ref_all[i, :3], x_ee[:3]
        else:
            x_ee = state.x_ee
        transforms = closest = obstacle_transforms = None
        if sink.frame_due(t):
            transforms = engine.transforms(q)
            if link >= 0 and math.isfinite(d_min):
                closest = engine.closest_points(q, link)[:2]
            if shown:
                obstacle_transforms = pose_transforms(engine.obstacle_poses()[shown])
        sink.write_step(  # positional: 18 keyword arguments cost ~0.7 µs a call more
            k, t, q, x_ref, x_ee, err, d_min, d_links, out.objective, out.accepted,
            out.antenna_length, out.step_size, compute_us, transforms, closest, d_obst, d_self,
            obstacle_transforms, **extra,
        )  # fmt: skip
        stats.add(t, err, d_min, link, out.accepted, compute_us, d_self)
        if progress is not None and (k + 1) % progress_every == 0:
            progress(k + 1, total)
    if progress is not None:
        progress(stats.steps, total)
    wall = time.perf_counter() - wall0
    motion.add(stats.steps - motion.steps)
    return RunResult(status, stats.steps, wall, stats, q.copy(), motion)


def _distances(
    engine: Engine, q: np.ndarray, n_links: int, n_obst: int
) -> tuple[np.ndarray, np.ndarray, int, float]:
    """``(d_links, d_obst, link, d_min)`` of ``q``: one engine query (or its reuse).

    Per-link (L,) and per-obstacle (O,) distances, each a minimum over the other axis and the
    obstacles' convex parts (+inf per link in an empty scene), the closest link (-1 without
    links) and its distance.
    """
    if not n_obst or not n_links:
        link = 0 if n_links else -1  # the first of equal (infinite) distances, as argmin
        return np.full(n_links, math.inf), np.full(n_obst, math.inf), link, math.inf
    if n_obst == 1:  # the common case: one query's link distances, no table
        d_links = engine.link_distances(q)
        ds = d_links.tolist()
        d_min = min(ds)
        link = ds.index(d_min)  # the first of equal distances, as argmin
        return d_links, d_links[link : link + 1], link, d_min
    table = engine.distance_table(q)
    d_links = table.min(axis=1)
    link = int(d_links.argmin())
    return d_links, table.min(axis=0), link, float(d_links[link])
