"""Shared fixtures: in-memory sinks and short experiments on the shipped defaults."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

import numpy as np
import pytest

from baornn_cli.inputs.config import load_run_config
from baornn_cli.sim.loop import Experiment, prepare

# The tests load many robots from temporary directories: keep their load-cache entries out of
# the user's cache (subprocesses inherit the variable). Tests of the cache set their own.
if "BAORNN_CACHE_DIR" not in os.environ:
    os.environ["BAORNN_CACHE_DIR"] = tempfile.mkdtemp(prefix="baornn-test-cache-")
    atexit.register(shutil.rmtree, os.environ["BAORNN_CACHE_DIR"], ignore_errors=True)


class MemorySink:
    """Keeps every step in memory (tests only; the recorder streams to disk)."""

    def __init__(self) -> None:
        self.rows: list[dict] = []

    def frame_due(self, t: float) -> bool:
        return False

    def write_step(self, **fields: object) -> None:
        row = dict(fields)
        for k in ("q", "x_ref", "x_ee", "link_distances"):
            row[k] = np.array(row[k], copy=True)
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
