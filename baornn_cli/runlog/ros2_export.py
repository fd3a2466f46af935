"""Export a finished (or torn, or interrupted) run log as a rosbag2 bag (docs/ros2.md).

A second writer beside the recorder: it reads the log (steps through
:func:`baornn_cli.runlog.reader.read_run`, so fields added to ``baornn.Step`` arrive as
columns; ``/tf``, the scene and the attachments in the same pass through
:class:`baornn_cli.runlog.ros2_source.FoxgloveReader`) and writes, with
:class:`baornn_cli.runlog.ros2_bag.BagWriter`, the standard ROS 2 types:

- ``/joint_states`` (``sensor_msgs/JointState``): every step, or the steps that start a period
  of ``rate_hz``; names from the metadata's ``joint_names``; velocities
  ``(q_k - q_{k-1}) / ts`` (step 0 from the metadata's ``q0``); stamps the log's.
- ``/tf`` (``tf2_msgs/TFMessage``): each Foxglove ``/tf`` message as it is (same stamps,
  parents, children and values), but for the frames whose transform never changes in the log:
  those go once to ``/tf_static`` (transient-local). Frame names lose a leading ``/`` (tf2
  rejects it); inner ``/`` stay (``left/link_1``, ``obstacle/rock`` are valid tf2 names).
- ``/robot_description`` (``std_msgs/String``, transient-local): the URDF attachment as given.
- ``/baornn/markers`` (``visualization_msgs/MarkerArray``): the static scene's meshes
  (``TRIANGLE_LIST``: obstacles, links frame-locked to their frames) and the reference path
  (``LINE_STRIP``) first, then the closest-point segment (``LINE_LIST``) at every frame.
- ``/baornn/reference`` (``geometry_msgs/PointStamped``, or ``PoseStamped`` when the steps
  carry ``x_ref_quat``, x, y, z, w) and one ``std_msgs/Float64`` topic ``/baornn/<field>`` per
  scalar metric the steps carry (``error``, ``min_distance``, ...), at the joint states' steps.
- ``/baornn/trajectory`` (``trajectory_msgs/JointTrajectory``): the joint states' positions and
  velocities, ``time_from_start`` the step's ``t``, header stamp 0 ("start on receipt" for
  ``joint_trajectory_controller``), logged at the first step.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli import __version__
from baornn_cli.errors import ConfigError, OutputExistsError, RunLogError
from baornn_cli.runlog.reader import RunLog, read_run
from baornn_cli.runlog.ros2_bag import BagWriter
from baornn_cli.runlog.ros2_source import IDENTITY, FoxgloveReader, FoxgloveSide, Transform

__all__ = ["METRIC_FIELDS", "ExportResult", "export_ros2", "step_rows", "tf_frame"]

#: Scalar step fields exported as ``/baornn/<field>`` ``Float64`` topics, if the log has them.
METRIC_FIELDS = ("error", "min_distance", "orientation_error", "arm_distance")
_TRIANGLE_LIST, _LINE_STRIP, _LINE_LIST = 11, 4, 5


@dataclass(frozen=True, slots=True)
class ExportResult:
    """What :func:`export_ros2` wrote.

    Attributes:
        bag: The bag directory.
        counts: Messages per topic.
        status: The run log's status (``complete``, ``truncated``, ...).
        size_bytes: Size of the bag's MCAP file.

    """

    bag: Path
    counts: dict[str, int]
    status: str
    size_bytes: int


def tf_frame(name: str) -> str:
    """A logged frame name as a tf2 frame id: no leading ``/`` (tf2 rejects one)."""
    return name.lstrip("/") or "world"


def _stamp(ns: int) -> dict[str, int]:
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def step_rows(t: np.ndarray, rate_hz: float | None) -> np.ndarray:
    """Indices of the steps exported: all, or each that starts a period of ``1/rate_hz``.

    Args:
        t: Sim time of each step [s], shape (N,).
        rate_hz: Export rate [Hz]; None: every step.
    """
    if rate_hz is None or len(t) == 0:
        return np.arange(len(t))
    period = np.floor(np.asarray(t) * rate_hz + 1e-6)
    keep = np.ones(len(t), dtype=bool)
    keep[1:] = period[1:] > period[:-1]
    return np.flatnonzero(keep)


def _check_out(out: Path, overwrite: bool) -> None:
    """Check ``out`` may be written: new, or (``overwrite``) a bag, an empty directory, a file."""
    if not out.exists():
        return
    if not overwrite:
        raise OutputExistsError(f"{out}: exists (allowed: a new path, or --force)")
    if out.is_file() or (out / "metadata.yaml").is_file():
        return
    if any(out.iterdir()):
        raise OutputExistsError(
            f"{out}: a directory that is not a rosbag2 bag; not replaced (allowed: a new path, "
            "or a bag directory with --force)"
        )


def export_ros2(
    log_path: Path | str, out: Path | str, rate_hz: float | None = None, overwrite: bool = False
) -> ExportResult:
    """Write the rosbag2 bag ``out`` (a directory) of the run log ``log_path``.

    Args:
        log_path: A baornn run log (complete, interrupted or torn).
        out: The bag directory to create.
        rate_hz: Rate of ``/joint_states`` and the per-step topics [Hz of sim time];
            None: every step.
        overwrite: Replace an existing bag at ``out``.

    Raises:
        ConfigError: ``rate_hz`` is not finite and > 0.
        RunLogError: ``log_path`` is not a baornn run log.
        OutputExistsError: ``out`` exists and not ``overwrite`` (or is not a bag).
    """
    if rate_hz is not None and not (math.isfinite(rate_hz) and rate_hz > 0):
        raise ConfigError(f"--rate: {rate_hz} is out of range (allowed: finite > 0 [Hz])")
    log_path, out = Path(log_path), Path(out)
    fox = FoxgloveReader()
    log = read_run(log_path, also=fox)  # one pass for the steps and the Foxglove side
    if not log.meta.get("joint_names"):
        raise RunLogError(f"{log_path}: baornn.run: no joint_names (not a baornn run log)")
    side = fox.side
    _check_out(out, overwrite)
    tmp = out.with_name(out.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    custom = {"baornn_version": __version__, "baornn_log": log_path.name,
              "baornn_status": log.status}  # fmt: skip
    bag = BagWriter(tmp, f"{out.name}_0.mcap", custom)  # named for the final directory
    try:
        _write_topics(bag, log, side, rate_hz)
        bag.close()
    except BaseException:  # nothing written: no half bag left behind, an old one kept
        bag.close()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if out.is_dir():
        shutil.rmtree(out)
    elif out.exists():
        out.unlink()
    tmp.rename(out)
    return ExportResult(out, bag.counts(), log.status, (out / bag.file_name).stat().st_size)


def _write_topics(bag: BagWriter, log: RunLog, side: FoxgloveSide, rate_hz: float | None) -> None:
    meta, steps = log.meta, log.steps
    t0_ns, ts = int(meta.get("t0_ns", 0)), float(meta.get("ts", 0.001))
    ts_ns = ts * 1e9  # a step's log time is t0_ns + round(k * ts_ns), as the recorder writes it
    parent = tf_frame(str(meta.get("parent_frame", "world")))
    first_ns = t0_ns + round(int(steps["step"][0]) * ts_ns) if steps.height else t0_ns
    urdf = _urdf(side.attachments)
    if urdf is not None:
        bag.topic("/robot_description", "std_msgs/String", latched=True)({"data": urdf}, t0_ns)
    _write_tf(bag, side.tf)
    _write_markers(bag, side, parent, first_ns)
    if not steps.height:
        return
    rows = step_rows(steps["t"].to_numpy(), rate_hz)
    names = [str(n) for n in meta["joint_names"]]
    q = np.asarray(steps["q"].to_list(), dtype=float)
    q_prev = np.vstack([np.asarray(meta.get("q0", q[0]), dtype=float)[None, :], q[:-1]])
    qdot = (q - q_prev) / ts
    k = steps["step"].to_numpy()
    stamps = [t0_ns + round(int(k[i]) * ts_ns) for i in rows]
    joint_states = bag.topic("/joint_states", "sensor_msgs/JointState")
    for i, ns in zip(rows.tolist(), stamps, strict=True):
        header = {"stamp": _stamp(ns), "frame_id": ""}
        joint_states({"header": header, "name": names, "position": q[i].tolist(),
                      "velocity": qdot[i].tolist(), "effort": []}, ns)  # fmt: skip
    _write_reference(bag, steps, rows, stamps, parent)
    for name in METRIC_FIELDS:
        col = steps[name] if name in steps.columns else None
        if col is not None and col.null_count() == 0 and not col.is_nan().any():
            write = bag.topic(f"/baornn/{name}", "std_msgs/Float64")
            values = steps[name].to_numpy()
            for i, ns in zip(rows.tolist(), stamps, strict=True):
                write({"data": float(values[i])}, ns)
    t = steps["t"].to_numpy()
    points = [
        {"positions": q[i].tolist(), "velocities": qdot[i].tolist(), "accelerations": [],
         "effort": [], "time_from_start": _duration(float(t[i]))}
        for i in rows.tolist()
    ]  # fmt: skip
    bag.topic("/baornn/trajectory", "trajectory_msgs/JointTrajectory")(
        {"header": {"stamp": _stamp(0), "frame_id": ""}, "joint_names": names, "points": points},
        first_ns,
    )


def _duration(seconds: float) -> dict[str, int]:
    ns = round(seconds * 1e9)
    sec, nanosec = divmod(ns, 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def _urdf(attachments: dict[str, bytes]) -> str | None:
    """The URDF text among the attachments (a ``.urdf`` file, else one holding ``<robot``)."""
    named = [d for n, d in attachments.items() if n.lower().endswith(".urdf")]
    other = [d for d in attachments.values() if b"<robot" in d[:4096]]
    found = named or other
    return found[0].decode("utf-8", errors="replace") if found else None


def _tf_msg(ns: int, transforms: list[Transform]) -> dict[str, Any]:
    return {"transforms": [
        {"header": {"stamp": _stamp(ns), "frame_id": tf_frame(parent)},
         "child_frame_id": tf_frame(child),
         "transform": {"translation": {"x": v[0], "y": v[1], "z": v[2]},
                       "rotation": {"x": v[3], "y": v[4], "z": v[5], "w": v[6]}}}
        for parent, child, v in transforms
    ]}  # fmt: skip


def _write_tf(bag: BagWriter, tf: list[tuple[int, list[Transform]]]) -> None:
    """``/tf`` as logged, minus the frames that never move (to ``/tf_static``, once).

    A frame is fixed if the log has two or more ``/tf`` messages and the frame has the same
    parent and value in every one: a single message says nothing about motion.
    """
    if not tf:
        return
    fixed: dict[str, Transform] = {}
    if len(tf) > 1:
        first = {child: (p, child, v) for p, child, v in tf[0][1]}
        for child, item in first.items():
            if all(any(x == item for x in tfs) for _, tfs in tf[1:]):
                fixed[child] = item
    if fixed:
        static = bag.topic("/tf_static", "tf2_msgs/TFMessage", latched=True)
        static(_tf_msg(tf[0][0], list(fixed.values())), tf[0][0])
    write = bag.topic("/tf", "tf2_msgs/TFMessage")
    for ns, tfs in tf:
        moving = [x for x in tfs if x[1] not in fixed]
        if moving:
            write(_tf_msg(ns, moving), ns)


def _marker(ns: int, frame: str, space: str, mid: int, kind: int, points: np.ndarray,
            rgba: tuple[float, ...], pose: tuple[float, ...], width: float,
            locked: bool) -> dict[str, Any]:  # fmt: skip
    x, y, z, qx, qy, qz, qw = pose
    return {
        "header": {"stamp": _stamp(ns), "frame_id": tf_frame(frame)}, "ns": space, "id": mid,
        "type": kind, "action": 0,
        "pose": {"position": {"x": x, "y": y, "z": z},
                 "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}},
        "scale": {"x": width, "y": width, "z": width} if kind != _TRIANGLE_LIST
        else {"x": 1.0, "y": 1.0, "z": 1.0},
        "color": dict(zip("rgba", rgba, strict=True)), "lifetime": {"sec": 0, "nanosec": 0},
        "frame_locked": locked,
        "points": [{"x": p[0], "y": p[1], "z": p[2]} for p in points.tolist()],
        "colors": [], "texture_resource": "",
        "texture": {"header": {"stamp": _stamp(0), "frame_id": ""}, "format": "", "data": b""},
        "uv_coordinates": [], "text": "", "mesh_resource": "",
        "mesh_file": {"filename": "", "data": b""}, "mesh_use_embedded_materials": False,
    }  # fmt: skip


def _write_markers(bag: BagWriter, side: FoxgloveSide, parent: str, first_ns: int) -> None:
    if not side.shapes and not side.closest:
        return
    write = bag.topic("/baornn/markers", "visualization_msgs/MarkerArray")
    markers = []
    for i, s in enumerate(side.shapes):
        space = s.entity.split("/")[0] if "/" in s.entity else s.entity
        kind = _TRIANGLE_LIST if s.kind == "triangles" else _LINE_STRIP
        locked = s.frame != parent
        markers.append(_marker(first_ns, s.frame, space, i, kind, s.points, s.rgba, s.pose, 0.005,
                               locked))  # fmt: skip
    if markers:
        write({"markers": markers}, first_ns)
    for ns, a, b, frame in side.closest:
        seg = _marker(ns, frame, "closest", 0, _LINE_LIST, np.array([a, b]), (1.0, 0.85, 0.0, 1.0),
                      IDENTITY, 0.004, False)  # fmt: skip
        write({"markers": [seg]}, ns)


def _write_reference(bag: BagWriter, steps: Any, rows: np.ndarray, stamps: list[int],
                     parent: str) -> None:  # fmt: skip
    x_ref = np.asarray(steps["x_ref"].to_list(), dtype=float)
    quat = None
    if "x_ref_quat" in steps.columns:
        values = steps["x_ref_quat"].to_list()
        if values and all(v is not None and len(v) == 4 for v in values):
            quat = np.asarray(values, dtype=float)
    kind = "geometry_msgs/PointStamped" if quat is None else "geometry_msgs/PoseStamped"
    write = bag.topic("/baornn/reference", kind)
    for i, ns in zip(rows.tolist(), stamps, strict=True):
        header = {"stamp": _stamp(ns), "frame_id": parent}
        x, y, z = x_ref[i].tolist()
        if quat is None:
            write({"header": header, "point": {"x": x, "y": y, "z": z}}, ns)
        else:
            qx, qy, qz, qw = quat[i].tolist()
            write({"header": header, "pose": {"position": {"x": x, "y": y, "z": z},
                   "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}}, ns)  # fmt: skip
