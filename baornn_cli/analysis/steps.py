"""Step-series primitives the run metrics share: the run-log protocol and column helpers.

A run log's decoded ``/baornn/step`` columns (``runlog.read_run``) are a polars frame;
these helpers turn them into numpy arrays and define the two step-wise notions the report
uses everywhere: the *settle index* (the first step from which the error stays in the band)
and collision *episodes* (maximal runs of consecutive True steps).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Protocol

import numpy as np
import polars as pl

from baornn_cli.runlog.runparams import run_params

__all__ = [
    "RunLogLike",
    "episodes",
    "list_array",
    "list_width",
    "obstacle_names",
    "settle_index",
    "step_period",
]


class RunLogLike(Protocol):
    """What the metrics need from a run log (``runlog.RunLog`` satisfies it)."""

    @property
    def meta(self) -> Mapping[str, Any]: ...  # noqa: D102
    @property
    def result(self) -> Mapping[str, Any] | None: ...  # noqa: D102
    @property
    def status(self) -> str: ...  # noqa: D102
    @property
    def steps(self) -> pl.DataFrame: ...  # noqa: D102


def step_period(log: RunLogLike) -> float:
    """Return the control period Ts [s]: from the config, else the median step of ``t``."""
    ts = run_params(log.meta)["Ts"]
    if ts is not None and ts > 0:
        return float(ts)
    t = log.steps["t"].to_numpy()
    return float(np.median(np.diff(t))) if t.size > 1 else math.nan


def obstacle_names(meta: Mapping[str, Any]) -> list[str] | None:
    """The obstacle names of a run's metadata, or None for a log that lists none."""
    names = meta.get("obstacle_names", meta.get("obstacles"))
    return [str(n) for n in names] if isinstance(names, list) else None


def list_width(s: pl.Series) -> int:
    """Return the longest list length of a list column (0 if empty)."""
    n = s.list.len().max() if len(s) else 0
    return int(n) if isinstance(n, int) else 0


def list_array(steps: pl.DataFrame, col: str, width: int | None = None) -> np.ndarray:
    """Return list column ``col`` as an (N, width) float array (width: the longest list)."""
    s = steps[col]
    if width is None:
        width = list_width(s)
    if len(s) == 0 or width == 0:
        return np.zeros((len(s), width))
    return s.list.to_array(width).to_numpy().astype(float, copy=False).reshape(len(s), width)


def settle_index(error: np.ndarray, tol: float) -> int | None:
    """Return the first index from which ``error <= tol`` at every step, or None if never.

    Args:
        error: Tracking error per step [m], shape (N,).
        tol: Convergence band [m].

    """
    bad = np.flatnonzero(~(error <= tol))  # NaN counts as outside the band
    if bad.size == 0:
        return 0 if error.size else None
    idx = int(bad[-1]) + 1
    return idx if idx < error.size else None


def episodes(mask: np.ndarray) -> int:
    """Return the number of maximal runs of consecutive True values in ``mask``."""
    m = np.asarray(mask, dtype=np.int8)
    return int(np.count_nonzero(np.diff(m, prepend=0) == 1))
