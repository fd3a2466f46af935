"""Decode ``baornn.Step`` payloads into column arrays: vectorised, with a generic fallback.

Payloads in exactly :class:`~baornn_cli.runlog.step_encode.StepEncoder`'s layout (every
file baornn wrote) are decoded in one numpy pass over a packed dtype; anything else (another
writer's valid encoding, a log from before a field) goes through the generated message
class of :mod:`baornn_cli.runlog.proto`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from baornn_cli.runlog.proto import step_message_class
from baornn_cli.runlog.step_encode import packed_len

__all__ = ["decode_steps"]


#: Fields after ``self_distance``, each written only when used: 16 ``qdot`` (velocity limits
#: on), 17-19 the orientation (a run with an orientation task), 20-23 several robots or tasks.
TAIL_FIELDS = ("arm_distance", "task_x_ref", "task_x_ee", "task_error")


def _body_dtype(
    n_joints: int,
    n_links: int,
    n_obstacles: int,
    qdot: bool = False,
    oriented: bool = False,
    arm: bool = False,
    n_tasks: int = 0,
) -> tuple[np.dtype, dict[str, int]]:
    """Return the packed dtype of a :class:`StepEncoder` body and its expected tag bytes.

    ``qdot``: field 16 follows (velocity limits on); ``oriented``: fields 17-19 (an orientation
    task); ``arm`` and ``n_tasks``: fields 20-23 of a run of several robots or tasks
    (:func:`~baornn_cli.runlog.arm_fields.encode_tail`). Two-byte tags are read as ``<u2``.
    """
    lq = "u1" if 8 * n_joints < 0x80 else "<u2"
    ll = "u1" if 8 * n_links < 0x80 else "<u2"
    lo = "u1" if 8 * n_obstacles < 0x80 else "<u2"
    _, len_q = packed_len(8 * n_joints)
    _, len_l = packed_len(8 * n_links)
    _, len_o = packed_len(8 * n_obstacles)
    fields: list[Any] = []
    tags: dict[str, int] = {}
    obst: tuple[tuple[str, int, Any], ...] = (
        (("obstacle_distances", 0x72, (lo, len_o, n_obstacles)),) if n_obstacles else ()
    )
    layout: tuple[tuple[str, int, Any], ...] = (
        ("t", 0x11, None), ("q", 0x1A, (lq, len_q, n_joints)), ("x_ref", 0x22, ("u1", 24, 3)),
        ("x_ee", 0x2A, ("u1", 24, 3)), ("error", 0x31, None), ("min_distance", 0x39, None),
        ("link_distances", 0x42, (ll, len_l, n_links)), ("objective", 0x49, None),
        ("accepted", 0x50, "bool"), ("antenna_length", 0x59, None), ("step_size", 0x61, None),
        ("compute_us", 0x69, None), *obst, ("self_distance", 0x79, None),
    )  # fmt: skip
    if qdot:
        layout += (("qdot", 0x0182, (lq, len_q, n_joints)),)
    if oriented:
        layout += (("x_ref_quat", 0x018A, ("u1", 32, 4)), ("x_ee_quat", 0x0192, ("u1", 32, 4)),
                   ("orientation_error", 0x0199, None))  # fmt: skip
    if arm:
        layout += (("arm_distance", 0x01A1, None),)
    if n_tasks:
        _, len_x = packed_len(24 * n_tasks)
        _, len_e = packed_len(8 * n_tasks)
        lx = "u1" if 24 * n_tasks < 0x80 else "<u2"
        layout += (("task_x_ref", 0x01AA, (lx, len_x, 3 * n_tasks)),
                   ("task_x_ee", 0x01B2, (lx, len_x, 3 * n_tasks)),
                   ("task_error", 0x01BA, ("u1", len_e, n_tasks)))  # fmt: skip
    for name, tag, kind in layout:
        fields.append((f"tag_{name}", "u1" if tag < 0x100 else "<u2"))
        tags[f"tag_{name}"] = tag
        if kind is None:
            fields.append((name, "<f8"))
        elif kind == "bool":
            fields.append((name, "u1"))
        else:
            code, value, n = kind
            fields.append((f"len_{name}", code))
            tags[f"len_{name}"] = value
            fields.append((name, "<f8", (n,)))
    return np.dtype(fields), tags


def _decode_fixed(
    payloads: list[bytes], n_joints: int, n_links: int, n_obstacles: int, *layout: Any
) -> dict[str, np.ndarray] | None:
    """Vectorised decode of payloads in exactly the :class:`StepEncoder` layout, else None.

    ``layout``: ``qdot, oriented, arm, n_tasks`` of :func:`_body_dtype`.
    """
    qdot, oriented, arm, n_tasks = layout
    dtype, tags = _body_dtype(n_joints, n_links, n_obstacles, *layout)
    n = len(payloads)
    lengths = np.fromiter(map(len, payloads), np.int64, n)
    rows = np.empty(n, dtype)
    step = np.zeros(n, np.int64)
    for length in np.unique(lengths):
        head = int(length) - dtype.itemsize
        if not 2 <= head <= 10:
            return None
        idx = np.flatnonzero(lengths == length)
        raw = np.frombuffer(b"".join([payloads[i] for i in idx]), np.uint8)
        raw = raw.reshape(len(idx), int(length))
        varint_bytes = raw[:, 1:head].astype(np.int64)
        if (raw[:, 0] != 0x08).any() or (varint_bytes[:, -1] >= 0x80).any():
            return None
        if head > 2 and (varint_bytes[:, :-1] < 0x80).any():
            return None
        shifts = 7 * np.arange(head - 1, dtype=np.int64)
        step[idx] = ((varint_bytes & 0x7F) << shifts).sum(axis=1)
        rows[idx] = np.ascontiguousarray(raw[:, head:]).view(dtype).ravel()
    for name, value in tags.items():
        if (rows[name] != value).any():
            return None
    if (rows["accepted"] > 1).any():
        return None
    names = [f for f in dtype.names or () if not f.startswith(("tag_", "len_"))]
    cols = {name: np.ascontiguousarray(rows[name]) for name in names}
    _absent_tail(cols, n, arm, n_tasks)
    if not n_obstacles:
        cols["obstacle_distances"] = np.zeros((n, 0))
    if not qdot:
        cols["qdot"] = np.zeros((n, 0))
    if not oriented:
        cols.update(_no_orientation(n))
    cols["accepted"] = cols["accepted"].astype(np.bool_)
    cols["step"] = step
    return cols


def _no_orientation(n: int) -> dict[str, np.ndarray]:
    """The orientation columns of ``n`` steps without them: empty quaternions, NaN error."""
    return {"x_ref_quat": np.zeros((n, 0)), "x_ee_quat": np.zeros((n, 0)),
            "orientation_error": np.full(n, math.nan)}  # fmt: skip


def _absent_tail(cols: dict[str, np.ndarray], n: int, arm: bool, n_tasks: int) -> None:
    """The tail fields a log does not have: NaN ``arm_distance``, empty task fields."""
    if not arm:
        cols["arm_distance"] = np.full(n, math.nan)
    if not n_tasks:
        for name in TAIL_FIELDS[1:]:
            cols[name] = np.zeros((n, 0))


def decode_steps(
    payloads: list[bytes],
    n_joints: int,
    n_links: int,
    n_obstacles: int = 0,
    arm: bool = False,
    n_tasks: int = 0,
) -> dict[str, np.ndarray]:
    """Decode ``baornn.Step`` payloads into column arrays.

    Payloads in exactly our encoder's layout (all of a file we wrote) are decoded
    in one vectorised numpy pass (~20 ms per 50k steps); anything else falls back
    to the generated message class per payload (upb ``ParseFromString``, ~10 µs
    each), which accepts any valid encoding of the schema.

    Args:
        payloads: Serialized messages, in log order.
        n_joints: Expected m; a message with another length raises ``ValueError``.
        n_links: Expected L; likewise.
        n_obstacles: Expected O; likewise (0 also for logs from before the field).
        arm: Whether the messages carry ``arm_distance`` (runs of several robots).
        n_tasks: T of the per-task fields (0: none, a run of one task).

    Returns:
        Columns by field name: scalars shape (N,), ``q`` (N, m), ``x_ref``/``x_ee``
        (N, 3), ``link_distances`` (N, L), ``obstacle_distances`` (N, O), ``qdot`` (N, m)
        where every message has it, else (N, 0);
        ``self_distance`` NaN where a message has none (a log from before the field);
        ``x_ref_quat``/``x_ee_quat`` (N, 4) and ``orientation_error`` (N,) in a run with an
        orientation task, else (N, 0) and NaN; ``arm_distance`` NaN and ``task_x_ref``,
        ``task_x_ee`` (N, 3 T), ``task_error`` (N, T) with T = 0 in a run of one robot and task.

    """
    # Field 16 is written with velocity limits on (the default), 17-19 with an orientation.
    for with_qdot, oriented in ((True, False), (False, False), (True, True), (False, True)):
        if not payloads:
            break
        layout = (with_qdot, oriented, arm, n_tasks)
        fast = _decode_fixed(payloads, n_joints, n_links, n_obstacles, *layout)
        if fast is not None:
            return fast
    cls = step_message_class()
    n = len(payloads)
    cols: dict[str, np.ndarray] = {
        "step": np.empty(n, np.int64),
        "accepted": np.empty(n, np.bool_),
        "q": np.empty((n, n_joints)),
        "x_ref": np.empty((n, 3)),
        "x_ee": np.empty((n, 3)),
        "link_distances": np.empty((n, n_links)),
        "obstacle_distances": np.empty((n, n_obstacles)),
        "arm_distance": np.full(n, math.nan),
        "task_x_ref": np.empty((n, 3 * n_tasks)),
        "task_x_ee": np.empty((n, 3 * n_tasks)),
        "task_error": np.empty((n, n_tasks)),
    }
    scalars = ("t", "error", "min_distance", "objective", "antenna_length", "step_size",
               "compute_us", "self_distance")  # fmt: skip
    flat = np.empty((n, len(scalars)))
    step, accepted = cols["step"], cols["accepted"]
    q, x_ref, x_ee, link_d = cols["q"], cols["x_ref"], cols["x_ee"], cols["link_distances"]
    obst_d = cols["obstacle_distances"]
    qdot: list[Any] = []
    quats: list[tuple[Any, Any, float]] = []
    msg = cls()
    parse = msg.ParseFromString
    for i, payload in enumerate(payloads):
        parse(payload)
        step[i] = msg.step
        accepted[i] = msg.accepted
        flat[i] = (msg.t, msg.error, msg.min_distance, msg.objective, msg.antenna_length,
                   msg.step_size, msg.compute_us,
                   msg.self_distance if msg.HasField("self_distance") else math.nan)  # fmt: skip
        q[i] = msg.q
        x_ref[i] = msg.x_ref
        x_ee[i] = msg.x_ee
        link_d[i] = msg.link_distances
        obst_d[i] = msg.obstacle_distances
        qdot.append(msg.qdot)
        if msg.HasField("orientation_error"):
            quats.append((msg.x_ref_quat, msg.x_ee_quat, msg.orientation_error))
        if arm and msg.HasField("arm_distance"):
            cols["arm_distance"][i] = msg.arm_distance
        if n_tasks:
            cols["task_x_ref"][i], cols["task_x_ee"][i] = msg.task_x_ref, msg.task_x_ee
            cols["task_error"][i] = msg.task_error
    whole = bool(qdot) and all(len(v) == n_joints for v in qdot)
    cols["qdot"] = np.array(qdot, dtype=float) if whole else np.zeros((n, 0))
    for j, name in enumerate(scalars):
        cols[name] = flat[:, j].copy()
    if quats and len(quats) == n:
        cols["x_ref_quat"] = np.array([r for r, _, _ in quats], dtype=float)
        cols["x_ee_quat"] = np.array([e for _, e, _ in quats], dtype=float)
        cols["orientation_error"] = np.array([a for _, _, a in quats], dtype=float)
    else:
        cols.update(_no_orientation(n))
    return cols
