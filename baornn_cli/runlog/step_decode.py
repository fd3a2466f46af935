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

from baornn_cli.runlog.proto import STEP_FIELDS, step_message_class
from baornn_cli.runlog.step_encode import packed_len

__all__ = ["decode_steps"]


#: The orientation fields' layout (two-byte tags), after the body in a run with orientation.
_ORIENTATION: tuple[tuple[str, tuple[int, int], int], ...] = (
    ("x_ref_quat", (0x8A, 0x01), 4), ("x_ee_quat", (0x92, 0x01), 4),
    ("orientation_error", (0x99, 0x01), 0),
)  # fmt: skip


def _body_dtype(
    n_joints: int, n_links: int, n_obstacles: int, qdot: bool = False, oriented: bool = False
) -> tuple[np.dtype, dict[str, int]]:
    """Return the packed dtype of a :class:`StepEncoder` body and its expected tag bytes.

    ``qdot``: the body ends with field 16 (two tag bytes), as with velocity limits on;
    ``oriented``: then come the orientation fields 17-19 (a run with an orientation task).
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
        *((("qdot", 0x0182, (lq, len_q, n_joints)),) if qdot else ()),
    )  # fmt: skip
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
    for field, (tag1, tag2), width in _ORIENTATION if oriented else ():
        fields += [(f"tag_{field}", "u1"), (f"tag2_{field}", "u1")]
        tags[f"tag_{field}"], tags[f"tag2_{field}"] = tag1, tag2
        if width:
            fields += [(f"len_{field}", "u1"), (field, "<f8", (width,))]
            tags[f"len_{field}"] = 8 * width
        else:
            fields.append((field, "<f8"))
    return np.dtype(fields), tags


def _decode_fixed(
    payloads: list[bytes],
    n_joints: int,
    n_links: int,
    n_obstacles: int,
    qdot: bool = False,
    oriented: bool = False,
) -> dict[str, np.ndarray] | None:
    """Vectorised decode of payloads in exactly the :class:`StepEncoder` layout, else None.

    ``qdot``, ``oriented``: whether each payload carries field 16, and fields 17-19.
    """
    dtype, tags = _body_dtype(n_joints, n_links, n_obstacles, qdot, oriented)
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
    names = [f for f, *_ in STEP_FIELDS[1:] if f in (dtype.names or ())]
    cols = {name: np.ascontiguousarray(rows[name]) for name in names}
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


def decode_steps(
    payloads: list[bytes], n_joints: int, n_links: int, n_obstacles: int = 0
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

    Returns:
        Columns by field name: scalars shape (N,), ``q`` (N, m), ``x_ref``/``x_ee``
        (N, 3), ``link_distances`` (N, L), ``obstacle_distances`` (N, O), ``qdot`` (N, m)
        where every message has it, else (N, 0);
        ``self_distance`` NaN where a message has none (a log from before the field);
        ``x_ref_quat``/``x_ee_quat`` (N, 4) and ``orientation_error`` (N,) in a run with an
        orientation task, else (N, 0) and NaN.

    """
    # Field 16 is written with velocity limits on (the default), 17-19 with an orientation.
    for with_qdot, oriented in ((True, False), (False, False), (True, True), (False, True)):
        if not payloads:
            break
        fast = _decode_fixed(payloads, n_joints, n_links, n_obstacles, with_qdot, oriented)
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
