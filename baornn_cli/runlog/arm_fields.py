"""The step fields of runs of several robots or tasks (20–23 of ``baornn.Step``), hand-packed.

Appended after :class:`~baornn_cli.runlog.step_encode.StepEncoder`'s bytes, in field-number
order, so the message is still byte-identical to the official serializer's; a run of one
robot and task writes none of them.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

from baornn_cli.runlog.step_encode import varint

__all__ = ["encode_tail"]

_ARM = struct.Struct("<2sd")
_TAG_ARM, _TAG_REF, _TAG_EE, _TAG_ERR = (varint((n << 3) | t) for n, t in
                                         ((20, 1), (21, 2), (22, 2), (23, 2)))  # fmt: skip


def _packed(tag: bytes, values: Sequence[float] | np.ndarray) -> bytes:
    data = np.asarray(values, dtype="<f8").tobytes()
    return tag + varint(len(data)) + data


def encode_tail(
    arm_distance: float | None,
    tasks: tuple[Sequence[float], Sequence[float]] | None,
) -> bytes:
    """The wire bytes of fields 20–23.

    Args:
        arm_distance: The arm–arm minimum [m]; None: not written.
        tasks: Every task's reference and end effector, ``3 T`` floats each, task after
            task; None: not written. The per-task errors are computed from them.
    """
    out = b"" if arm_distance is None else _ARM.pack(_TAG_ARM, arm_distance)
    if tasks is not None:
        x_ref, x_ee = np.asarray(tasks[0], float), np.asarray(tasks[1], float)
        err = np.linalg.norm((x_ref - x_ee).reshape(-1, 3), axis=1)
        out += _packed(_TAG_REF, x_ref) + _packed(_TAG_EE, x_ee) + _packed(_TAG_ERR, err)
    return out
