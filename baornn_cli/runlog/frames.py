"""Read link-frame trajectories and obstacle geometry from a run log's Foxglove topics.

It reads ``/tf`` (``foxglove.FrameTransforms``) and the ``foxglove.SceneUpdate`` topic(s)
of a run MCAP through :func:`baornn_cli.runlog.reader.records`, the one reader of complete
and torn files, decodes them with the ``mcap_protobuf`` decoder of each channel's schema,
and returns plain numpy arrays, so plots never see mcap or protobuf types. Transforms may be
relative to any parent frame; they are composed to the world frame (the root of the tree).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mcap.records import Channel, Message, Metadata, Schema
from mcap_protobuf.decoder import DecoderFactory

from baornn_cli.runlog.proto import RUN_META
from baornn_cli.runlog.reader import decode_meta, records

TF_SCHEMA = "foxglove.FrameTransforms"
SCENE_SCHEMA = "foxglove.SceneUpdate"
_NOT_OBSTACLE = {"link", "robot", "reference", "ref", "path", "closest", "ee", "trail", "segment"}


@dataclass(frozen=True, slots=True)
class RunFrames:
    """Link-frame origins over time and the obstacles, in the world frame.

    Attributes:
        frame_names: Names of the frames with a transform, tuple of F.
        times: Sim time of each sample [s] (log time minus the first step's log time
            when ``t0_ns`` is given), shape (T,).
        positions: World position of each frame origin [m], shape (T, F, 3); NaN where
            a frame had no transform at that time.
        obstacle_triangles: Obstacle surfaces, world frame [m], shape (K, 3, 3).
        obstacle_names: Entity id of each obstacle triangle's owner, tuple of K.

    """

    frame_names: tuple[str, ...]
    times: np.ndarray
    positions: np.ndarray
    obstacle_triangles: np.ndarray
    obstacle_names: tuple[str, ...]


def _quat_to_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """Return the (3,3) rotation of a quaternion (normalised; identity if zero)."""
    n = x * x + y * y + z * z + w * w
    if n == 0.0:
        return np.eye(3)
    s = 2.0 / n
    return np.array(
        [
            [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
            [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
            [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)],
        ]
    )


def _pose(msg: Any) -> np.ndarray:
    """Return the (4,4) matrix of a foxglove Pose or FrameTransform (translation/position)."""
    T = np.eye(4)
    if msg is None:
        return T
    p = msg.translation if hasattr(msg, "translation") else msg.position
    r = msg.rotation if hasattr(msg, "rotation") else msg.orientation
    if r.ListFields():
        T[:3, :3] = _quat_to_matrix(r.x, r.y, r.z, r.w)
    T[:3, 3] = (p.x, p.y, p.z)
    return T


def _to_world(local: dict[str, tuple[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Compose child→(parent, T_parent_child) into world poses (root = unknown parent)."""
    out: dict[str, np.ndarray] = {}

    def resolve(name: str, depth: int = 0) -> np.ndarray:
        if name in out:
            return out[name]
        if name not in local or depth > 256:
            return np.eye(4)
        parent, T = local[name]
        out[name] = resolve(parent, depth + 1) @ T
        return out[name]

    for name in local:
        resolve(name)
    return out


def _triangles(entity: Any, T_world_frame: np.ndarray) -> np.ndarray:
    """Return an entity's triangle-list primitives as (K,3,3) world-frame triangles."""
    tris = []
    for prim in entity.triangles:
        pts = np.array([(p.x, p.y, p.z) for p in prim.points], dtype=float).reshape(-1, 3)
        idx = np.array(prim.indices, dtype=int) if len(prim.indices) else np.arange(len(pts))
        idx = idx[: idx.size - idx.size % 3]
        if pts.size == 0 or idx.size == 0:
            continue
        T = T_world_frame @ _pose(prim.pose if prim.HasField("pose") else None)
        w = pts @ T[:3, :3].T + T[:3, 3]
        tris.append(w[idx].reshape(-1, 3, 3))
    return np.concatenate(tris) if tris else np.zeros((0, 3, 3))


def read_frames(path: Path, t0_ns: int | None = None) -> RunFrames:
    """Read the frame trajectories and obstacle triangles of a run MCAP.

    Missing topics give empty arrays (T = 0 or K = 0), never an error, so a plot can
    fall back to the end-effector path. Obstacles are the SceneUpdate entities the
    recorder wrote for the run metadata's ``obstacles`` (id ``obstacle/<name>``, a moving
    one frame-locked to its ``/tf`` frame and placed at its last pose). A log without that
    metadata (not written by baornn) falls back to a guess: triangle-list entities in the
    world frame whose id contains "obstacle" if any, else all but those whose id names a
    link, path or marker.

    Args:
        path: The run log.
        t0_ns: Log time [ns] that maps to t = 0; None uses the first ``/tf`` message.

    Raises:
        RunLogError: If the file cannot be read as MCAP (see
            :func:`~baornn_cli.runlog.reader.records`).

    """
    stamps: list[int] = []
    samples: list[dict[str, np.ndarray]] = []
    local: dict[str, tuple[str, np.ndarray]] = {}
    entities: dict[str, Any] = {}
    factory = DecoderFactory()
    schemas: dict[int, Schema] = {}
    decoders: dict[int, tuple[str, Any]] = {}  # channel id -> (schema name, decode)
    obstacles: list[str] | None = None  # the run metadata's obstacle names
    for record in records(path):  # None (a tear) ends the stream: keep what was read
        if isinstance(record, Message):
            if record.channel_id not in decoders:
                continue
            kind, decode = decoders[record.channel_id]
            decoded = decode(record.data)
            if kind == TF_SCHEMA:
                for tf in decoded.transforms:
                    local[tf.child_frame_id] = (tf.parent_frame_id, _pose(tf))
                if stamps and stamps[-1] == record.log_time:
                    samples[-1] = _to_world(local)
                else:
                    stamps.append(record.log_time)
                    samples.append(_to_world(local))
            else:
                for d in decoded.deletions:
                    entities.pop(d.id, None)
                for ent in decoded.entities:
                    if ent.triangles:
                        entities.setdefault(ent.id, ent)
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Metadata) and record.name == RUN_META:
            listed = decode_meta(record.metadata).get("obstacles")
            obstacles = [str(n) for n in listed] if isinstance(listed, list) else None
        elif isinstance(record, Channel):
            schema = schemas.get(record.schema_id)
            if schema is not None and schema.name in (TF_SCHEMA, SCENE_SCHEMA):
                decode = factory.decoder_for(record.message_encoding, schema)
                if decode is not None:
                    decoders[record.id] = (schema.name, decode)
    order = np.argsort(np.array(stamps, dtype=np.int64), kind="stable")
    stamps, samples = [stamps[i] for i in order], [samples[i] for i in order]
    names = tuple(dict.fromkeys(n for s in samples for n in s))
    pos = np.full((len(samples), len(names), 3), np.nan)
    col = {n: i for i, n in enumerate(names)}
    for k, s in enumerate(samples):
        for n, T in s.items():
            pos[k, col[n]] = T[:3, 3]
    base = t0_ns if t0_ns is not None else (stamps[0] if stamps else 0)
    times = (np.array(stamps, dtype=np.int64) - base) * 1e-9
    last = samples[-1] if samples else {}
    chosen = _guess_obstacles(entities, col) if obstacles is None else {
        f"obstacle/{n}": entities[f"obstacle/{n}"] for n in obstacles if f"obstacle/{n}" in entities
    }  # fmt: skip
    tris, owners = [], []
    for eid, ent in chosen.items():
        tri = _triangles(ent, last.get(ent.frame_id, np.eye(4)))
        tris.append(tri)
        owners += [eid] * len(tri)
    return RunFrames(
        frame_names=names,
        times=times,
        positions=pos,
        obstacle_triangles=np.concatenate(tris) if tris else np.zeros((0, 3, 3)),
        obstacle_names=tuple(owners),
    )


def _guess_obstacles(entities: dict[str, Any], frames: dict[str, int]) -> dict[str, Any]:
    """The obstacles of a log without run metadata, guessed from entity ids and frames."""
    world = {
        eid: e
        for eid, e in entities.items()
        if e.frame_id not in frames or e.frame_id in ("world", "map", "")
    }
    named = {eid: e for eid, e in world.items() if "obstacle" in eid.lower()}
    return named or {
        eid: e
        for eid, e in world.items()
        if not set(re.split(r"[^a-z0-9]+", eid.lower())) & _NOT_OBSTACLE
    }
