"""The obstacles of a run log as the plot draws them: named by the run metadata.

The run metadata lists the obstacles (``obstacle_names``, and ``moving_obstacles`` for those
that move); the recorder writes each as the scene entity ``obstacle/<name>``, a moving one in
its own frame ``obstacle/<name>`` whose poses are on ``/tf``. So an obstacle is found by its
name, never guessed from entity ids, and a moving one is placed at its first and last pose.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.analysis.steps import obstacle_names
from baornn_cli.runlog.frames import SCENE_SCHEMA, TF_SCHEMA, _pose, _triangles


@dataclass(frozen=True, slots=True)
class ObstacleShape:
    """One obstacle's surface in the world frame [m].

    Attributes:
        name: Obstacle name (metadata ``obstacle_names``).
        start: Triangles at the first logged pose, shape (K, 3, 3).
        end: Triangles at the last logged pose for a moving obstacle, else None.
        path: Origin of a moving obstacle at every ``/tf`` sample, shape (T, 3); else (0, 3).
    """

    name: str
    start: np.ndarray
    end: np.ndarray | None
    path: np.ndarray


def read_obstacles(path: Path, meta: Mapping[str, Any]) -> list[ObstacleShape] | None:
    """Read the obstacles named by ``meta`` from the log ``path`` (metadata order).

    Returns None when the metadata names no obstacles (logs of older versions: the caller
    falls back to :func:`baornn_cli.runlog.frames.read_frames`); an obstacle whose entity is
    not in the log is left out.
    """
    from mcap.records import Channel, Message, Schema
    from mcap_protobuf.decoder import DecoderFactory

    from baornn_cli.runlog.reader import records

    names = obstacle_names(meta)
    if names is None:
        return None
    moving = {f"obstacle/{n}" for n in meta.get("moving_obstacles") or []}
    wanted = {f"obstacle/{n}" for n in names}
    entities: dict[str, Any] = {}
    poses: dict[str, list[np.ndarray]] = {frame: [] for frame in moving}
    factory = DecoderFactory()
    schemas: dict[int, Schema] = {}
    decoders: dict[int, tuple[str, Any]] = {}  # channel id -> (schema name, decode)
    for record in records(path):  # None (a tear) ends the stream: keep what was read
        if isinstance(record, Message) and record.channel_id in decoders:
            kind, decode = decoders[record.channel_id]
            decoded = decode(record.data)
            if kind == SCENE_SCHEMA:
                for ent in decoded.entities:
                    if ent.id in wanted and ent.triangles:
                        entities.setdefault(ent.id, ent)
            else:
                for tf in decoded.transforms:
                    if tf.child_frame_id in poses:
                        poses[tf.child_frame_id].append(_pose(tf))
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            schema = schemas.get(record.schema_id)
            if schema is not None and schema.name in (TF_SCHEMA, SCENE_SCHEMA):
                if schema.name == TF_SCHEMA and not moving:
                    continue
                decode = factory.decoder_for(record.message_encoding, schema)
                if decode is not None:
                    decoders[record.id] = (schema.name, decode)
    out = []
    for name in names:
        ent = entities.get(f"obstacle/{name}")
        if ent is None:
            continue
        frame = ent.frame_id
        if frame in moving:
            seen = poses.get(frame) or []
            if not seen:
                continue  # never placed: nothing to draw it at
            path_xyz = np.array([T[:3, 3] for T in seen])
            out.append(
                ObstacleShape(name, _triangles(ent, seen[0]), _triangles(ent, seen[-1]), path_xyz)
            )
        else:
            out.append(ObstacleShape(name, _triangles(ent, np.eye(4)), None, np.zeros((0, 3))))
    return out
