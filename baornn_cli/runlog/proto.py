"""The ``baornn.Step`` protobuf schema, the run log's topic and metadata names.

The schema is built programmatically (``descriptor_pb2`` + ``message_factory``), so
installing baornn needs no ``protoc``; the serialized ``FileDescriptorSet`` is what
goes into the MCAP schema record, so any protobuf reader decodes the file alone.

The file is ``proto2`` with every scalar ``optional`` and every repeated field
``[packed = true]``: with explicit presence the official serializer writes a field
whenever it is set, zeros included, so the hand-packed encoder
(:class:`~baornn_cli.runlog.step_encode.StepEncoder`, which always writes every field)
yields byte-identical wire data to ``Step(...).SerializeToString()``; its vectorised
decoder is :func:`baornn_cli.runlog.step_decode.decode_steps`.
Fields in wire order::

    1 step int64            6 error double          11 antenna_length double
    2 t double [s]          7 min_distance double   12 step_size double
    3 q packed double       8 link_distances packed 13 compute_us double
    4 x_ref packed (3)      9 objective double      14 obstacle_distances packed (O)
    5 x_ee packed (3)      10 accepted bool         15 self_distance double
                                                    16 qdot packed (m) [rad/s]
                                                    17 x_ref_quat packed (4)
                                                    18 x_ee_quat packed (4)
                                                    19 orientation_error double

``obstacle_distances`` holds one distance per obstacle (the minimum over the links and the
obstacle's convex parts, in the order of the run metadata's ``obstacle_names``; absent, as
the official serializer leaves an empty packed field, when the scene has no obstacles).
``self_distance`` is the minimum over the self-collision pairs, **+inf when self-collision
is off** (the minimum over no pairs). Logs written before these fields decode with an empty
``obstacle_distances`` and a NaN ``self_distance``. ``qdot`` is the executed joint velocity
``(q_k - q_{k-1}) / Ts`` (``q_{-1}``: the start pose), written only with velocity limits on
(absent, so the log is the paper setting's to the bit, with ``--no-velocity-limits``).

``x_ref_quat`` and ``x_ee_quat`` are the reference's and the end-effector frame's orientation
as unit quaternions ``[x, y, z, w]`` (world frame) and ``orientation_error`` the angle between
them [rad] (for an ``axis`` target: between the axes; the reference frame is then the end
effector's turned the least onto the target). All three are written only by a run whose
trajectory has an orientation; position-only logs have none of them.

Runs of several robots or tasks add, after these (absent otherwise)::

    20 arm_distance double [m]: the arm–arm minimum (runs of several robots)
    21 task_x_ref packed (3 T)   22 task_x_ee packed (3 T)   23 task_error packed (T)

the per-task fields of runs of several tasks, task after task (``x_ref``, ``x_ee`` are
then the first task's and ``error`` their sum, the objective's tracking term).

Only this module, the step codec (:mod:`~baornn_cli.runlog.step_encode`,
:mod:`~baornn_cli.runlog.step_decode`) and the recorder modules touch protobuf types.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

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
    ("qdot", 16, _D.TYPE_DOUBLE, True),
    ("x_ref_quat", 17, _D.TYPE_DOUBLE, True),
    ("x_ee_quat", 18, _D.TYPE_DOUBLE, True),
    ("orientation_error", 19, _D.TYPE_DOUBLE, False),
    ("arm_distance", 20, _D.TYPE_DOUBLE, False),
    ("task_x_ref", 21, _D.TYPE_DOUBLE, True),
    ("task_x_ee", 22, _D.TYPE_DOUBLE, True),
    ("task_error", 23, _D.TYPE_DOUBLE, True),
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
