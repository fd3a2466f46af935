"""One recorded run: a prepared experiment, simulated, streamed into an MCAP log.

This is the library function behind ``baornn run`` and each sweep point; it knows the
recorder and the loop, not the terminal.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from baornn_cli import __version__
from baornn_cli.control.registry import short_name
from baornn_cli.errors import OutputExistsError
from baornn_cli.inputs.resources import is_default_scene, is_default_urdf
from baornn_cli.runlog.writer import Recorder, StaticScene
from baornn_cli.sim.arms_checks import arms_metadata
from baornn_cli.sim.checks import pair_names
from baornn_cli.sim.loop import Experiment, RunResult, simulate

REFERENCE_POINTS = 1000  # samples of the reference path drawn in the 3-D scene


def default_output(exp: Experiment, root: Path = Path("runs")) -> Path:
    """Default log path ``runs/<traj>[-<robot>][-<scene>][-<controller>]-lambda<L>-seed<S>.mcap``.

    ``<robot>`` and ``<scene>`` are the stems of ``--urdf`` and ``--scene`` files other than
    the shipped ones, the controller is named if it is not BAORNN (a plugin class by its class,
    ``GreedyBaornn`` for ``examples/greedy_baornn.py:GreedyBaornn``); so runs on the defaults
    keep their names (``runs/circle-lambda0.005-seed0.mcap``) and a second robot or scene
    does not collide with them.

    Args:
        exp: The prepared experiment.
        root: Directory of the runs.
    """
    cfg = exp.config
    parts = [exp.trajectory.name]
    for given, shipped in ((cfg.urdf, is_default_urdf), (cfg.scene, is_default_scene)):
        if given is not None and not shipped(given):
            parts.append(given.stem)
    if cfg.controller != "baornn":
        parts.append(short_name(cfg.controller))
    parts += [f"lambda{cfg.params.Lambda:g}", f"seed{cfg.seed}"]
    return root / (_UNSAFE.sub("_", "-".join(parts)) + ".mcap")


_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]+")


def run_metadata(exp: Experiment, command_line: Sequence[str]) -> dict[str, object]:
    """The ``baornn.run`` metadata: everything needed to understand and redo the run."""
    r = exp.robot
    return {
        "config": exp.config.to_dict(),
        "seed": exp.config.seed,
        "ts": exp.config.ts,
        "joint_names": [j.name for j in r.joints],
        "joint_types": [j.type for j in r.joints],
        "joint_lower": r.lower.tolist(),
        "joint_upper": r.upper.tolist(),
        "joint_velocity": [v if math.isfinite(v) else None for v in r.velocity.tolist()],
        "velocity_limit": [v if math.isfinite(v) else None for v in exp.limits().velocity.tolist()],
        "link_names": [link.name for link in r.collision_links],
        "frame_names": list(r.frame_names),
        "ee_link": r.ee_link,
        "robot": r.name,
        "trajectory": exp.trajectory.name,
        "obstacles": [o.name for o in exp.scene.obstacles],
        "obstacle_names": [o.name for o in exp.scene.obstacles],  # obstacle_distances order
        "moving_obstacles": [o.name for o in exp.scene.obstacles if o.moving],
        "self_collision": exp.config.self_collision,
        "self_pairs": [list(pair) for pair in pair_names(exp)],
        "q0": exp.q0.tolist(),
        "steps_planned": len(exp.times),
        "version": __version__,
        "command_line": list(command_line),
        **arms_metadata(exp),
    }


def static_scene(exp: Experiment) -> StaticScene:
    """What the 3-D view shows besides the moving links: meshes, obstacles, reference path.

    A moving obstacle's mesh is given in its own frame (its ``/tf`` frame carries it).
    """
    r = exp.robot
    t = np.linspace(0.0, exp.trajectory.duration, REFERENCE_POINTS)
    obstacles = []
    for o in exp.scene.obstacles:
        R, p = o.pose[:3, :3], o.pose[:3, 3]
        obstacles.append((o.name, (o.vertices - p) @ R if o.moving else o.vertices, o.faces))
    paths = exp.trajectory.sample(t).reshape(len(t), -1, 3).transpose(1, 0, 2)  # task by task
    return StaticScene(
        frame_names=tuple(r.frame_names),
        link_meshes=[(link.name, link.vertices, link.faces) for link in r.collision_links],
        obstacles=obstacles,
        reference_path=paths[0],
        moving_obstacles=tuple(o.name for o in exp.scene.obstacles if o.moving),
        other_paths=tuple(paths[1:]),
    )


def attachments(exp: Experiment) -> list[Path]:
    """Input files stored in the log: URDF, trajectory and scene."""
    files = [exp.robot.urdf_path, exp.trajectory.source, exp.scene.path]
    return [Path(f) for f in files if f is not None and Path(f).is_file()]


def open_recorder(
    exp: Experiment, out: Path, command_line: Sequence[str], overwrite: bool = False
) -> Recorder:
    """The recorder of a run of ``exp`` into ``out``: its metadata, scene and attachments.

    Args:
        exp: The prepared experiment.
        out: Output log path (its directory must exist).
        command_line: Recorded in the metadata.
        overwrite: Replace an existing file.
    """
    return Recorder(
        out,
        run_metadata(exp, command_line),
        static_scene(exp),
        attachments(exp),
        qdot_from=exp.q0 if exp.config.velocity_limits and exp.limits().active else None,
        overwrite=overwrite,
    )


def record_run(
    exp: Experiment,
    out: Path,
    *,
    force: bool = False,
    command_line: Sequence[str] | None = None,
    progress: Callable[[int, int], None] | None = None,
    should_stop: Callable[[], bool] = lambda: False,
) -> RunResult:
    """Simulate ``exp`` and stream every step into the MCAP log ``out``.

    Args:
        exp: The prepared experiment.
        out: Output log path; its directory is created.
        force: Overwrite an existing file.
        command_line: Recorded in the metadata (default: ``sys.argv``).
        progress: Progress callback ``(done, total)``.
        should_stop: Polled every few steps; True ends the run as "interrupted".

    Raises:
        OutputExistsError: ``out`` exists and ``force`` is False.
    """
    if out.exists() and not force:
        raise OutputExistsError(f"{out}: exists already (allowed: a new path, or --force)")
    out.parent.mkdir(parents=True, exist_ok=True)
    recorder = open_recorder(exp, out, sys.argv if command_line is None else command_line, force)
    try:
        result = simulate(exp, recorder, progress=progress, should_stop=should_stop)
    except BaseException as exc:
        recorder.close("failed", {"error": f"{type(exc).__name__}: {exc}"})
        raise
    s = result.stats
    oriented = {} if math.isnan(s.orientation_max) else {
        "orientation_max_deg": math.degrees(s.orientation_max),
        "last_orientation_error_deg": math.degrees(s.last_orientation_error),
    }  # fmt: skip
    recorder.close(
        result.status,
        {
            "steps": result.steps,
            "wall_s": result.wall_s,
            "steps_per_s": result.steps / result.wall_s if result.wall_s > 0 else math.nan,
            "converged": s.converged,
            "settle_time": s.settle_time,
            "steady_rms": s.steady_rms,
            "steady_max": s.steady_max,
            "min_distance": s.min_distance,
            "self_min_distance": s.self_min_distance,
            "collision_steps": s.collision_steps,
            "acceptance": s.acceptance,
            **oriented,
        },
    )
    return result
