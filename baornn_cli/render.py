"""Rich renderables of what the CLI shows (built here, printed by :mod:`baornn_cli.cli`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.table import Table

if TYPE_CHECKING:
    from baornn_cli.simulate import Experiment, RunResult


def _fmt_mm(v: float) -> str:
    return "—" if not math.isfinite(v) else f"{v * 1e3:.3f} mm"


def summary_table(exp: Experiment, result: RunResult, path: Path) -> Table:
    """The end-of-run summary of ``baornn run``."""
    s = result.stats
    p = exp.config.params
    table = Table(
        title=f"{exp.trajectory.name} · {exp.config.controller} · Lambda {p.Lambda:g}"
        f" · d_min {p.dmin:g} m · seed {exp.config.seed}",
        show_header=False,
    )
    table.add_column(style="bold")
    table.add_column()
    link = exp.robot.collision_links[s.min_distance_link].name if s.min_distance_link >= 0 else "—"
    rows = [
        (
            "status",
            f"{result.status}: {result.steps} steps, {result.wall_s:.2f} s, "
            f"{result.steps / max(result.wall_s, 1e-9):,.0f} steps/s",
        ),
        (
            "converged (3 mm)",
            f"at t = {s.settle_time:.3f} s"
            if s.converged
            else f"not yet (final error {_fmt_mm(s.last_error)})",
        ),
        ("RMS error after convergence", _fmt_mm(s.steady_rms)),
        ("error, 2nd half: RMS / max", f"{_fmt_mm(s.late_rms)} / {_fmt_mm(s.late_max)}"),
        (
            "minimum distance",
            f"{_fmt_mm(s.min_distance)} at t = {s.min_distance_time:.3f} s ({link})"
            if math.isfinite(s.min_distance)
            else "no obstacles",
        ),
        ("collisions", f"{s.collision_steps} steps in {s.collision_episodes} episodes"),
        ("accepted steps", f"{100 * s.acceptance:.1f} %"),
        (
            "step time median / p99",
            f"{s.compute_quantile(0.5):.1f} / {s.compute_quantile(0.99):.1f} µs",
        ),
        ("log", str(path)),
    ]
    for k, v in rows:
        table.add_row(k, v)
    return table


def inspection_tables(info: dict[str, Any]) -> list[Table | str]:
    """What ``baornn inspect`` shows: joints, collision links, end effector, obstacles."""
    out: list[Table | str] = []
    joints = Table(title=f"joints ({len(info['joints'])})")
    for col in ("name", "type", "lower", "upper", "velocity", "q"):
        joints.add_column(col, justify="right" if col != "name" else "left")
    for j, qj in zip(info["joints"], info["q"], strict=True):
        joints.add_row(
            j["name"], j["type"], _num(j["lower"]), _num(j["upper"]), _num(j["velocity"]), _num(qj)
        )
    out.append(joints)
    links = Table(title=f"collision links ({len(info['links'])})")
    for col in ("link", "vertices", "hull vertices", "distance [m]"):
        links.add_column(col, justify="right" if col != "link" else "left")
    for name in info["links"]:
        counts = info["link_counts"][name]
        links.add_row(
            name,
            str(counts["vertices"]),
            str(counts["hull_vertices"]),
            _num(info["link_distances"][name]),
        )
    out.append(links)
    x = info["ee_position"]
    xyz = ", ".join(_num(v) for v in x)
    out.append(f"end effector [bold]{info['ee_link']}[/] at ({xyz}) m")
    obstacles = ", ".join(o["name"] for o in info["obstacles"]) or "none"
    out.append(f"obstacles: {obstacles}; minimum distance {_num(info['min_distance'])} m")
    return out


def _num(v: float | None) -> str:
    if v is None:
        return "—"
    return f"{0.0 if abs(v) < 5e-5 else v:.4f}"  # no "-0.0000" for rounding noise
