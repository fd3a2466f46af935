"""Time the collision world on the default scene with the iiwa14 along the paper's paths.

Configurations come from a damped-least-squares IK that follows each path from
home with no avoidance (so some of them are in contact, as with Lambda = 0).

    .venv/bin/python scripts/bench_collision.py
"""

from __future__ import annotations

import time

import numpy as np

from baornn_cli.geometry.collision import CollisionWorld
from baornn_cli.inputs.scene import load_scene
from baornn_cli.inputs.trajectory import load_trajectory
from baornn_cli.robot.loader import load_robot


def path_configurations(robot, name: str, n: int = 40) -> np.ndarray:
    """IK configurations along a built-in path, starting from home."""
    traj = load_trajectory(name)
    q, out = robot.home.copy(), []
    for x_ref in traj.sample(np.linspace(0.0, traj.duration, n)):
        for _ in range(100):
            e = x_ref - robot.fk(q)[1]
            if np.linalg.norm(e) < 1e-5:
                break
            e *= min(1.0, 0.05 / np.linalg.norm(e))
            J = robot.ee_jacobian(q)
            q = np.clip(
                q + J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), e), robot.lower, robot.upper
            )
        out.append(q.copy())
    return np.array(out)


def median_us(fn, arg, repeat: int = 200) -> float:
    """Median wall time of ``fn(arg)`` [µs]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(arg)
        times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e6)


def main() -> None:
    """Print per-configuration medians and the overall median."""
    robot = load_robot()
    world = CollisionWorld([link.points for link in robot.collision_links], load_scene(None))
    rows = []
    for name in ("rectangle", "circle"):
        for q in path_configurations(robot, name)[::8]:
            T = robot.fk(q)[0][robot.collision_frames]
            d, link = world.min_distance(T)
            rows.append(
                (
                    name,
                    d,
                    link,
                    median_us(world.link_distances, T),
                    median_us(world.min_distance, T),
                    median_us(world.lower_bounds, T),
                )
            )
            print(
                f"{name:9s} min_distance {d:+.4f} m (link {link})  link_distances "
                f"{rows[-1][3]:6.1f} µs  min_distance {rows[-1][4]:6.1f} µs  "
                f"lower_bounds {rows[-1][5]:5.1f} µs"
            )
    arr = np.array([r[3:] for r in rows])
    print(
        f"median over configurations: link_distances {np.median(arr[:, 0]):.1f} µs, "
        f"min_distance {np.median(arr[:, 1]):.1f} µs, lower_bounds {np.median(arr[:, 2]):.1f} µs "
        f"({world.n_links} links, hull vertices {[len(h) for h in world.link_hulls]}, "
        f"obstacle hull {[len(h) for h in world.obstacle_hulls]})"
    )


if __name__ == "__main__":
    main()
