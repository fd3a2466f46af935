"""What ``baornn inspect`` shows: a robot model and scene at one configuration and time, as data."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.errors import ConfigError
from baornn_cli.geometry.engine import Engine
from baornn_cli.geometry.engines import make_engine
from baornn_cli.inputs.resources import describe_scene, describe_urdf, foreign_robot_scene
from baornn_cli.inputs.robots import as_robots
from baornn_cli.inputs.scene import load_scene
from baornn_cli.robot.compose import compose_robots, load_parts
from baornn_cli.robot.loader import load_robot
from baornn_cli.robot.workspace import workspace


def _finite(x: float) -> float | None:
    # JSON has no infinity: an unlimited joint or an empty scene reports null.
    return float(x) if np.isfinite(x) else None


def inspect_model(
    urdf: Path | None,
    scene: Path | None,
    ee_link: str | None = None,
    package_paths: Sequence[Path] = (),
    q: Sequence[float] | None = None,
    geometry: bool = False,
    engine: str = "coal",
    t: float = 0.0,
    self_collision: bool = False,
    robots: Any = None,
    *,
    srdf: Path | None = None,
    group: str | None = None,
    state: str | None = None,
    find_srdf: bool = True,
) -> dict[str, Any]:
    """Describe a robot and scene at configuration ``q`` (a JSON-able dict: docs/own-robot.md).

    Args:
        urdf: Robot URDF (None: the shipped iiwa14).
        scene: Scene YAML (None: the shipped default scene).
        ee_link: End-effector link (None: the default, see :mod:`baornn_cli.robot.end_effector`).
        package_paths: Directories searched for ``package://`` meshes.
        q: Joint positions [rad or m] (None: the default start pose, ``robot.home``).
        geometry: Also return world-frame hull vertices of links and obstacles.
        engine: Geometry engine that computes the distances (``coal`` or ``fcl``).
        t: Time [s] of the obstacle poses (moving obstacles; static ones do not care).
        self_collision: Also list the self-collision pairs and their distances.
        robots: Several robots (a ``robots:`` list, or its YAML file): composed as a run
            composes them (``urdf`` and ``ee_link`` are then per entry); their arm–arm pairs
            are listed with their distances.
        srdf: MoveIt SRDF (None: one found beside the URDF when ``find_srdf``).
        group: SRDF group to control (None: the default group).
        state: SRDF ``group_state`` for the start pose (None: ready, home or default).
        find_srdf: Look for an SRDF beside the URDF.
    """
    if robots is not None:
        entries = as_robots(robots, "--robots", None)
        robot = compose_robots(load_parts(entries))
    else:
        robot = load_robot(
            urdf,
            ee_link,
            package_paths,
            srdf=srdf,
            group=group,
            state=state,
            discover_srdf=find_srdf,
        )
    world_scene = load_scene(scene)
    eng = make_engine(engine, robot, world_scene, self_collision=self_collision)
    eng.set_time(t)
    m = len(robot.joints)
    qv = robot.home.copy() if q is None else np.asarray(q, dtype=float)
    if qv.shape != (m,):
        raise ConfigError(
            f"--q: has {qv.size} values, the robot has {m} joints "
            f"({', '.join(j.name for j in robot.joints)})"
        )
    poses = eng.poses(qv)
    x_ee = eng.ee_position(qv)
    T_links = poses[robot.collision_frames]
    table = eng.distance_table(qv)  # (L, O): per link and per obstacle from one query
    d = table.min(axis=1) if table.shape[1] else np.full(len(robot.collision_links), np.inf)
    d_obst = table.min(axis=0) if table.shape[0] else np.full(table.shape[1], np.inf)
    names = [link.name for link in robot.collision_links]
    obstacle_hulls = eng.obstacle_hulls()  # one per convex part
    hull_names = eng.obstacle_hull_names()
    pairs = [(names[a], names[b]) for a, b in eng.self_pairs]
    d_self = eng.self_distances(qv) if pairs else np.zeros(0)
    arm = [(names[a], names[b]) for a, b in eng.arm_pairs]
    d_arm = eng.arm_distances(qv) if arm else np.zeros(0)
    poses_t = eng.obstacle_poses()
    ws = workspace(robot)
    warnings = [f"{robot.urdf_path}: {w}" for w in robot.warnings]
    foreign = foreign_robot_scene(urdf, scene)
    if foreign is not None:
        warnings.append(f"--urdf {urdf}: the scene is {foreign}")
    info: dict[str, Any] = {
        "robot": robot.name,
        "urdf": str(robot.urdf_path),
        "urdf_description": describe_urdf(urdf),
        "joints": [
            {
                "name": j.name,
                "type": j.type,
                "lower": _finite(j.lower),
                "upper": _finite(j.upper),
                "velocity": _finite(j.velocity),
            }
            for j in robot.joints
        ],
        "links": names,
        "link_counts": {
            link.name: {"vertices": len(link.points), "hull_vertices": len(hull)}
            for link, hull in zip(robot.collision_links, eng.link_hulls, strict=True)
        },
        "ee_link": robot.ee_link,
        "ee_reason": robot.ee_reason,
        "ee_rule": robot.ee_rule,
        "srdf": None if robot.srdf is None else dict(robot.srdf),
        "disabled_pairs": sorted(list(p) for p in robot.disabled_pairs),
        "controlled_joints": [j.name for j in robot.joints],
        "held_joints": [{"name": n, "value": v} for n, v in robot.held],
        "start_pose": robot.home.tolist(),
        "reach": {
            "shoulder": robot.shoulder.tolist(),
            "bound_m": robot.reach,
            "sampled_m": None if ws is None else ws.reach,
            "samples": None if ws is None else ws.samples,
        },
        "engine": eng.name,
        "q": qv.tolist(),
        "ee_position": x_ee.tolist(),
        "link_poses": {n: poses[i].tolist() for i, n in enumerate(robot.frame_names)},
        "link_distances": {n: _finite(v) for n, v in zip(names, d, strict=True)},
        "min_distance": _finite(float(d.min())) if d.size else None,
        "time": float(t),
        "obstacles": [
            {"name": o.name, "kind": o.kind, "pose": T.tolist(), "moving": o.moving}
            for o, T in zip(world_scene.obstacles, poses_t, strict=True)
        ],
        "obstacle_distances": {
            o.name: _finite(v) for o, v in zip(world_scene.obstacles, d_obst, strict=True)
        },
        "self_collision": self_collision,
        "self_pairs": [list(pair) for pair in pairs],
        "self_distances": {f"{a}|{b}": float(v) for (a, b), v in zip(pairs, d_self, strict=True)},
        "arm_pairs": [list(pair) for pair in arm],
        "arm_distances": {f"{a}|{b}": float(v) for (a, b), v in zip(arm, d_arm, strict=True)},
        "scene": {
            "path": None if world_scene.path is None else str(world_scene.path),
            "default": scene is None,
            "description": describe_scene(scene),
        },
        "obstacle_extents": {
            o.name: {
                "min": h.min(axis=0).tolist(),
                "max": h.max(axis=0).tolist(),
                "size": np.ptp(h, axis=0).tolist(),
            }
            for o, h in zip(world_scene.obstacles, _per_obstacle(eng, obstacle_hulls), strict=True)
        },
        "warnings": warnings,
    }
    if geometry:
        info["link_hulls"] = {
            n: (hull @ T[:3, :3].T + T[:3, 3]).tolist()
            for n, hull, T in zip(names, eng.link_hulls, T_links, strict=True)
        }
        info["obstacle_hulls"] = {
            n: h.tolist() for n, h in zip(hull_names, obstacle_hulls, strict=True)
        }
    return info


def _per_obstacle(eng: Engine, hulls: list[np.ndarray]) -> list[np.ndarray]:
    """The part hulls' vertices stacked per obstacle, shape (V, 3) each."""
    out: list[list[np.ndarray]] = [[] for _ in range(eng.n_obstacles)]
    for i, h in zip(eng.part_obstacle.tolist(), hulls, strict=True):
        out[i].append(h)
    return [np.concatenate(parts) for parts in out]
