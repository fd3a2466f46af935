"""The ``baornn.Step`` protobuf schema and a fast hand-packed encoder for it.

The schema is built programmatically (``descriptor_pb2`` + ``message_factory``), so
installing baornn needs no ``protoc``; the serialized ``FileDescriptorSet`` is what
goes into the MCAP schema record, so any protobuf reader decodes the file alone.

The file is ``proto2`` with every scalar ``optional`` and every repeated field
``[packed = true]``: with explicit presence the official serializer writes a field
whenever it is set, zeros included, so :class:`StepEncoder` (which always writes
every field) yields byte-identical wire data to ``Step(...).SerializeToString()``.
Fields in wire order::

    1 step int64            6 error double          11 antenna_length double
    2 t double [s]          7 min_distance double   12 step_size double
    3 q packed double       8 link_distances packed 13 compute_us double
    4 x_ref packed (3)      9 objective double      14 obstacle_distances packed (O)
    5 x_ee packed (3)      10 accepted bool         15 self_distance double

``obstacle_distances`` holds one distance per obstacle (the minimum over the links and the
obstacle's convex parts, in the order of the run metadata's ``obstacle_names``; absent, as
the official serializer leaves an empty packed field, when the scene has no obstacles).
``self_distance`` is the minimum over the self-collision pairs, **+inf when self-collision
is off** (the minimum over no pairs). Logs written before these fields decode with an empty
``obstacle_distances`` and a NaN ``self_distance``.

Why hand-packed: a reused generated message (fields assigned, ``q[:] = ...``,
``SerializeToString``) costs ~6 µs per step here, this encoder ~1.5 µs; see
:mod:`baornn_cli.runlog.writer` for the measurements. Only this module and the
recorder modules touch protobuf types.
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

SCHEMA_NAME = "baornn.Step"
STEP_TOPIC, TF_TOPIC = "/baornn/step", "/tf"
SCENE_TOPIC, LIVE_TOPIC = "/baornn/scene", "/baornn/scene/live"
RUN_META, RESULT_META = "baornn.run", "baornn.result"  # metadata record names

_D = descriptor_pb2.FieldDescriptorProto
# (name, number, type, repeated)
STEP_FIELDS: tuple[tuple[str, int, int, bool], ...] = (
    ("step", 1, _D.TYPE_INT64, False),
    ("t", 2, _D.TYPE_DOUBLE, False),
    ("q", 3, _D.TYPE_DOUBLE, True),
    ("x_ref", 4, _D.TYPE_DOUBLE, True),
    ("x_ee", 5, _D.TYPE_DOUBLE, True),
    ("error", 6, _D.TYPE_DOUBLE, False),
    ("min_distance", 7, _D.TYPE_DOUBLE, False),
    ("link_distances", 8, _D.TYPE_DOUBLE, True),
    ("objective", 9, _D.TYPE_DOUBLE, False),
    ("accepted", 10, _D.TYPE_BOOL, False),
    ("antenna_length", 11, _D.TYPE_DOUBLE, False),
    ("step_size", 12, _D.TYPE_DOUBLE, False),
    ("compute_us", 13, _D.TYPE_DOUBLE, False),
    ("obstacle_distances", 14, _D.TYPE_DOUBLE, True),
    ("self_distance", 15, _D.TYPE_DOUBLE, False),
)


def _file_descriptor() -> descriptor_pb2.FileDescriptorProto:
    fdp = descriptor_pb2.FileDescriptorProto(
        name="baornn/step.proto", package="baornn", syntax="proto2"
    )
    msg = fdp.message_type.add(name="Step")
    for name, number, ftype, repeated in STEP_FIELDS:
        field = msg.field.add(name=name, number=number, type=ftype)
        if repeated:
            field.label = _D.LABEL_REPEATED
            field.options.packed = True
        else:
            field.label = _D.LABEL_OPTIONAL
    return fdp


def step_schema_data() -> bytes:
    """Return the serialized ``FileDescriptorSet`` of ``baornn.Step`` (MCAP schema data)."""
    fds = descriptor_pb2.FileDescriptorSet()
    fds.file.append(_file_descriptor())
    return fds.SerializeToString()


def step_message_class() -> Any:
    """Return the generated ``baornn.Step`` message class (a private descriptor pool)."""
    pool = descriptor_pool.DescriptorPool()
    pool.Add(_file_descriptor())
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(SCHEMA_NAME))


def encode_meta(values: Mapping[str, object]) -> dict[str, str]:
    """Return MCAP metadata (str -> str): strings as they are, other values as JSON.

    The key ``json_keys`` lists the JSON-encoded keys, so readers decode without guessing.
    """
    out: dict[str, str] = {}
    json_keys = []
    for key, value in values.items():
        if isinstance(value, str):
            out[key] = value
        else:
            out[key] = json.dumps(value, default=str)
            json_keys.append(key)
    out["json_keys"] = json.dumps(json_keys)
    return out


def varint(value: int) -> bytes:
    """Return the protobuf varint encoding of ``value`` (negative: 10-byte two's complement)."""
    if 0 <= value < 0x80:
        return _SMALL_VARINTS[value]
    if value < 0:
        value += 1 << 64
    out = bytearray()
    while value > 0x7F:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


_SMALL_VARINTS = [bytes((i,)) for i in range(0x80)]


class StepEncoder:
    """Encode ``baornn.Step`` messages for a fixed number of joints, links and obstacles.

    Everything after the ``step`` varint has a fixed layout for given ``(m, L, O)``, so
    it is one precompiled :class:`struct.Struct`; the constant tags are baked into
    the format as ``B`` arguments.

    Args:
        n_joints: m, length of ``q``.
        n_links: L, length of ``link_distances``.
        n_obstacles: O, length of ``obstacle_distances`` (0: the field is left out).

    """

    __slots__ = ("_len_l", "_len_o", "_len_q", "_pack", "n_joints", "n_links", "n_obstacles")

    def __init__(self, n_joints: int, n_links: int, n_obstacles: int = 0) -> None:
        self.n_joints = n_joints
        self.n_links = n_links
        self.n_obstacles = n_obstacles
        fmt_q, self._len_q = _packed_len(8 * n_joints)
        fmt_l, self._len_l = _packed_len(8 * n_links)
        fmt_o, self._len_o = _packed_len(8 * n_obstacles)
        obst = f"B{fmt_o}{n_obstacles}d" if n_obstacles else ""
        fmt = f"<Bd B{fmt_q}{n_joints}d BB3d BB3d Bd Bd B{fmt_l}{n_links}d Bd BB Bd Bd Bd {obst} Bd"
        self._pack = struct.Struct(fmt.replace(" ", "")).pack

    def encode(
        self,
        step: int,
        t: float,
        q: list[float],
        x_ref: list[float],
        x_ee: Sequence[float],
        error: float,
        min_distance: float,
        link_distances: list[float],
        objective: float,
        accepted: bool,
        antenna_length: float,
        step_size: float,
        compute_us: float,
        obstacle_distances: list[float] = (),  # type: ignore[assignment]
        self_distance: float = math.inf,
    ) -> bytes:
        """Return the wire bytes of one step (sequences as Python lists, for speed)."""
        if 0 <= step < 0x80:
            head = bytes((0x08, step))
        elif 0 <= step < 0x4000:
            head = bytes((0x08, (step & 0x7F) | 0x80, step >> 7))
        elif 0 <= step < 0x200000:  # up to 35 min at 1 kHz
            head = bytes((0x08, (step & 0x7F) | 0x80, ((step >> 7) & 0x7F) | 0x80, step >> 14))
        else:
            head = b"\x08" + varint(step)
        return head + self._pack(
            0x11, t,
            0x1A, self._len_q, *q,
            0x22, 24, *x_ref,
            0x2A, 24, *x_ee,
            0x31, error,
            0x39, min_distance,
            0x42, self._len_l, *link_distances,
            0x49, objective,
            0x50, 1 if accepted else 0,
            0x59, antenna_length,
            0x61, step_size,
            0x69, compute_us,
            *((0x72, self._len_o, *obstacle_distances) if self.n_obstacles else ()),
            0x79, self_distance,
        )  # fmt: skip


def _packed_len(nbytes: int) -> tuple[str, int]:
    """Return the struct code and value writing ``nbytes`` as a 1- or 2-byte varint."""
    if nbytes < 0x80:
        return "B", nbytes
    if nbytes < 0x4000:
        return "H", (nbytes & 0x7F) | 0x80 | ((nbytes >> 7) << 8)
    raise ValueError(f"packed field of {nbytes} bytes is too long for StepEncoder")


def _body_dtype(n_joints: int, n_links: int, n_obstacles: int) -> tuple[np.dtype, dict[str, int]]:
    """Return the packed dtype of a :class:`StepEncoder` body and its expected tag bytes."""
    lq = "u1" if 8 * n_joints < 0x80 else "<u2"
    ll = "u1" if 8 * n_links < 0x80 else "<u2"
    lo = "u1" if 8 * n_obstacles < 0x80 else "<u2"
    _, len_q = _packed_len(8 * n_joints)
    _, len_l = _packed_len(8 * n_links)
    _, len_o = _packed_len(8 * n_obstacles)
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
    for name, tag, kind in layout:
        fields.append((f"tag_{name}", "u1"))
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
    payloads: list[bytes], n_joints: int, n_links: int, n_obstacles: int
) -> dict[str, np.ndarray] | None:
    """Vectorised decode of payloads in exactly the :class:`StepEncoder` layout, else None."""
    dtype, tags = _body_dtype(n_joints, n_links, n_obstacles)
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
    names = [f for f, *_ in STEP_FIELDS[1:] if n_obstacles or f != "obstacle_distances"]
    cols = {name: np.ascontiguousarray(rows[name]) for name in names}
    if not n_obstacles:
        cols["obstacle_distances"] = np.zeros((n, 0))
    cols["accepted"] = cols["accepted"].astype(np.bool_)
    cols["step"] = step
    return cols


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
        (N, 3), ``link_distances`` (N, L), ``obstacle_distances`` (N, O);
        ``self_distance`` NaN where a message has none (a log from before the field).

    """
    fast = _decode_fixed(payloads, n_joints, n_links, n_obstacles) if payloads else None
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
    for j, name in enumerate(scalars):
        cols[name] = flat[:, j].copy()
    return cols
