"""Read a run log back (also a torn one) and repair torn files.

One reading mechanism for every reader of a run log: :func:`records` reads the file front
to back with the ``mcap`` non-seeking stream reader, so neither summary nor footer is needed:
a file cut at any byte (a SIGKILLed run, a full disk) yields every record before the tear,
then None. :func:`read_run` (the steps and metadata), :func:`repair` and
:func:`baornn_cli.runlog.frames.read_frames` (``/tf`` and the scene) all read through it.
The one exception is :func:`read_result`: a complete log's summary indexes its metadata, so
the result of a run just written is read without decompressing its messages.

Step messages are decoded with the generated ``baornn.Step`` class into preallocated numpy
columns (see :func:`baornn_cli.runlog.step_decode.decode_steps`), then one polars frame whose
columns are the fields of the ``baornn.Step`` descriptor (:func:`step_columns`), so a field
added to the schema appears as a column without a change here.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mcap.records import Attachment, Channel, Footer, McapRecord, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from baornn_cli.errors import OutputExistsError, RunLogError

if TYPE_CHECKING:  # polars costs ~0.1 s to import: only reading a run needs it
    import polars as pl
from baornn_cli.runlog.proto import (
    RESULT_META,
    RUN_META,
    STEP_TOPIC,
    encode_meta,
    step_message_class,
)
from baornn_cli.runlog.step_decode import decode_steps

MAGIC = b"\x89MCAP0\r\n"


@dataclass(frozen=True, slots=True)
class RunLog:
    """One run read back.

    Attributes:
        path: The file read.
        meta: Metadata ``baornn.run``, JSON values decoded (config, seed, joint_names, ...).
        result: Metadata ``baornn.result`` decoded, or None if the run never closed.
        status: ``"complete"``, ``"interrupted"``, ``"failed"`` or ``"truncated"``
            (file torn, or no result record).
        steps: One row per step; columns :func:`step_columns` (the ``baornn.Step``
            fields), vectors as ``List(Float64)``.

    """

    path: Path
    meta: dict[str, Any]
    result: dict[str, Any] | None
    status: str
    steps: pl.DataFrame


def decode_meta(values: dict[str, str]) -> dict[str, Any]:
    """Invert :func:`baornn_cli.runlog.proto.encode_meta`."""
    keys = set(json.loads(values.get("json_keys", "[]")))
    return {k: json.loads(v) if k in keys else v for k, v in values.items() if k != "json_keys"}


def records(path: Path | str) -> Iterator[McapRecord | None]:
    """Yield the records of the MCAP file ``path`` in file order, then None if it is torn.

    Torn means no footer: the stream ended (or failed to parse) before it. Chunks are
    decompressed and their records yielded one by one.

    Raises:
        RunLogError: Not an MCAP file, or it cannot be opened (one line naming it).

    """
    try:
        f = open(path, "rb")  # noqa: SIM115 (closed below; a generator holds it open)
    except OSError as exc:
        raise RunLogError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    with f:
        if f.read(len(MAGIC)) != MAGIC:
            raise RunLogError(f"{path}: not an MCAP file (allowed: a baornn run log .mcap)")
        f.seek(0)
        footer = False
        try:
            for record in StreamReader(f, emit_chunks=False).records:
                footer = isinstance(record, Footer)
                yield record
        except Exception:
            footer = False
        if not footer:
            yield None


def read_result(path: Path | str) -> dict[str, Any] | None:
    """Return the ``baornn.result`` metadata of the run log ``path`` (None if it has none).

    Read through the summary's metadata index of a complete log (~1 ms for a 50 s run,
    against ~0.5 s for :func:`read_run`); a log without a readable summary (torn) is read
    front to back, as :func:`read_run` reads it.

    Raises:
        RunLogError: As :func:`read_run`.
    """
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            if reader.get_summary() is not None:
                results = (m for m in reader.iter_metadata() if m.name == RESULT_META)
                return next((decode_meta(m.metadata) for m in results), None)
    except Exception:  # no readable summary: read the file front to back
        pass
    return read_run(path).result


def read_run(path: Path | str, also: Callable[[McapRecord], None] | None = None) -> RunLog:
    """Read the run log ``path``: metadata, result and every complete step.

    Args:
        path: The run log.
        also: Called with every record but the step messages, in file order: another reader
            of the same pass (the ROS 2 export reads ``/tf`` and the scene so).

    Raises:
        RunLogError: Not an MCAP file (or not readable), or neither a ``/baornn/step``
            channel nor ``baornn.run`` metadata in it (a run closed before its first step
            has only the latter: its table is empty).

    """
    path = Path(path)
    step_channels: set[int] = set()
    payloads: list[bytes] = []
    meta: dict[str, Any] | None = None
    result: dict[str, Any] | None = None
    torn = False
    for record in records(path):
        if record is None:
            torn = True
            continue
        if isinstance(record, Message) and record.channel_id in step_channels:
            payloads.append(record.data)
            continue
        if also is not None:
            also(record)
        if isinstance(record, Channel) and record.topic == STEP_TOPIC:
            step_channels.add(record.id)
        elif isinstance(record, Metadata):
            if record.name == RUN_META:
                meta = decode_meta(record.metadata)
            elif record.name == RESULT_META:
                result = decode_meta(record.metadata)
    if not step_channels and meta is None:
        raise RunLogError(f"{path}: {STEP_TOPIC}: no baornn step channel (not a baornn run log)")
    status = "truncated" if torn or result is None else str(result.get("status", "truncated"))
    return RunLog(path, meta or {}, result, status, steps_frame(payloads))


def step_columns() -> dict[str, pl.DataType]:
    """The step table's schema, from the ``baornn.Step`` descriptor: name -> polars type.

    Repeated fields are ``List(Float64)``; ``int64`` is ``Int64``, ``bool`` ``Boolean``,
    ``double`` ``Float64``.
    """
    import polars as pl
    from google.protobuf.descriptor import FieldDescriptor as F

    scalar = {F.TYPE_INT64: pl.Int64, F.TYPE_BOOL: pl.Boolean, F.TYPE_DOUBLE: pl.Float64}
    out: dict[str, pl.DataType] = {}
    for fd in step_message_class().DESCRIPTOR.fields:
        dtype = scalar.get(fd.type, pl.Float64)
        out[fd.name] = pl.List(dtype) if fd.is_repeated else dtype  # type: ignore[assignment]
    return out


def steps_frame(payloads: list[bytes]) -> pl.DataFrame:
    """Return the step table of serialized ``baornn.Step`` messages (log order).

    The columns are :func:`step_columns`. Those :func:`~baornn_cli.runlog.step_decode.decode_steps`
    returns come from its vectorised decoder; any other field of the descriptor is read
    from the parsed messages (None where a message leaves an optional field unset).
    """
    import polars as pl

    cls = step_message_class()
    if payloads:
        first = cls.FromString(payloads[0])
        n = (len(first.q), len(first.link_distances), len(first.obstacle_distances))
        tail = (first.HasField("arm_distance"), len(first.task_error))
        cols = decode_steps(payloads, *n, *tail)
    else:
        cols = decode_steps([], 0, 0)
    series = []
    messages: list[Any] | None = None
    for name, dtype in step_columns().items():
        col = cols.get(name)
        if col is None:  # a field decode_steps does not know: the generic path
            messages = messages or [cls.FromString(p) for p in payloads]
            if isinstance(dtype, pl.List):
                values: list[Any] = [list(getattr(m, name)) for m in messages]
            else:
                values = [getattr(m, name) if m.HasField(name) else None for m in messages]
            series.append(pl.Series(name, values, dtype=dtype))
        elif col.ndim == 2:
            s = pl.Series(name, col, dtype=pl.Array(pl.Float64, col.shape[1]))
            series.append(s.cast(dtype))
        else:
            series.append(pl.Series(name, col).cast(dtype))
    return pl.DataFrame(series)


def repair(src: Path | str, dst: Path | str, overwrite: bool = False) -> int:
    """Rewrite every complete record of a (torn) run log into a valid, indexed MCAP.

    Schemas, channels, metadata, attachments and messages are copied in order. If
    ``src`` has no ``baornn.result``, one with status ``"truncated"`` is added.

    Args:
        src: The torn file.
        dst: The repaired file (must not exist unless ``overwrite``).
        overwrite: Replace an existing ``dst``.

    Returns:
        The number of ``/baornn/step`` messages recovered.

    Raises:
        RunLogError: ``src`` is not an MCAP file.
        OutputExistsError: ``dst`` exists and not ``overwrite``.

    """
    src, dst = Path(src), Path(dst)
    if dst.exists() and not overwrite:
        raise OutputExistsError(f"{dst}: file exists (allowed: a new path, or --force)")
    schema_ids: dict[int, int] = {0: 0}
    channel_ids: dict[int, int] = {}
    step_channels: set[int] = set()
    steps, has_result = 0, False
    tmp = dst.with_name(dst.name + ".partial")
    with open(tmp, "wb") as f:
        writer = Writer(f, compression=CompressionType.ZSTD)
        writer.start()
        for record in records(src):
            if isinstance(record, Message):
                if record.channel_id not in channel_ids:
                    continue
                writer.add_message(channel_ids[record.channel_id], record.log_time,
                                   record.data, record.publish_time, record.sequence)  # fmt: skip
                steps += record.channel_id in step_channels
            elif isinstance(record, Schema):
                schema_ids[record.id] = writer.register_schema(
                    record.name, record.encoding, record.data
                )
            elif isinstance(record, Channel):
                channel_ids[record.id] = writer.register_channel(
                    record.topic, record.message_encoding,
                    schema_ids.get(record.schema_id, 0), record.metadata,
                )  # fmt: skip
                if record.topic == STEP_TOPIC:
                    step_channels.add(record.id)
            elif isinstance(record, Metadata):
                has_result |= record.name == RESULT_META
                writer.add_metadata(record.name, record.metadata)
            elif isinstance(record, Attachment):
                writer.add_attachment(record.create_time, record.log_time, record.name,
                                      record.media_type, record.data)  # fmt: skip
        if not has_result:
            writer.add_metadata(RESULT_META, encode_meta(
                {"status": "truncated", "steps": steps, "repaired_from": str(src)}
            ))  # fmt: skip
        writer.finish()
    tmp.replace(dst)
    return steps
