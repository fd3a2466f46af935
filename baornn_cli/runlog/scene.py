"""The Foxglove scene of a run: the static scene and the ``/tf`` and live-scene messages.

What :class:`~baornn_cli.runlog.writer.Recorder` writes besides ``/baornn/step``:

- ``/tf`` (``foxglove.FrameTransforms``, every frame by its URDF name, parent "world", and
  each moving obstacle as frame ``obstacle/<name>``);
- ``/baornn/scene`` (``foxglove.SceneUpdate``, static): link meshes frame-locked to
  their links (``TriangleListPrimitive``, see :mod:`baornn_cli.runlog.foxwire` for why not
  glTF), obstacles (a moving one frame-locked to its ``obstacle/<name>`` frame, so it
  moves with ``/tf``), the reference path. Entities have lifetime 0 and persist until
  replaced; on a seek Foxglove backfills the last message of each topic, which is this one;
- ``/baornn/scene/live`` (``foxglove.SceneUpdate``): the executed end-effector path
  as a trailing window and the robot-obstacle closest-point segment.

:class:`SceneEncoder` builds those messages' bytes (hand-packed, :mod:`~baornn_cli.runlog.foxwire`);
the recorder decides when to write them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from baornn_cli.runlog import foxwire

__all__ = ["SceneEncoder", "StaticScene", "obstacle_frame"]

_LINK_RGBA, _OBSTACLE_RGBA = (0.95, 0.55, 0.1, 1.0), (0.45, 0.5, 0.6, 0.8)
_REF_RGBA, _PATH_RGBA = (0.2, 0.6, 1.0, 1.0), (0.1, 0.85, 0.3, 1.0)
_CLOSE_RGBA, _HIT_RGBA = (1.0, 0.85, 0.0, 1.0), (1.0, 0.1, 0.1, 1.0)


def obstacle_frame(name: str) -> str:
    """The ``/tf`` frame of moving obstacle ``name``."""
    return f"obstacle/{name}"


@dataclass(frozen=True, slots=True)
class StaticScene:
    """What the scene topics show besides the moving state.

    Attributes:
        frame_names: Child frame of each row of ``transforms`` passed to
            :meth:`Recorder.write_step` (URDF link names); parent is ``parent_frame``.
        link_meshes: ``(frame_name, vertices (V,3) in that frame [m], faces (F,3))``.
        obstacles: ``(name, vertices (V,3) [m], faces (F,3))``: vertices in the world
            frame, or for a name in ``moving_obstacles`` in that obstacle's own frame.
        reference_path: Sampled reference path, shape (N,3), world [m]; may be empty.
        other_paths: The other tasks' reference paths of a run of several, each (N, 3).
        parent_frame: Fixed frame of every transform.
        moving_obstacles: Obstacles that move: each has a frame ``obstacle/<name>`` whose
            poses (rows of ``obstacle_transforms`` of :meth:`Recorder.write_step`, this order)
            go to ``/tf`` with the links'.

    """

    frame_names: tuple[str, ...]
    link_meshes: Sequence[tuple[str, np.ndarray, np.ndarray]] = ()
    obstacles: Sequence[tuple[str, np.ndarray, np.ndarray]] = ()
    reference_path: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    parent_frame: str = "world"
    moving_obstacles: tuple[str, ...] = ()
    other_paths: tuple[np.ndarray, ...] = ()


class SceneEncoder:
    """Encode the scene topics' messages of one run (static meshes built once).

    Args:
        static: Frames, meshes, obstacles and reference path.
        trail_points: Length of the executed end-effector trail [frames].

    """

    def __init__(self, static: StaticScene, trail_points: int) -> None:
        # The trail: its last points' encoded bytes (a fixed-size window, 29 B a point); the
        # live entities' fields that never change are encoded once.
        self._trail, self._trail_bytes = b"", 29 * max(2, trail_points)
        parent = static.parent_frame
        self._path_ids = foxwire.entity_ids(parent, "ee_path")
        self._closest_ids = foxwire.entity_ids(parent, "closest")
        self._path_head, self._path_color = foxwire.line_parts(_PATH_RGBA, 3.0)
        self._tf = foxwire.TfEncoder(static.frame_names, static.parent_frame)
        self._tf_obstacles = foxwire.TfEncoder(
            [obstacle_frame(n) for n in static.moving_obstacles], static.parent_frame
        )
        self._static_meshes = self._static_entity_bodies(static)

    @staticmethod
    def _static_entity_bodies(static: StaticScene) -> list[tuple[str, str, bool, bytes]]:
        """Return (frame, id, frame_locked, entity fields after the header) once."""
        out = []
        for name, vertices, faces in static.link_meshes:
            tri = foxwire.ld(12, foxwire.triangle_list(vertices, faces, _LINK_RGBA))
            out.append((name, f"link/{name}", True, tri))
        moving = set(static.moving_obstacles)
        for name, vertices, faces in static.obstacles:
            tri = foxwire.ld(12, foxwire.triangle_list(vertices, faces, _OBSTACLE_RGBA))
            if name in moving:
                out.append((obstacle_frame(name), f"obstacle/{name}", True, tri))
            else:
                out.append((static.parent_frame, f"obstacle/{name}", False, tri))
        if len(static.reference_path):
            ref = foxwire.ld(11, foxwire.line(static.reference_path, _REF_RGBA, 2.0))
            out.append((static.parent_frame, "reference_path", False, ref))
        for k, path in enumerate(static.other_paths, start=2):
            ref = foxwire.ld(11, foxwire.line(path, _REF_RGBA, 2.0))
            out.append((static.parent_frame, f"reference_path/{k}", False, ref))
        return out

    def static_update(self, ns: int) -> bytes | None:
        """Return the static ``SceneUpdate`` stamped ``ns``, or None if the scene is empty."""
        if not self._static_meshes:
            return None
        entities = [
            foxwire.entity(ns, frame, eid, frame_locked=locked) + body
            for frame, eid, locked, body in self._static_meshes
        ]
        return foxwire.scene_update(entities)

    def transforms(self, ns: int, transforms: np.ndarray,
                   obstacle_transforms: np.ndarray | None) -> bytes:  # fmt: skip
        """Return the ``/tf`` message: the frames' transforms, then the moving obstacles'.

        Both as rows of translation and quaternion, (F, 7) and (M, 7) (see
        :class:`~baornn_cli.runlog.foxwire.TfEncoder`); ``obstacle_transforms`` may be None.
        """
        tf = self._tf.encode(ns, transforms)
        if obstacle_transforms is not None:  # one more repeated `transforms` entry per obstacle
            tf += self._tf_obstacles.encode(ns, obstacle_transforms)
        return tf

    def live(self, ns: int, x_ee: Sequence[float],
             closest: tuple[np.ndarray, np.ndarray] | None, d: float) -> bytes:  # fmt: skip
        """Return the live ``SceneUpdate``: the trail (``x_ee`` appended) and closest pair."""
        self._trail = (self._trail + foxwire.point3(5, x_ee))[-self._trail_bytes :]
        ts = foxwire.stamp(ns)
        path = self._path_head + self._trail + self._path_color
        msg = foxwire.ld(2, ts + self._path_ids + foxwire.ld(11, path))
        if closest is None:
            return msg
        rgba = _HIT_RGBA if d <= 0.0 else _CLOSE_RGBA
        pair = foxwire.segment(closest[0].tolist(), closest[1].tolist(), rgba, 2.0, 0.01)
        return msg + foxwire.ld(2, ts + self._closest_ids + pair)
