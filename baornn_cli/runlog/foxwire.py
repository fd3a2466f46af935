"""Hand-packed protobuf wire encoding of the Foxglove messages the recorder writes.

``foxglove.FrameTransforms`` and ``foxglove.SceneUpdate`` are written as bytes on
raw foxglove-sdk channels whose schemas are the SDK's own (``get_schema()``:
the official FileDescriptorSets, so Foxglove and any protobuf reader decode them).
Why not the SDK's message objects: one ``FrameTransforms`` of 9 frames built from
Python objects costs ~20 µs, a mesh of 100k vertices as ``Point3`` objects
~100 ms; here the transforms cost ~4 µs (from translations and quaternions) and meshes are
one numpy pass.
Every sub-message we use is written in full (zeros included), which proto3
decoders accept; the decoded values are what the official encoder would give.

Meshes are ``TriangleListPrimitive`` (points + indices, in the link frame,
frame-locked to the link): no glTF, so no Y-up/Z-up conversion exists to get
wrong. The only convention is Foxglove's: Z-up, right-handed, metres.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Iterable, Sequence
from functools import lru_cache

import numpy as np

from baornn_cli.runlog.step_encode import varint

_F64 = struct.Struct("<d").pack
_VEC3 = struct.Struct("<BdBdBd").pack
_TF_BODY_FORMAT = "BBBdBdBdBBBdBdBdBd"  # a transform's translation and rotation fields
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
    return _varint_field(1, sec) + _varint_field(2, nsec)


@lru_cache(maxsize=256)  # a second's frames repeat their nanoseconds every second (50 at 50 Hz)
def _varint_field(field: int, value: int) -> bytes:
    return bytes(((field << 3),)) + varint(value)


@lru_cache(maxsize=2)  # a frame's /tf and live-scene entities share one stamp
def stamp(ns: int) -> bytes:
    """Return field 1 = ``timestamp(ns)``: the first field of a transform and of an entity."""
    return ld(1, timestamp(ns))


@lru_cache(maxsize=64)  # a handful of entities, written at every frame
def entity_ids(frame_id: str, entity_id: str) -> bytes:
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
    head, tail = line_parts(rgba, thickness, kind)
    return head + pts + tail


@lru_cache(maxsize=16)
def line_parts(rgba: tuple[float, ...], thickness: float,
               kind: int = LINE_STRIP) -> tuple[bytes, bytes]:  # fmt: skip
    """Return a ``LinePrimitive`` body's fields before and after its points (see :func:`line`)."""
    head = bytes((0x08, kind)) + _LINE_POSE + f64(3, thickness) + b"\x20\x01"
    return head, color(6, rgba)


def sphere(center: Sequence[float], diameter: float, rgba: tuple[float, ...]) -> bytes:
    """Return a ``SpherePrimitive`` body at ``center`` (world) of ``diameter`` [m]."""
    pose = ld(1, point3(1, center) + _ROTATION_IDENTITY)
    return pose + point3(2, (diameter, diameter, diameter)) + color(3, rgba)


def segment(a: Sequence[float], b: Sequence[float], rgba: tuple[float, ...], thickness: float,
            diameter: float) -> bytes:  # fmt: skip
    """Return a ``SceneEntity``'s fields for the segment ``a``-``b`` with a sphere at each end.

    The bytes of :func:`entity`'s ``spheres=[sphere(a, ...), sphere(b, ...)]`` and
    ``lines=[line(a and b, ...)]``: only the two points vary (packed once each).
    """
    va, vb = _VEC3(9, a[0], 17, a[1], 25, a[2]), _VEC3(9, b[0], 17, b[1], 25, b[2])
    s0, s1, l0, l1, l2 = _segment_parts(rgba, thickness, diameter)
    return b"".join((s0, va, s1, s0, vb, s1, l0, va, l1, vb, l2))


@lru_cache(maxsize=8)
def _segment_parts(rgba: tuple[float, ...], thickness: float, diameter: float) -> tuple[bytes, ...]:
    """The constant bytes around the points of :func:`segment`: split at two marker points."""
    a, b = (1.25, 2.5, 3.75), (4.25, 5.5, 6.75)
    va, vb = point3(5, a)[2:], point3(5, b)[2:]  # the points' 25-byte Vector3 bodies
    s0, s1 = ld(9, sphere(a, diameter, rgba)).split(va)
    l0, rest = ld(11, line(point3(5, a) + point3(5, b), rgba, thickness)).split(va)
    l1, l2 = rest.split(vb)
    return s0, s1, l0, l1, l2


def entity(ns: int, frame_id: str, entity_id: str, *, frame_locked: bool = False,
           lines: Iterable[bytes] = (), triangles: Iterable[bytes] = (),
           spheres: Iterable[bytes] = ()) -> bytes:  # fmt: skip
    """Return a ``SceneEntity`` body stamped ``ns``, lifetime 0 (stays until replaced)."""
    parts = [stamp(ns), entity_ids(frame_id, entity_id)]
    if frame_locked:
        parts.append(b"\x28\x01")
    parts += [ld(9, s) for s in spheres]
    parts += [ld(11, ln) for ln in lines]
    parts += [ld(12, tri) for tri in triangles]
    return b"".join(parts)


def scene_update(entities: Iterable[bytes]) -> bytes:
    """Return a ``SceneUpdate`` message of ``entities`` (bodies from :func:`entity`)."""
    return b"".join(ld(2, e) for e in entities)


class TfEncoder:
    """Encode ``foxglove.FrameTransforms`` for fixed frame names under one parent.

    Args:
        frame_names: Child frame of each row of ``poses``.
        parent: Parent frame of every transform.

    """

    __slots__ = ("_names", "_packs")

    def __init__(self, frame_names: Sequence[str], parent: str = "world") -> None:
        par = ld(2, parent.encode())
        self._names = [par + ld(3, n.encode()) for n in frame_names]
        self._packs: dict[int, Callable[..., bytes]] = {}  # by the stamp's length

    def encode(self, ns: int, transforms: np.ndarray) -> bytes:
        """Return one message stamped ``ns``: a transform per row of ``transforms``, (F, 7).

        A row is a frame's world translation [m] and unit quaternion: x, y, z, qx, qy, qz, qw.
        The message is one ``struct`` pack: for a given stamp length its layout is fixed.
        """
        ts = stamp(ns)
        pack = self._packs.get(len(ts))
        if pack is None:
            fmt = "".join(f"BB{len(ts)}s{len(n)}s" + _TF_BODY_FORMAT for n in self._names)
            pack = self._packs[len(ts)] = struct.Struct("<" + fmt).pack
        args: list[object] = []
        for names, (x, y, z, qx, qy, qz, qw) in zip(self._names, transforms.tolist(), strict=True):
            args += (
                0x0A, len(ts) + len(names) + 67, ts, names,  # transforms[i]: a 67-byte tail
                0x22, 27, 9, x, 17, y, 25, z, 0x2A, 36, 9, qx, 17, qy, 25, qz, 33, qw,
            )  # fmt: skip
        return pack(*args)
