"""The step fields of runs of several robots or tasks (20–23 of ``baornn.Step``), hand-packed.

Appended after :class:`~baornn_cli.runlog.step_encode.StepEncoder`'s bytes, in field-number
order, so the message is still byte-identical to the official serializer's; a run of one
robot and task writes none of them.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence

import numpy as np

from baornn_cli.runlog.step_encode import varint

__all__ = ["encode_tail"]

_ARM = struct.Struct("<2sd")
_TAG_ARM, _TAG_REF, _TAG_EE, _TAG_ERR = (varint((n << 3) | t) for n, t in
                                         ((20, 1), (21, 2), (22, 2), (23, 2)))  # fmt: skip


def _packed(tag: bytes, values: Sequence[float]) -> bytes:
    # struct, not numpy: the same little-endian doubles, a third of the time for 3 T floats.
    return tag + varint(8 * len(values)) + struct.pack(f"<{len(values)}d", *values)


def encode_tail(
    arm_distance: float | None,
    tasks: tuple[Sequence[float], Sequence[float]] | None,
) -> bytes:
    """The wire bytes of fields 20–23.

    Args:
        arm_distance: The arm–arm minimum [m]; None: not written.
        tasks: Every task's reference and end effector, ``3 T`` floats each, task after
            task; None: not written. The per-task errors are computed from them (as the
            objective's tracking terms are: ``math.dist``).
    """
    out = b"" if arm_distance is None else _ARM.pack(_TAG_ARM, arm_distance)
    if tasks is not None:
        x_ref, x_ee = (v.tolist() if isinstance(v, np.ndarray) else v for v in tasks)
        err = [math.dist(x_ref[i : i + 3], x_ee[i : i + 3]) for i in range(0, len(x_ee), 3)]
        out += _packed(_TAG_REF, x_ref) + _packed(_TAG_EE, x_ee) + _packed(_TAG_ERR, err)
    return out
