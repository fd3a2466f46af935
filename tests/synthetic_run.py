"""Write synthetic run logs with the real Recorder: known error and distance profiles."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.geometry.engine import pose_transforms
from baornn_cli.robot.loader import load_robot
from baornn_cli.runlog.writer import Recorder, StaticScene

BOX_CENTER = np.array([0.0, 0.35, 0.55])
BOX_HALF = np.array([0.15, 0.03, 0.2])


def box_mesh(center: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An axis-aligned box: 8 vertices (world), 12 triangles."""
    s = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    faces = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ]
    )
    return center + s * half, faces


def write_run(
    path: Path,
    n: int = 3000,
    ts: float = 1e-3,
    lam: float = 0.005,
    seed: int = 0,
    frames: bool = True,
    flush_interval_s: float = 1.0,
) -> dict[str, Any]:
    """Write a run of ``n`` steps; return the arrays the messages were built from.

    The arm follows smooth joint sinusoids (FK of the shipped iiwa14); the reference is
    the end effector plus an error 0.04·exp(−2t) along x and a 0.4 mm ripple along z.
    The minimum distance dips below zero in two episodes (steps 500–519, 900–909).
    ``flush_interval_s=0`` closes a chunk every 64 steps (a file to tear in tests).
    """
    robot = load_robot()
    t = np.arange(n) * ts
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, 7)
    q = np.array([0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]) + 0.4 * np.sin(
        2 * np.pi * 0.3 * t[:, None] + phase
    ) * (1 - np.exp(-t[:, None]))
    poses, x_ee = robot.fk_batch(q)
    comp = np.c_[0.04 * np.exp(-2 * t), 0 * t, 4e-4 * np.sin(2 * np.pi * 2 * t)]
    x_ref = x_ee + comp
    error = np.linalg.norm(comp, axis=1)
    nl = len(robot.collision_links)
    ld = 0.08 + 0.05 * np.cos(2 * np.pi * 0.2 * t[:, None] + np.arange(nl))
    ld[500:520, 3] = -0.002
    ld[900:910, 3] = -0.001
    vb, fb = box_mesh(BOX_CENTER, BOX_HALF)
    static = StaticScene(
        frame_names=tuple(robot.frame_names),
        link_meshes=[(lk.name, lk.vertices, lk.faces) for lk in robot.collision_links],
        obstacles=[("box", vb, fb)],
        reference_path=x_ref[::50],
    )
    meta = {
        "config": {
            "traj": "synthetic.yaml",
            "controller": "baornn",
            "lambda": lam,
            "dmin": 0.02,
            "c1": 0.002,
            "c2": 2.0,
            "ts": ts,
            "seed": seed,
        },
        "seed": seed,
        "ts": ts,
        "trajectory": "synthetic",
        "joint_names": [j.name for j in robot.joints],
        "joint_types": [j.type for j in robot.joints],
        "joint_lower": robot.lower.tolist(),
        "joint_upper": robot.upper.tolist(),
        "joint_velocity": robot.velocity.tolist(),
        "link_names": [lk.name for lk in robot.collision_links],
        "frame_names": list(robot.frame_names),
        "ee_link": robot.ee_link,
    }
    accepted = rng.random(n) < 0.5
    compute = rng.gamma(3.0, 10.0, n)
    with Recorder(
        path, meta, static, (), frame_rate_hz=50.0, flush_interval_s=flush_interval_s
    ) as rec:
        for k in range(n):
            due = frames and rec.frame_due(float(t[k]))
            rec.write_step(
                step=k,
                t=float(t[k]),
                q=q[k],
                x_ref=x_ref[k],
                x_ee=x_ee[k],
                error=float(error[k]),
                min_distance=float(ld[k].min()),
                link_distances=ld[k],
                objective=float(error[k]),
                accepted=bool(accepted[k]),
                antenna_length=0.0,
                step_size=0.0,
                compute_us=float(compute[k]),
                transforms=pose_transforms(poses[k]) if due else None,
                closest=(x_ee[k], BOX_CENTER) if due else None,
            )
    return {
        "t": t,
        "q": q,
        "x_ee": x_ee,
        "x_ref": x_ref,
        "error": error,
        "ld": ld,
        "poses": poses,
        "box": vb,
        "robot": robot,
    }
