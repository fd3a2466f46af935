"""Building a geometry engine by name: the one place that knows every :class:`Engine` subclass.

Kept apart from :mod:`baornn_cli.geometry.engine` (the interface, which the engines import)
so that no module imports its own importers. Each engine's module is imported on first use,
so only the chosen engine's libraries (pinocchio and coal, or python-fcl) are loaded.
"""

from __future__ import annotations

from baornn_cli.errors import ConfigError
from baornn_cli.geometry.engine import ENGINES, Engine
from baornn_cli.inputs.scene import Scene
from baornn_cli.robot.model import Robot

__all__ = ["ENGINES", "make_engine"]


def make_engine(name: str, robot: Robot, scene: Scene, self_collision: bool = False) -> Engine:
    """Build engine ``name`` (one of :data:`ENGINES`) for a robot and scene.

    Args:
        name: ``"coal"`` or ``"fcl"``.
        robot: The robot.
        scene: The obstacles (at t = 0 until :meth:`Engine.set_time`).
        self_collision: Also evaluate the self pairs (:attr:`Engine.self_pairs`).

    Raises:
        ConfigError: Unknown engine name.
    """
    if name in ENGINES and (robot.arm_of or robot.ee_frames):  # several arms or end effectors
        from baornn_cli.geometry.arms_engine import ArmsCoalEngine, ArmsFclEngine

        arms = ArmsCoalEngine if name == "coal" else ArmsFclEngine
        return arms(robot, scene, self_collision)
    if name == "coal":
        from baornn_cli.geometry.coal_engine import CoalEngine

        return CoalEngine(robot, scene, self_collision)
    if name == "fcl":
        from baornn_cli.geometry.fcl_engine import FclEngine

        return FclEngine(robot, scene, self_collision)
    raise ConfigError(f"engine: unknown {name!r} (allowed: {', '.join(ENGINES)})")
