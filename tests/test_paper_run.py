"""End to end on the defaults: the shipped iiwa, the shipped rock and the paper's rectangle."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import baornn_cli


def test_rectangle_with_the_rock_tracks_and_avoids_at_once(tmp_path: Path) -> None:
    """The paper's Fig. 4 run (rectangle, Lambda = 0.002, d_min = 20 mm), its first 21.5 s:
    recomputed from the logged steps alone, the error enters the 3 mm band within 6 s and
    stays in it, and while it is in the band the arm passes the rock (at t ≈ 21 s) closer
    than 2.5 d_min but never within d_min: tracking and avoidance at the same time."""
    out = tmp_path / "rect.mcap"
    result = baornn_cli.run(traj="rectangle", lambda_=0.002, dmin=0.02, duration=21.5, out=out)
    assert result.status == "complete"
    steps = baornn_cli.read_steps(out)
    t = steps["t"].to_numpy()
    x_ref, x_ee = (np.array(steps[c].to_list()) for c in ("x_ref", "x_ee"))
    error = np.linalg.norm(x_ref - x_ee, axis=1)  # from the positions, not the error field
    outside = np.flatnonzero(error > 0.003)
    k = int(outside[-1]) + 1  # first step of the settled part
    assert t[k] < 6.0 and k < t.size
    d = steps["min_distance"].to_numpy()
    assert d.min() > 0.02  # never within d_min
    near = np.flatnonzero(d[k:] < 2.5 * 0.02) + k  # the pass by the rock, while settled
    assert near.size and t[near[0]] > 15.0 and error[near].max() <= 0.003
    assert np.sqrt(np.mean(error[k:] ** 2)) < 0.001  # settled RMS below 1 mm
