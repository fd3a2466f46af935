"""Hand-packed protobuf wire encoding of the Foxglove messages the recorder writes.

``foxglove.FrameTransforms`` and ``foxglove.SceneUpdate`` are written as bytes on
raw foxglove-sdk channels whose schemas are the SDK's own (``get_schema()``:
the official FileDescriptorSets, so Foxglove and any protobuf reader decode them).
Why not the SDK's message objects: one ``FrameTransforms`` of 9 frames built from
Python objects costs ~20 µs, a mesh of 100k vertices as ``Point3`` objects
~100 ms; here the transforms cost ~9 µs and meshes are one numpy pass.
Every sub-message we use is written in full (zeros included), which proto3
decoders accept; the decoded values are what the official encoder would give.

Meshes are ``TriangleListPrimitive`` (points + indices, in the link frame,
frame-locked to the link): no glTF, so no Y-up/Z-up conversion exists to get
wrong. The only convention is Foxglove's: Z-up, right-handed, metres.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterable, Sequence
from functools import lru_cache

import numpy as np

from baornn_cli.runlog.step_encode import varint

_F64 = struct.Struct("<d").pack
_VEC3 = struct.Struct("<BdBdBd").pack
_TF_BODY = struct.Struct("<BBBdBdBdBBBdBdBdBd").pack  # translation + rotation fields
_POINT3 = np.dtype(
    [("tag", "u1"), ("len", "u1"), ("tx", "u1"), ("x", "<f8"), ("ty", "u1"), ("y", "<f8"),
     ("tz", "u1"), ("z", "<f8")]
)  # fmt: skip
LINE_STRIP, LINE_LOOP, LINE_LIST = 0, 1, 2


def ld(field: int, payload: bytes) -> bytes:
    """Return a length-delimited field: tag, varint length, payload."""
    n = len(payload)
    if field < 16 and n < 0x80:  # one-byte tag and length: most fields of a frame
        return bytes(((field << 3) | 2, n)) + payload
    return varint((field << 3) | 2) + varint(n) + payload


def f64(field: int, value: float) -> bytes:
    """Return a double field."""
    return bytes(((field << 3) | 1,)) + _F64(value)


def timestamp(ns: int) -> bytes:
    """Return a ``google.protobuf.Timestamp`` body for ``ns`` nanoseconds since the epoch."""
    sec, nsec = divmod(ns, 1_000_000_000)
    return b"\x08" + varint(sec) + b"\x10" + varint(nsec)


@lru_cache(maxsize=2)  # a frame's /tf and live-scene entities share one stamp
def stamp(ns: int) -> bytes:
    """Return field 1 = ``timestamp(ns)``: the first field of a transform and of an entity."""
    return ld(1, timestamp(ns))


@lru_cache(maxsize=64)  # a handful of entities, written at every frame
def _entity_ids(frame_id: str, entity_id: str) -> bytes:
    """Return a ``SceneEntity``'s fields 2 and 3: its frame and its id."""
    return ld(2, frame_id.encode()) + ld(3, entity_id.encode())


def points3(field: int, points: np.ndarray) -> bytes:
    """Return ``points`` (N,3) as a repeated ``Point3``/``Vector3`` field, vectorised."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    rec = np.empty(len(pts), _POINT3)
    rec["tag"], rec["len"], rec["tx"], rec["ty"], rec["tz"] = (field << 3) | 2, 27, 9, 17, 25
    rec["x"], rec["y"], rec["z"] = pts[:, 0], pts[:, 1], pts[:, 2]
    return rec.tobytes()


def point3(field: int, p: Sequence[float]) -> bytes:
    """Return one ``Point3``/``Vector3`` field."""
    return bytes(((field << 3) | 2, 27)) + _VEC3(9, p[0], 17, p[1], 25, p[2])


@lru_cache(maxsize=64)  # a handful of colours, written at every frame
def color(field: int, rgba: tuple[float, ...]) -> bytes:
    """Return a ``Color`` field (r, g, b, a in [0, 1])."""
    return ld(field, b"".join(f64(i + 1, c) for i, c in enumerate(rgba)))


_POSE_IDENTITY = ld(
    1, point3(1, (0.0, 0.0, 0.0)) + ld(2, f64(1, 0.0) + f64(2, 0.0) + f64(3, 0.0) + f64(4, 1.0))
)  # Pose field 1 of the primitives we use (explicit: a zero quaternion is not a rotation)
_LINE_POSE = b"\x12" + _POSE_IDENTITY[1:]  # the same Pose, as field 2 (a LinePrimitive's)
_ROTATION_IDENTITY = ld(2, f64(4, 1.0))  # Pose.orientation (x, y, z left at 0)


def triangle_list(vertices: np.ndarray, faces: np.ndarray, rgba: tuple[float, ...]) -> bytes:
    """Return a ``TriangleListPrimitive`` body: indexed mesh, identity pose."""
    idx = np.ascontiguousarray(faces, dtype="<u4").tobytes()
    return _POSE_IDENTITY + points3(2, vertices) + color(3, rgba) + ld(5, idx)


def line(points: np.ndarray | bytes, rgba: tuple[float, ...], thickness: float,
         kind: int = LINE_STRIP) -> bytes:  # fmt: skip
    """Return a ``LinePrimitive`` body; ``points`` (N,3) or pre-encoded field-5 Point3 bytes.

    ``thickness`` is in screen pixels (``scale_invariant`` true).
    """
    pts = points if isinstance(points, bytes) else points3(5, points)
    head = bytes((0x08, kind)) + _LINE_POSE + f64(3, thickness) + b"\x20\x01"
    return head + pts + color(6, rgba)


def sphere(center: Sequence[float], diameter: float, rgba: tuple[float, ...]) -> bytes:
    """Return a ``SpherePrimitive`` body at ``center`` (world) of ``diameter`` [m]."""
    pose = ld(1, point3(1, center) + _ROTATION_IDENTITY)
    return pose + point3(2, (diameter, diameter, diameter)) + color(3, rgba)


def entity(ns: int, frame_id: str, entity_id: str, *, frame_locked: bool = False,
           lines: Iterable[bytes] = (), triangles: Iterable[bytes] = (),
           spheres: Iterable[bytes] = ()) -> bytes:  # fmt: skip
    """Return a ``SceneEntity`` body stamped ``ns``, lifetime 0 (stays until replaced)."""
    parts = [stamp(ns), _entity_ids(frame_id, entity_id)]
    if frame_locked:
        parts.append(b"\x28\x01")
    parts += [ld(9, s) for s in spheres]
    parts += [ld(11, ln) for ln in lines]
    parts += [ld(12, tri) for tri in triangles]
    return b"".join(parts)


def scene_update(entities: Iterable[bytes]) -> bytes:
    """Return a ``SceneUpdate`` message of ``entities`` (bodies from :func:`entity`)."""
    return b"".join(ld(2, e) for e in entities)


def quaternion(m: Sequence[Sequence[float]]) -> tuple[float, float, float, float]:
    """Return the unit quaternion (x, y, z, w) of a transform's rotation (Shepperd).

    ``m``: the top three rows of a homogeneous transform (3x4, nested lists).
    """
    (m00, m01, m02, _), (m10, m11, m12, _), (m20, m21, m22, _) = m
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return ((m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s)
    if m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        return (0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    if m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        return ((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
    return ((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)


class TfEncoder:
    """Encode ``foxglove.FrameTransforms`` for fixed frame names under one parent.

    Args:
        frame_names: Child frame of each row of ``poses``.
        parent: Parent frame of every transform.

    """

    __slots__ = ("_names",)

    def __init__(self, frame_names: Sequence[str], parent: str = "world") -> None:
        par = ld(2, parent.encode())
        self._names = [par + ld(3, n.encode()) for n in frame_names]

    def encode(self, ns: int, poses: np.ndarray) -> bytes:
        """Return one message stamped ``ns`` from world poses ``poses`` (F,4,4)."""
        ts = stamp(ns)
        out = []
        for names, m in zip(self._names, poses[:, :3].tolist(), strict=True):  # rows 0-2
            qx, qy, qz, qw = quaternion(m)
            body = ts + names + _TF_BODY(
                0x22, 27, 9, m[0][3], 17, m[1][3], 25, m[2][3],
                0x2A, 36, 9, qx, 17, qy, 25, qz, 33, qw,
            )  # fmt: skip
            out.append(ld(1, body))
        return b"".join(out)
