"""Streaming joint-speed statistics for the run summary: is the motion executable?

The loop stores each step's ``q`` in a chunk buffer (one row copy a step); every full chunk
is reduced here in one vectorised pass: per joint, the peak speed ``|q_k - q_{k-1}| / Ts``
(``q_{-1}``: the start pose), when it occurred, and the steps on which some joint ran above
its URDF velocity limit. The report recomputes the same numbers, and accelerations and
jerks, from the log (:mod:`baornn_cli.analysis.motion`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["OVER_TOL", "MotionStats"]

OVER_TOL = 1e-9
"""Relative tolerance of "above the limit": a speed above ``(1 + OVER_TOL) v_max``."""


class MotionStats:
    """Peak joint speeds against the URDF's velocity limits, chunk by chunk.

    Args:
        q0: Start pose, shape (m,).
        velocity: The URDF's velocity limits [rad/s or m/s], shape (m,) (inf: none).
        ts: Control period [s].
        chunk: Rows of the buffer the loop fills (:attr:`buffer`).
    """

    def __init__(self, q0: np.ndarray, velocity: np.ndarray, ts: float, chunk: int) -> None:
        m = len(q0)
        self.velocity = np.asarray(velocity, dtype=float)
        self.ts = ts
        self.buffer = np.empty((chunk, m))
        """The loop writes step ``k``'s ``q`` into row ``k % chunk``."""
        self._last = np.array(q0, dtype=float)
        self.steps = 0
        """Steps reduced so far (step ``k`` is at sim time ``k Ts``)."""
        self.peak = np.zeros(m)
        """Peak speed per joint [rad/s or m/s]."""
        self.t_peak = np.full(m, math.nan)
        """Sim time of each joint's peak [s]."""
        self.steps_over = 0
        """Steps on which a joint ran above its velocity limit."""

    def add(self, rows: int) -> None:
        """Reduce the buffer's first ``rows`` rows: the steps after those reduced so far."""
        if rows <= 0:
            return
        Q = self.buffer[:rows]
        speed = np.abs(np.diff(np.vstack([self._last, Q]), axis=0)) / self.ts
        i = np.argmax(speed, axis=0)
        top = speed[i, np.arange(speed.shape[1])]
        better = top > self.peak
        self.peak[better] = top[better]
        self.t_peak[better] = (self.steps + i[better]) * self.ts
        self.steps_over += int((speed > self.velocity * (1 + OVER_TOL)).any(axis=1).sum())
        self._last = Q[-1].copy()
        self.steps += rows

    @property
    def ratio(self) -> np.ndarray:
        """Peak speed over the velocity limit per joint (0 for a joint without a limit)."""
        return np.where(np.isfinite(self.velocity), self.peak / self.velocity, 0.0)

    def verdict(self, joint_names: list[str]) -> str:
        """The summary's "executable on the URDF's limits" line: yes / no, with the worst joint."""
        limited = np.isfinite(self.velocity)
        if not limited.any():
            return "unknown: the URDF gives no velocity limits"
        ratio = self.ratio
        j = int(np.argmax(ratio))
        name = joint_names[j]
        if self.steps_over == 0:
            return f"yes (peak {ratio[j]:.2f}× its velocity limit, {name})"
        return (
            f"no ({name} at {ratio[j]:.1f}× its velocity limit at t = {self.t_peak[j]:.3f} s; "
            f"{self.steps_over * self.ts:.3f} s above a limit)"
        )
