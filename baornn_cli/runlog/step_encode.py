"""Hand-packed protobuf encoding of ``baornn.Step`` messages (:mod:`baornn_cli.runlog.proto`).

:class:`StepEncoder` writes every field of the schema in field-number order, so its bytes
equal the official serializer's for the ``proto2`` schema with explicit presence.
Why hand-packed: a reused generated message (fields assigned, ``q[:] = ...``,
``SerializeToString``) costs ~6 µs per step here, this encoder ~1 µs; see
:mod:`baornn_cli.runlog.writer` for the measurements.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence

import numpy as np

__all__ = ["StepEncoder", "check_float64", "orientation_fields", "packed_len", "varint"]


def varint(value: int) -> bytes:
    """Return the protobuf varint encoding of ``value`` (negative: 10-byte two's complement)."""
    if 0 <= value < 0x80:
        return _SMALL_VARINTS[value]
    if 0 < value < 0x4000:  # two bytes: the lengths of most live-scene fields
        return bytes(((value & 0x7F) | 0x80, value >> 7))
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
    it is one precompiled :class:`struct.Struct`; the constant tags are baked into the
    format as ``B`` arguments and the packed vectors are the arrays' own bytes (float64,
    little-endian: a packed ``double`` field is exactly that).

    Args:
        n_joints: m, length of ``q``.
        n_links: L, length of ``link_distances``.
        n_obstacles: O, length of ``obstacle_distances`` (0: the field is left out).

    """

    __slots__ = (
        "_len_l", "_len_o", "_len_q", "_pack", "_qdot_head", "n_joints", "n_links", "n_obstacles"
    )  # fmt: skip

    def __init__(self, n_joints: int, n_links: int, n_obstacles: int = 0) -> None:
        self.n_joints = n_joints
        self.n_links = n_links
        self.n_obstacles = n_obstacles
        fmt_q, self._len_q = packed_len(8 * n_joints)
        fmt_l, self._len_l = packed_len(8 * n_links)
        fmt_o, self._len_o = packed_len(8 * n_obstacles)
        obst = f"B{fmt_o}{8 * n_obstacles}s" if n_obstacles else ""
        fmt = (
            f"<Bd B{fmt_q}{8 * n_joints}s BB24s BB3d Bd Bd B{fmt_l}{8 * n_links}s Bd BB Bd Bd Bd "
            f"{obst} Bd"
        )
        self._pack = struct.Struct(fmt.replace(" ", "")).pack
        self._qdot_head = b"\x82\x01" + varint(8 * n_joints)  # field 16, packed doubles

    def qdot_field(self, qdot: np.ndarray) -> bytes:
        """Return field 16 (``qdot``, float64, shape (m,)): appended to :meth:`encode`'s bytes.

        The last field by number, so the message stays in the official serializer's order;
        written only with velocity limits on (:mod:`baornn_cli.runlog.proto`).
        """
        return self._qdot_head + qdot.tobytes()

    def encode(
        self,
        step: int,
        t: float,
        q: np.ndarray,
        x_ref: np.ndarray,
        x_ee: Sequence[float],
        error: float,
        min_distance: float,
        link_distances: np.ndarray,
        objective: float,
        accepted: bool,
        antenna_length: float,
        step_size: float,
        compute_us: float,
        obstacle_distances: np.ndarray | None = None,
        self_distance: float = math.inf,
    ) -> bytes:
        """Return the wire bytes of one step.

        ``q``, ``x_ref``, ``link_distances`` and ``obstacle_distances`` are float64 arrays
        (of the lengths given at construction; not checked here, see
        :func:`check_float64`); ``x_ee`` is three floats.
        """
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
            0x1A, self._len_q, q.tobytes(),
            0x22, 24, x_ref.tobytes(),
            0x2A, 24, *x_ee,
            0x31, error,
            0x39, min_distance,
            0x42, self._len_l, link_distances.tobytes(),
            0x49, objective,
            0x50, 1 if accepted else 0,
            0x59, antenna_length,
            0x61, step_size,
            0x69, compute_us,
            *((0x72, self._len_o, obstacle_distances.tobytes()) if self.n_obstacles else ()),  # type: ignore[union-attr]
            0x79, self_distance,
        )  # fmt: skip


_ORIENTATION = struct.Struct("<BBB4dBBB4dBBd").pack


def orientation_fields(
    ref_quat: Sequence[float], ee_quat: Sequence[float], orientation_error: float
) -> bytes:
    """The wire bytes of fields 17-19 (``x_ref_quat``, ``x_ee_quat``, ``orientation_error``).

    They follow a step's :meth:`StepEncoder.encode` bytes (field-number order), only in a
    run with an orientation task. Quaternions ``[x, y, z, w]``, the error in rad.
    """
    return _ORIENTATION(0x8A, 0x01, 32, *ref_quat, 0x92, 0x01, 32, *ee_quat, 0x99, 0x01,
                        orientation_error)  # fmt: skip


def check_float64(**arrays: np.ndarray) -> None:
    """Raise ``TypeError`` unless every array is float64 in this machine's (little) byte order.

    The encoder packs the arrays' bytes as they are; the recorder checks its first step.
    """
    for name, a in arrays.items():
        if not isinstance(a, np.ndarray) or a.dtype != np.dtype("<f8"):
            raise TypeError(f"{name}: expected a float64 array, got {type(a).__name__} "
                            f"{getattr(a, 'dtype', '')}".rstrip())  # fmt: skip


def packed_len(nbytes: int) -> tuple[str, int]:
    """Return the struct code and value writing ``nbytes`` as a 1- or 2-byte varint."""
    if nbytes < 0x80:
        return "B", nbytes
    if nbytes < 0x4000:
        return "H", (nbytes & 0x7F) | 0x80 | ((nbytes >> 7) << 8)
    raise ValueError(f"packed field of {nbytes} bytes is too long for StepEncoder")
