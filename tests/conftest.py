"""Shared test helpers: files written for a test, the shipped robot and its collision world,
in-memory sinks and short experiments on the shipped defaults.

Every helper that writes a file or builds a robot and a collision world lives here once.
"""

from __future__ import annotations

import atexit
import inspect
import os
import shutil
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from baornn_cli.geometry.collision import CollisionWorld
from baornn_cli.inputs.config import load_run_config
from baornn_cli.inputs.scene import load_scene
from baornn_cli.robot.loader import load_robot
from baornn_cli.robot.model import Robot
from baornn_cli.sim.loop import Experiment, StepSink, prepare

# The tests load many robots from temporary directories: keep their load-cache entries out of
# the user's cache (subprocesses inherit the variable). Tests of the cache set their own.
if "BAORNN_CACHE_DIR" not in os.environ:
    os.environ["BAORNN_CACHE_DIR"] = tempfile.mkdtemp(prefix="baornn-test-cache-")
    atexit.register(shutil.rmtree, os.environ["BAORNN_CACHE_DIR"], ignore_errors=True)


@dataclass
class StubState:
    """The state an analytic test objective returns (the fields the controller reads)."""

    q: np.ndarray
    x_ee: np.ndarray
    penalty: float
    feasible: bool


#: The paper's circle as a trajectory file (append an ``orientation:`` line for a 6-D task).
CIRCLE_YAML = """type: circle
center: [0.0, 0.6, 0.5]
axis_a: [1, 0, 0]
axis_b: [0, 0, 1]
radius: 0.2
duration: 50.0
"""
#: The orientation line of the tool held down (z axis along world -z).
TOOL_DOWN_YAML = "orientation: {rpy: [3.141592653589793, 0, 0]}\n"


#: The fields of a step, in the order the loop passes them to ``write_step``.
STEP_FIELDS = tuple(inspect.signature(StepSink.write_step).parameters)[1:]


class MemorySink:
    """Keeps every step in memory (tests only; the recorder streams to disk)."""

    def __init__(self) -> None:
        self.rows: list[dict] = []

    def frame_due(self, t: float) -> bool:
        return False

    def write_orientation(self, ref_quat: object, ee_quat: object, theta: float) -> None:
        self.orientation = (ref_quat, ee_quat, theta)

    def write_step(self, *args: object, **fields: object) -> None:
        # The loop passes the fields positionally, in the order of StepSink.write_step.
        fields = {**dict(zip(STEP_FIELDS, args, strict=False)), **fields}
        # Vectors are copied: a writer may pass buffers it reuses for the next step.
        row = {
            k: np.array(v, copy=True) if isinstance(v, np.ndarray | list | tuple) else v
            for k, v in fields.items()
        }
        self.rows.append(row)

    def column(self, name: str) -> np.ndarray:
        return np.array([r[name] for r in self.rows])


@pytest.fixture
def memory_sink() -> MemorySink:
    return MemorySink()


def short_experiment(**overrides: object) -> Experiment:
    """A prepared experiment on the defaults with run-file key overrides."""
    values = {"traj": "circle", "duration": 0.2}
    values.update(overrides)
    return prepare(load_run_config(None, values))


def write_file(directory: Path, name: str, text: str) -> Path:
    """Write ``text`` to ``directory / name`` (parent directories created); return the path."""
    path = Path(directory) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@cache
def default_world() -> tuple[Robot, CollisionWorld]:
    """The shipped iiwa14 and a python-fcl collision world of its links against the shipped
    scene: an independent reference for what the engine and the log say."""
    robot = load_robot()
    return robot, CollisionWorld([link.points for link in robot.collision_links], load_scene())
