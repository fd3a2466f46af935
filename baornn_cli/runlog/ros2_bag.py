"""Write a rosbag2 bag: one MCAP file (storage ``mcap``, serialization ``cdr``), metadata.yaml.

The directory is what ``ros2 bag record`` leaves. CDR comes from the ``mcap_ros2`` library
(``mcap-ros2-support``): each topic's encoder is the library's ``serialize_dynamic`` of the
type's full ``ros2msg`` definition (:func:`baornn_cli.runlog.ros2_msgs.full_text`), the very
function its ``Writer`` uses, so no byte of CDR is packed here.

What that ``Writer`` cannot express is done the plain way. It registers channels without
metadata, while rosbag2 keeps each topic's ``offered_qos_profiles`` (a YAML string) in its
channel's metadata, and that is what ``ros2 bag play`` offers late subscribers
(``/robot_description`` transient-local). So the MCAP file is written by the recorder's
writer, foxglove-sdk (profile ``ros2``, channels with metadata; ~1 µs a message against
~12 µs for ``mcap.writer.Writer.add_message``, which ``mcap_ros2.writer`` calls: 2.4 s of a
full circle's 205,000 messages). And it knows nothing of ``metadata.yaml``: that is written
here from the counts and times of the messages written (rosbag2 ``version: 8``: QoS enums as
numbers, which every reader from Humble on accepts). ``type_description_hash`` is left
empty, as rosbag2 leaves it for types it has no description of (a REP 2011 hash needs the
type's IDL description).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import foxglove
import yaml
from foxglove.mcap import MCAPCompression, MCAPWriteOptions
from mcap_ros2._dynamic import serialize_dynamic  # the encoder factory of mcap_ros2.writer

from baornn_cli.runlog.ros2_msgs import full_text, ros_type

__all__ = ["BagWriter", "qos_profile"]

METADATA_VERSION = 8
_INFINITE = {"sec": 9223372036, "nsec": 854775807}  # RMW_DURATION_INFINITE
# rmw enums: history KEEP_LAST 1; reliability RELIABLE 1; durability TRANSIENT_LOCAL 1,
# VOLATILE 2; liveliness AUTOMATIC 1.
_TRANSIENT_LOCAL, _VOLATILE = 1, 2


def qos_profile(latched: bool = False, depth: int = 10) -> str:
    """Return one offered QoS profile as rosbag2 stores it (a YAML list of one mapping).

    Args:
        latched: Transient-local durability (late subscribers get the last messages),
            depth 1; otherwise volatile with ``depth``.
        depth: History depth of a volatile topic.
    """
    profile = {
        "history": 1,
        "depth": 1 if latched else depth,
        "reliability": 1,
        "durability": _TRANSIENT_LOCAL if latched else _VOLATILE,
        "deadline": dict(_INFINITE),
        "lifespan": dict(_INFINITE),
        "liveliness": 1,
        "liveliness_lease_duration": dict(_INFINITE),
        "avoid_ros_namespace_conventions": False,
    }
    return yaml.safe_dump([profile], sort_keys=False)


@dataclass
class _Topic:
    name: str
    type: str
    qos: str
    encode: Callable[[Any], bytes]
    count: int = 0


class BagWriter:
    """Write one rosbag2 bag into the (existing, empty) directory ``bag_dir``.

    Args:
        bag_dir: The bag directory.
        file_name: The MCAP file's name in it (rosbag2's is ``<bag name>_0.mcap``).
        custom_data: Strings stored under ``custom_data`` in ``metadata.yaml``.

    """

    def __init__(
        self, bag_dir: Path, file_name: str, custom_data: dict[str, str] | None = None
    ) -> None:
        self.dir = Path(bag_dir)
        self.file_name = file_name
        self._ctx = foxglove.Context()
        opts = MCAPWriteOptions(
            compression=MCAPCompression.Zstd, compression_level=1, chunk_size=4 << 20,
            profile="ros2",
        )  # fmt: skip
        self._mcap = foxglove.open_mcap(
            self.dir / self.file_name, context=self._ctx, writer_options=opts
        )
        self._schemas: dict[str, tuple[foxglove.Schema, Callable[[Any], bytes]]] = {}
        self._topics: dict[str, _Topic] = {}
        self._t_min: int | None = None
        self._t_max: int | None = None
        self._custom = dict(custom_data or {})

    def topic(self, name: str, msg_type: str, latched: bool = False) -> Callable[[Any, int], None]:
        """Register topic ``name`` of ``msg_type`` (``package/Type``); return ``write(msg, ns)``.

        ``msg`` is a dict (or object) with the type's fields; ``ns`` its log time [ns].
        """
        if msg_type not in self._schemas:
            ros = ros_type(msg_type)
            text = full_text(msg_type)
            schema = foxglove.Schema(name=ros, encoding="ros2msg", data=text.encode())
            self._schemas[msg_type] = (schema, serialize_dynamic(ros, text)[ros])
        schema, encode = self._schemas[msg_type]
        qos = qos_profile(latched)
        channel = foxglove.Channel(
            name, schema=schema, message_encoding="cdr", context=self._ctx,
            metadata={"offered_qos_profiles": qos, "topic_type_hash": ""},
        )  # fmt: skip
        topic = self._topics[name] = _Topic(name, ros_type(msg_type), qos, encode)
        log = channel.base.log  # raw bytes, as the recorder logs them

        def write(msg: Any, ns: int) -> None:
            log(encode(msg), ns)
            topic.count += 1
            self._span(ns)

        return write

    def _span(self, ns: int) -> None:
        if self._t_min is None or ns < self._t_min:
            self._t_min = ns
        if self._t_max is None or ns > self._t_max:
            self._t_max = ns

    def counts(self) -> dict[str, int]:
        """Messages written so far, by topic."""
        return {t.name: t.count for t in self._topics.values()}

    def close(self) -> dict[str, Any]:
        """Finish the MCAP file and write ``metadata.yaml``; return its content."""
        self._mcap.close()
        start = self._t_min or 0
        duration = (self._t_max or 0) - start
        total = sum(t.count for t in self._topics.values())
        info = {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": total,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": t.name,
                        "type": t.type,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": t.qos,
                        "type_description_hash": "",
                    },
                    "message_count": t.count,
                }
                for t in self._topics.values()
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.file_name],
            "files": [
                {
                    "path": self.file_name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": total,
                }
            ],
            "custom_data": self._custom,
            "ros_distro": "jazzy",
        }
        text = yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False)
        (self.dir / "metadata.yaml").write_text(text)
        return info
