"""What the ROS 2 export reads of a run log's Foxglove side: ``/tf``, the scene, attachments.

:class:`FoxgloveReader` takes the records of the pass that
:func:`baornn_cli.runlog.reader.read_run` makes (so a torn log yields what it holds up to the
tear). ``foxglove.FrameTransforms`` and ``foxglove.SceneUpdate`` are decoded with the
``mcap_protobuf`` decoder of each channel's schema and kept as plain tuples and numpy arrays,
transforms as logged (parent, child, translation, quaternion).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from mcap.records import Attachment, Channel, McapRecord, Message, Schema
from mcap_protobuf.decoder import DecoderFactory

from baornn_cli.runlog.frames import SCENE_SCHEMA, TF_SCHEMA
from baornn_cli.runlog.proto import LIVE_TOPIC

#: One transform as logged: parent, child, (x, y, z, qx, qy, qz, qw) [m, unit quaternion].
Transform = tuple[str, str, tuple[float, ...]]
IDENTITY = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)  # a pose: x, y, z, qx, qy, qz, qw


@dataclass(frozen=True, slots=True)
class Shape:
    """One primitive of a scene entity, in its frame.

    Attributes:
        entity: The entity id (``obstacle/rock``, ``link/link_3``, ``reference_path``).
        frame: The frame it is drawn in.
        kind: ``"triangles"`` (``points`` are triangle corners, 3 a triangle) or ``"line"``.
        points: Shape (N, 3) [m].
        rgba: Colour, 4 values in [0, 1].
        pose: Pose in ``frame``: x, y, z, qx, qy, qz, qw.

    """

    entity: str
    frame: str
    kind: str
    points: np.ndarray
    rgba: tuple[float, float, float, float]
    pose: tuple[float, ...] = IDENTITY


@dataclass(frozen=True, slots=True)
class FoxgloveSide:
    """The Foxglove topics and attachments of a run log.

    Attributes:
        tf: ``(log_time [ns], transforms)`` of each ``/tf`` message, log order.
        shapes: The static scene's primitives (first message of each entity).
        closest: ``(log_time [ns], p_robot, p_obstacle, frame)`` of each closest-point segment.
        attachments: ``name -> data`` of the attachments (input files).

    """

    tf: list[tuple[int, list[Transform]]] = field(default_factory=list)
    shapes: list[Shape] = field(default_factory=list)
    closest: list[tuple[int, np.ndarray, np.ndarray, str]] = field(default_factory=list)
    attachments: dict[str, bytes] = field(default_factory=dict)


def _pose(p: Any) -> tuple[float, ...]:
    o = p.orientation
    w = o.w if o.ListFields() else 1.0
    return (p.position.x, p.position.y, p.position.z, o.x, o.y, o.z, w)


def _rgba(c: Any) -> tuple[float, float, float, float]:
    return (c.r, c.g, c.b, c.a)


def _xyz(points: Any) -> np.ndarray:
    return np.array([(p.x, p.y, p.z) for p in points], dtype=float).reshape(-1, 3)


def _shapes(entity: Any) -> list[Shape]:
    out = []
    for prim in entity.triangles:
        pts = _xyz(prim.points)
        idx = np.array(prim.indices, dtype=int) if len(prim.indices) else np.arange(len(pts))
        idx = idx[: idx.size - idx.size % 3]
        pose = _pose(prim.pose) if prim.HasField("pose") else IDENTITY
        out.append(
            Shape(entity.id, entity.frame_id, "triangles", pts[idx], _rgba(prim.color), pose)
        )
    for ln in entity.lines:
        pose = _pose(ln.pose) if ln.HasField("pose") else IDENTITY
        out.append(
            Shape(entity.id, entity.frame_id, "line", _xyz(ln.points), _rgba(ln.color), pose)
        )
    return out


class FoxgloveReader:
    """Collects a :class:`FoxgloveSide` from a run log's records, fed one by one (file order).

    A callable, so :func:`baornn_cli.runlog.reader.read_run` can feed it in its own pass.
    """

    def __init__(self) -> None:
        self.side = FoxgloveSide()
        self._factory = DecoderFactory()
        self._schemas: dict[int, Schema] = {}
        self._decoders: dict[int, tuple[str, Any]] = {}  # channel id -> (kind, decode)
        self._seen: set[str] = set()

    def __call__(self, record: McapRecord) -> None:
        """Take one record of the log."""
        if isinstance(record, Message):
            if record.channel_id in self._decoders:
                kind, decode = self._decoders[record.channel_id]
                self._message(kind, record.log_time, decode(record.data))
        elif isinstance(record, Schema):
            self._schemas[record.id] = record
        elif isinstance(record, Channel):
            schema = self._schemas.get(record.schema_id)
            if schema is not None and schema.name in (TF_SCHEMA, SCENE_SCHEMA):
                decode = self._factory.decoder_for(record.message_encoding, schema)
                kind = "tf" if schema.name == TF_SCHEMA else "scene"
                self._decoders[record.id] = ("live" if record.topic == LIVE_TOPIC else kind, decode)
        elif isinstance(record, Attachment):
            self.side.attachments[record.name] = record.data

    def _message(self, kind: str, ns: int, msg: Any) -> None:
        side = self.side
        if kind == "tf":
            side.tf.append((ns, [(tf.parent_frame_id, tf.child_frame_id, _transform(tf))
                                 for tf in msg.transforms]))  # fmt: skip
        elif kind == "live":
            for ent in msg.entities:
                if ent.id == "closest" and ent.lines and len(ent.lines[0].points) >= 2:
                    a, b = _xyz(ent.lines[0].points[:2])
                    side.closest.append((ns, a, b, ent.frame_id))
        else:
            for ent in msg.entities:
                if ent.id not in self._seen:
                    self._seen.add(ent.id)
                    side.shapes.extend(_shapes(ent))


def _transform(tf: Any) -> tuple[float, ...]:
    t, r = tf.translation, tf.rotation
    w = r.w if r.ListFields() else 1.0  # an unset rotation is the identity, as Foxglove reads it
    return (t.x, t.y, t.z, r.x, r.y, r.z, w)
