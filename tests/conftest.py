"""Shared test helpers: files written for a test, the shipped robot and its collision world,
in-memory sinks and short experiments on the shipped defaults.

Every helper that writes a file or builds a robot and a collision world lives here once.
"""

from __future__ import annotations

import atexit
import inspect
import os
import shutil
import subprocess
import sys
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

BAORNN = [sys.executable, "-m", "baornn_cli"]
"""The ``baornn`` command as the tests run it (this checkout's package, this interpreter)."""


def baornn(
    *args: str, cwd: Path | None = None, timeout: float = 300, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess:
    """Run ``baornn ARGS`` in a subprocess; ``env``: variables added to the environment."""
    return subprocess.run([*BAORNN, *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, check=False,
                          env=None if env is None else {**os.environ, **env})  # fmt: skip


def one_line_error(proc: subprocess.CompletedProcess, code: int = 2) -> str:
    """The process failed with ``code`` and printed exactly one line, no traceback."""
    assert proc.returncode == code, (proc.returncode, proc.stdout, proc.stderr)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]


def random_q(robot: Robot, rng: np.random.Generator, n: int, inset: float = 0.0) -> np.ndarray:
    """``n`` uniform configurations within the limits (infinite limits clipped to ±pi),
    kept ``inset`` (a fraction of each joint's range) away from them; shape (n, m)."""
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    pad = inset * (hi - lo)
    return rng.uniform(lo + pad, hi - pad, size=(n, robot.n_joints))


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


#: The fields of a step, in the order the loop passes them to ``write_step``.
STEP_FIELDS = tuple(inspect.signature(StepSink.write_step).parameters)[1:]


class MemorySink:
    """Keeps every step in memory (tests only; the recorder streams to disk)."""

    def __init__(self) -> None:
        self.rows: list[dict] = []

    def frame_due(self, t: float) -> bool:
        return False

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
