"""Rich renderables of what the CLI shows (built here, printed by :mod:`baornn_cli.cli.app`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.markup import escape
from rich.table import Table

if TYPE_CHECKING:
    from baornn_cli.sim.loop import Experiment, RunResult
    from baornn_cli.sim.runstats import RunStats


def _fmt_mm(v: float) -> str:
    return "—" if not math.isfinite(v) else f"{v * 1e3:.3f} mm"


def _vector(values: Any, types: list[str]) -> str:
    """Joint values with their unit: rad, or m for prismatic joints."""
    text = "[" + ", ".join(f"{0.0 if abs(v) < 5e-7 else v:.4g}" for v in values) + "]"
    if "prismatic" not in types:
        return text + " rad"
    if all(t == "prismatic" for t in types):
        return text + " m"
    return text + " (rad; m for prismatic joints)"


def _start_row(exp: Experiment) -> str:
    robot = exp.robot
    types = [j.type for j in robot.joints]
    text = _vector(exp.q0, types)
    if exp.config.q0 is not None:
        return f"{text}, from {exp.config.origins.get('q0', '--q0')}"
    mid = [j.name for j, h in zip(robot.joints, robot.home, strict=True) if h != 0.0]
    rule = "default: 0 inside the limits"
    return f"{text} ({rule}, mid-range for {', '.join(mid)})" if mid else f"{text} ({rule})"


def _path_row(exp: Experiment) -> str:
    traj = exp.trajectory
    text = f"{traj.kind}, {traj.duration:g} s"
    run = float(exp.times[-1])
    if run < traj.duration - 1e-9:
        return f"{text}; the run covers the first {run:g} s"
    if run > traj.duration + 1e-9:
        end = ", ".join(f"{v:.3f}" for v in traj.sample(traj.duration))
        return (
            f"{text}; from t = {traj.duration:g} s to {run:g} s the reference holds its end "
            f"point [{end}] m"
        )
    return text


def executable_row(exp: Experiment, result: RunResult) -> str:
    """The summary's verdict on the joint speeds, and the joints the URDF leaves unlimited."""
    from baornn_cli.sim.limit_checks import unlimited_joints

    names = [j.name for j in exp.robot.joints]
    text = result.motion.verdict(names) if result.motion is not None else "not measured"
    free = unlimited_joints(exp.robot)
    if free:
        text += f"; unlimited (no velocity limit in the URDF): {', '.join(free)}"
    if not exp.config.velocity_limits:
        text += "; velocity limits off"
    elif exp.config.velocity_scale != 1.0:
        text += f"; enforced at {exp.config.velocity_scale:g}× the URDF's limits"
    return text


def _ee_row(exp: Experiment) -> str:
    """The summary's end effector: the robot's and why, or every task's link."""
    if exp.task_set:
        return f"{', '.join(t.ee_link for t in exp.task_set)} (one per task)"
    return f"{exp.robot.ee_link} ({exp.robot.ee_reason})"


def _arm_rows(exp: Experiment, s: RunStats) -> list[tuple[str, str]]:
    """The summary's arm–arm minimum, for a run of several robots (none otherwise)."""
    if not exp.engine.arm_pairs or not math.isfinite(s.arm_min_distance):
        return []
    return [("arm–arm minimum", f"{_fmt_mm(s.arm_min_distance)} at t = {s.arm_min_time:.3f} s"
             f" ({s.arm_collision_steps} steps in contact)")]  # fmt: skip


def summary_table(exp: Experiment, result: RunResult, path: Path) -> Table:
    """The end-of-run summary of ``baornn run``.

    Says which end effector, controlled joints, start pose, scene and stretch of the path
    the run used, whether and when it converged, and the error statistics over the
    converged part only (the report's "2nd half" metrics can include the approach).
    """
    from baornn_cli.inputs.resources import describe_scene, describe_urdf

    s = result.stats
    p = exp.config.params
    robot = exp.robot
    from baornn_cli.control.registry import resolve

    lam = "" if "Lambda" in resolve(exp.config.controller).unused else f" · Lambda {p.Lambda:g}"
    table = Table(
        title=f"{exp.trajectory.name} · {exp.config.controller}{lam}"
        f" · d_min {p.dmin:g} m · seed {exp.config.seed}",
        show_header=False,
    )
    table.add_column(style="bold", overflow="fold")
    table.add_column(overflow="fold")
    link = robot.collision_links[s.min_distance_link].name if s.min_distance_link >= 0 else "—"
    t_end = float(exp.times[max(result.steps - 1, 0)]) if len(exp.times) else 0.0
    tol = f"{s.settle_tol * 1e3:g} mm"
    if s.converged:
        converged = f"at t = {s.settle_time:.3f} s"
        steady_rms = f"{_fmt_mm(s.steady_rms)} over t = {s.settle_time:.3f}–{t_end:.3f} s"
    else:
        converged = f"did not converge (final error {_fmt_mm(s.last_error)})"
        steady_rms = f"none: no converged part (error above {tol} at the end)"
    held = ", ".join(f"{name} at {v:g}" for name, v in robot.held)
    joints = f"{robot.n_joints}: {', '.join(j.name for j in robot.joints)}"
    obstacles = ", ".join(o.name for o in exp.scene.obstacles) or "no obstacles"
    rows = [
        (
            "status",
            f"{result.status}: {result.steps} steps, {result.wall_s:.2f} s, "
            f"{result.steps / max(result.wall_s, 1e-9):,.0f} steps/s",
        ),
        ("robot", f"{robot.name}: {describe_urdf(exp.config.urdf)}"),
        *([("SRDF", srdf_line(robot.srdf))] if robot.srdf else []),
        ("end effector", _ee_row(exp)),
        ("controlled joints", joints + (f" (held: {held})" if held else "")),
        ("start pose", _start_row(exp)),
        ("scene", f"{describe_scene(exp.config.scene)}: {obstacles}"),
        ("path", _path_row(exp)),
        (f"converged ({tol})", converged),
        ("RMS error after convergence", steady_rms),
        (
            "minimum distance",
            f"{_fmt_mm(s.min_distance)} at t = {s.min_distance_time:.3f} s ({link})"
            if math.isfinite(s.min_distance)
            else "no obstacles",
        ),
        *_arm_rows(exp, s),
        ("collisions", f"{s.collision_steps} steps in {s.collision_episodes} episodes"),
        ("executable on the URDF's limits", executable_row(exp, result)),
        ("accepted steps", f"{100 * s.acceptance:.1f} %"),
        (
            "step time median / p99",
            f"{s.compute_quantile(0.5):.1f} / {s.compute_quantile(0.99):.1f} µs",
        ),
        ("log", str(path)),
    ]
    for k, v in rows:
        table.add_row(k, escape(v))
    return table


def inspection_tables(info: dict[str, Any]) -> list[Table | str]:
    """What ``baornn inspect`` shows: joints, end effector, collision links, scene, obstacles.

    Args:
        info: :func:`~baornn_cli.sim.inspection.inspect_model`'s dict (its warnings are printed
            by the command line, not here).
    """
    out: list[Table | str] = [
        f"robot [bold]{escape(info['robot'])}[/]: {escape(info['urdf_description'])}"
    ]
    joints = Table(title=f"controlled joints ({len(info['joints'])}), root to end effector")
    for col in ("name", "type", "lower", "upper", "velocity", "start", "q"):
        joints.add_column(col, justify="right" if col != "name" else "left", overflow="fold")
    for j, q0, qj in zip(info["joints"], info["start_pose"], info["q"], strict=True):
        joints.add_row(
            j["name"],
            j["type"],
            _num(j["lower"]),
            _num(j["upper"]),
            _num(j["velocity"]),
            _num(q0),
            _num(qj),
        )
    state = (info["srdf"] or {}).get("state")
    start = (
        f"the SRDF state {state}"
        if state
        else "the default start pose (0 inside the limits, else mid-range)"
    )
    joints.caption = escape(f"units: rad, rad/s (prismatic: m, m/s); start: {start}")
    out.append(joints)
    free = [j["name"] for j in info["joints"] if j["velocity"] is None]
    if free:
        out.append(
            f"velocity unlimited (no <limit velocity> in the URDF): {escape(', '.join(free))}; "
            "a run's velocity limits apply to the other joints only"
        )
    if info["held_joints"]:
        held = ", ".join(f"{h['name']} = {_num(h['value'])}" for h in info["held_joints"])
        out.append(f"held (off the chain, fixed during a run): {escape(held)}")
    if info["srdf"]:
        out.append(escape(f"SRDF {srdf_line(info['srdf'])}"))
    x = info["ee_position"]
    xyz = ", ".join(_num(v) for v in x)
    out.append(
        f"end effector [bold]{escape(info['ee_link'])}[/] at ({xyz}) m: {escape(info['ee_reason'])}"
    )
    reach = info["reach"]
    shoulder = ", ".join(_num(v) for v in reach["shoulder"])
    sampled = (
        f", sampled {reach['sampled_m']:.3f} m ({reach['samples']:,} configurations)"
        if reach["sampled_m"] is not None
        else ""
    )
    out.append(
        f"reach from the shoulder ({shoulder}) m: ≤ {reach['bound_m']:.3f} m "
        f"(sum of link offsets){sampled}"
    )
    links = Table(title=f"collision links ({len(info['links'])})")
    for col in ("link", "vertices", "hull vertices", "distance [m]"):
        links.add_column(escape(col), justify="right" if col != "link" else "left", overflow="fold")
    for name in info["links"]:
        counts = info["link_counts"][name]
        links.add_row(
            name,
            str(counts["vertices"]),
            str(counts["hull_vertices"]),
            _num(info["link_distances"][name]),
        )
    out.append(links)
    empty = "" if info["obstacles"] else " (no obstacles)"
    out.append(f"scene: {escape(info['scene']['description'])}{empty}")
    if info["obstacles"]:
        at = f" at t = {info['time']:g} s" if info.get("time") else ""
        obstacles = Table(title=f"obstacles ({len(info['obstacles'])}), world bounding boxes{at}")
        for col in ("name", "kind", "centre [m]", "size [m]"):
            obstacles.add_column(
                escape(col), justify="left" if col in ("name", "kind") else "right", overflow="fold"
            )
        for o in info["obstacles"]:
            box = info["obstacle_extents"][o["name"]]
            centre = [(a + b) / 2 for a, b in zip(box["min"], box["max"], strict=True)]
            obstacles.add_row(o["name"], o["kind"], _xyz(centre), _xyz(box["size"]))
        out.append(obstacles)
    if info["min_distance"] is not None:
        out.append(f"minimum distance {_num(info['min_distance'])} m")
    if info.get("self_collision"):
        out.append(_self_table(info))
    if info.get("arm_pairs"):
        out.append(_pair_table(info, "arm_pairs", "arm_distances", "arm–arm pairs"))
    return out


def _self_table(info: dict[str, Any]) -> Table | str:
    """The link pairs checked for self-collision and their distances, closest first."""
    if not info.get("self_pairs"):
        return "self-collision: no link pairs to check (every pair is adjacent)"
    return _pair_table(info, "self_pairs", "self_distances", "self-collision pairs")


def _pair_table(info: dict[str, Any], key: str, dkey: str, title: str) -> Table:
    """Link pairs ``info[key]`` and their distances ``info[dkey]``, closest first."""
    pairs = info[key]
    distances = info.get(dkey, {})
    rows = sorted(pairs, key=lambda p: distances.get(f"{p[0]}|{p[1]}", math.inf))
    table = Table(title=f"{title} ({len(pairs)})", caption="closest first")
    for col in ("link A", "link B", "distance [m]"):
        table.add_column(
            escape(col), justify="right" if col.startswith("distance") else "left", overflow="fold"
        )
    for a, b in rows:
        table.add_row(a, b, _num(distances.get(f"{a}|{b}")))
    return table


def _xyz(v: list[float]) -> str:
    return ", ".join(f"{x:.3f}" for x in v)


def _num(v: float | None) -> str:
    if v is None:
        return "—"
    return f"{0.0 if abs(v) < 5e-5 else v:.4f}"  # no "-0.0000" for rounding noise


# Columns of the end-of-sweep table: (summary metric, header, scale to the header's unit,
# decimals, with the std).
_SWEEP_METRICS = (
    ("t_converge_s", "converged\n[s]", 1.0, 2, True),
    ("settled_error_rms_m", "settled RMS\nerror [mm]", 1e3, 2, True),
    ("min_distance_m", "min distance\n[mm]", 1e3, 1, True),
    ("collision_steps", "collision\nsteps", 1.0, 0, False),
)


def sweep_table(summary: Any, grid_keys: tuple[str, ...]) -> Any:
    """The end-of-sweep table: one row per grid cell, mean ± std over its complete seeds."""
    from rich.text import Text  # cells and headers as plain text: "[s]" is not markup

    keys = [k for k in grid_keys if k in summary.columns] or ["trajectory"]
    table = Table(
        title="sweep summary (mean ± std over complete seeds)", box=None, header_style="bold"
    )
    for k in keys:
        table.add_column(Text(k), overflow="fold")
    table.add_column(Text("complete"), justify="right", overflow="fold")
    for _, header, *_ in _SWEEP_METRICS:
        table.add_column(Text(header), justify="right", overflow="fold")

    def stat(mean: Any, std: Any, scale: float, decimals: int) -> str:
        if mean is None or not math.isfinite(mean):
            return "—"
        text = f"{mean * scale:.{decimals}f}"
        return (
            text
            if std is None or not math.isfinite(std)
            else f"{text} ± {std * scale:.{decimals}f}"
        )

    for r in summary.iter_rows(named=True):
        cells = [f"{r[k]:g}" if isinstance(r[k], float) else str(r[k]) for k in keys]
        cells.append(f"{r['n_complete']}/{r['n_runs']}")
        for m, _, scale, decimals, with_std in _SWEEP_METRICS:
            std = r.get(f"{m}_std") if with_std else None
            cells.append(stat(r.get(f"{m}_mean"), std, scale, decimals))
        table.add_row(*(Text(c) for c in cells))
    return table


def srdf_line(srdf: Mapping[str, str]) -> str:
    """One line: which SRDF, group and state a robot uses, and why (``Robot.srdf``)."""
    state = (
        f"state {srdf['state']} ({srdf['state_reason']})"
        if srdf["state"]
        else (f"no state ({srdf['state_reason']})")
    )
    return (
        f"{srdf['file']}: group {srdf['group']} ({srdf['group_reason']}); {state}; "
        f"{srdf['disabled_pairs']} disabled collision pairs"
    )
