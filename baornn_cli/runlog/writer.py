"""Write a run log: one Foxglove-ready MCAP file per run (docs/method.md, "The run log").

Topics: ``/baornn/step`` (``baornn.Step``, every control step, see
:mod:`baornn_cli.runlog.proto`) and the scene topics ``/tf``, ``/baornn/scene`` (static,
sent once at start; ``static_period_s > 0`` re-sends it, at a full mesh copy per re-send:
several MB and a few ms for detailed meshes) and ``/baornn/scene/live`` (the end-effector
trail of ``trail_s`` and the closest-point segment), built by :mod:`baornn_cli.runlog.scene`.
``/tf`` and the live scene are written at ``frame_rate_hz`` of sim time; every
embedded ``timestamp`` equals the message ``log_time = t0_ns + step * ts``.

Writer choice, measured on this 2-core machine (``/tmp`` benchmarks in the report):
foxglove-sdk raw-bytes channel ``log`` ~1.1 µs per message, the pure-Python
``mcap.writer.Writer.add_message`` ~4.3 µs. foxglove-sdk logs custom protobuf
(a ``Channel`` with a ``Schema``), so every topic goes through it, in one private
``Context`` per recorder (no global state; several recorders per process work).
Message bytes are hand-packed (:mod:`~baornn_cli.runlog.step_encode`,
:mod:`~baornn_cli.runlog.foxwire`): ~1 µs per step message versus ~2.7 µs for a reused
generated message. Chunks are zstd level 1 (~10% faster than the default at ~5% larger
files), compressed by one zstd worker thread, in chunks of 4 MiB (:data:`CHUNK_SIZE`; a
chunk also closes at every flush, below). Measured side by side on the default circle
(4 interleaved runs of 30,000 steps each, one process): compression in the
loop's own thread cost ~1 µs per step more and raised the p99 by ~25 µs; with the worker but
the SDK's default 1 MiB chunks, the step after each 50 Hz frame ran ~14 µs slower and the
mean was ~1.5 µs higher than with 2-4 MiB chunks. The decoded messages are the same either
way. The end-effector trail is the bulk of the raw bytes (29 B per point per frame), hence a
2 s default window.

Never lose a run: every ``_FLUSH_CHECK`` steps the wall clock is read; after
``flush_interval_s`` the open chunk is closed and handed to the OS, so a SIGKILL
loses at most about that much. Only this module family touches foxglove, mcap
and protobuf types.
"""

from __future__ import annotations

import math
import mimetypes
import shlex
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import TracebackType

import foxglove
import numpy as np
from foxglove.mcap import MCAPCompression, MCAPWriteOptions
from foxglove.messages import FrameTransforms, SceneUpdate

from baornn_cli import __version__
from baornn_cli.errors import OutputExistsError
from baornn_cli.runlog.arm_fields import encode_tail
from baornn_cli.runlog.foxwire import TfEncoder
from baornn_cli.runlog.outfile import GuardedFile, write_failure
from baornn_cli.runlog.proto import (
    LIVE_TOPIC,
    RESULT_META,
    RUN_META,
    SCENE_TOPIC,
    SCHEMA_NAME,
    STEP_TOPIC,
    TF_TOPIC,
    encode_meta,
    step_schema_data,
)
from baornn_cli.runlog.scene import SceneEncoder, StaticScene
from baornn_cli.runlog.step_encode import StepEncoder, check_float64, orientation_fields

__all__ = ["T0_NS", "Recorder", "StaticScene"]  # StaticScene: from runlog.scene, its input

#: The ``/tf`` frame of the orientation reference (a run with an orientation task).
REFERENCE_FRAME = "reference"
T0_NS = 1_704_067_200_000_000_000  # 2024-01-01T00:00:00Z: fixed, so equal runs give equal logs
STATUSES = ("complete", "interrupted", "failed")
_FLUSH_CHECK = 64  # steps between wall-clock reads
CHUNK_SIZE = 4 << 20  # uncompressed bytes per MCAP chunk (see the module docstring)


class Recorder:
    """Stream one run to an MCAP file (context manager; see the module docstring).

    Args:
        path: Output ``.mcap``.
        run_meta: Goes into metadata ``baornn.run`` (config, seed, joint_names,
            link_names, ee_link, ...); ``version``, ``command_line``, ``t0_ns``,
            ``ts`` and ``frame_rate_hz`` are added.
        static: Frames, meshes, obstacles and reference path.
        attachments: Files stored whole in the log (URDF, trajectory, scene).
        frame_rate_hz: Rate of ``/tf`` and the live scene [Hz of sim time].
        flush_interval_s: Wall time between forced flushes [s].
        ts: Control period [s]; default ``run_meta["ts"]``.
        t0_ns: Log time of step 0 [ns since the epoch].
        trail_s: Length of the executed end-effector trail [s of sim time].
        static_period_s: Sim time between re-sends of the static scene [s]; 0: never.
        qdot_from: The start pose: write each step's joint velocity ``(q_k - q_{k-1}) / Ts``
            (field 16) from it on; None: no such field (velocity limits off).
        overwrite: Replace an existing file (the default: the caller, e.g. ``runner``,
            enforces ``--force``); False raises ``OutputExistsError`` instead.

    A failed write (a full disk) stops the run at the step that sees it: the log is closed
    with what was written and :meth:`write_step` raises ``LogWriteError``
    (:mod:`baornn_cli.runlog.outfile`).

    """

    def __init__(
        self,
        path: Path | str,
        run_meta: Mapping[str, object],
        static: StaticScene,
        attachments: Sequence[Path | str] = (),
        frame_rate_hz: float = 50.0,
        flush_interval_s: float = 1.0,
        *,
        ts: float | None = None,
        t0_ns: int = T0_NS,
        trail_s: float = 2.0,
        static_period_s: float = 0.0,
        qdot_from: np.ndarray | None = None,
        overwrite: bool = True,
    ) -> None:
        self.path = Path(path)
        if self.path.exists() and not overwrite:
            raise OutputExistsError(f"{self.path}: file exists (allowed: a new path, or --force)")
        ts = float(ts if ts is not None else run_meta["ts"])  # type: ignore[arg-type]
        if not ts > 0 or not frame_rate_hz > 0:
            raise ValueError(f"ts and frame_rate_hz must be > 0, got {ts}, {frame_rate_hz}")
        self.ts, self.t0_ns, self.frame_rate_hz = ts, int(t0_ns), float(frame_rate_hz)
        self._ts_ns = ts * 1e9
        self._frame_dt = 1.0 / frame_rate_hz
        self._next_frame = 0.0
        self._static_period = static_period_s
        self._next_static = static_period_s if static_period_s > 0 else math.inf
        self._flush_interval = flush_interval_s
        self._scene = SceneEncoder(static, round(trail_s * frame_rate_hz))
        self._encoder: StepEncoder | None = None
        # A run with an orientation task: the next step's fields 17-19, and the reference
        # frame for /tf (its quaternion; None: a position-only run writes no such frame).
        self._orientation_tail = b""
        self._reference_quat: Sequence[float] | None = None
        self._tf_reference = TfEncoder([REFERENCE_FRAME], static.parent_frame)
        self._q_prev = None if qdot_from is None else np.array(qdot_from, dtype=float)
        self._qdot_rest = b""  # field 16 of a step that did not move (all zeros), made once
        self.steps = 0
        self._closed = False
        self._wall0 = time.perf_counter()
        self._countdown = _FLUSH_CHECK
        self._next_flush = time.monotonic() + flush_interval_s

        self._ctx = foxglove.Context()
        opts = MCAPWriteOptions(
            compression=MCAPCompression.Zstd, compression_level=1, compression_threads=1,
            chunk_size=CHUNK_SIZE,
        )  # fmt: skip
        # A file object, not the path: the first failed write stops the run (runlog.outfile).
        self._out = GuardedFile(self.path, overwrite)
        self._writer = foxglove.open_mcap(self._out, context=self._ctx, writer_options=opts)
        self._log_step = self._channel(STEP_TOPIC, SCHEMA_NAME, step_schema_data())
        fs, ss = FrameTransforms.get_schema(), SceneUpdate.get_schema()
        self._log_tf = self._channel(TF_TOPIC, fs.name, fs.data)
        self._log_scene = self._channel(SCENE_TOPIC, ss.name, ss.data)
        self._log_live = self._channel(LIVE_TOPIC, ss.name, ss.data)

        meta = dict(run_meta)
        meta.setdefault("version", __version__)
        meta.setdefault("command_line", shlex.join(sys.argv))
        meta.update(t0_ns=self.t0_ns, ts=ts, frame_rate_hz=self.frame_rate_hz)
        self._writer.write_metadata(RUN_META, encode_meta(meta))
        for item in attachments:
            p = Path(item)
            self._writer.attach(
                log_time=self.t0_ns, create_time=self.t0_ns, name=p.name,
                media_type=mimetypes.guess_type(p.name)[0] or "application/octet-stream",
                data=p.read_bytes(),
            )  # fmt: skip
        self._write_static(self.t0_ns)
        self._writer.flush()
        if self._out.error is not None:
            self._stop()

    def _channel(self, topic: str, schema: str, data: bytes) -> Callable[[bytes, int], None]:
        """A protobuf channel's ``log(message, log_time)``.

        The SDK channel's own ``BaseChannel.log``: ``Channel.log`` only checks the message
        type on its way there (~1.5 µs a message, i.e. of the step message's 2.2 µs).
        """
        ch = foxglove.Channel(
            topic, schema=foxglove.Schema(name=schema, encoding="protobuf", data=data),
            message_encoding="protobuf", context=self._ctx,
        )  # fmt: skip
        log: Callable[[bytes, int], None] = ch.base.log
        return log

    def _write_static(self, ns: int) -> None:
        msg = self._scene.static_update(ns)
        if msg is not None:
            self._log_scene(msg, ns)

    def frame_due(self, t: float) -> bool:
        """Return whether a step at sim time ``t`` [s] writes ``/tf`` and the live scene."""
        return t >= self._next_frame - 1e-9

    def write_orientation(
        self, ref_quat: Sequence[float], ee_quat: Sequence[float], orientation_error: float
    ) -> None:
        """Give the next :meth:`write_step` its orientation fields (runs with an orientation).

        Args:
            ref_quat: The reference frame's orientation, unit quaternion ``[x, y, z, w]``.
            ee_quat: The end-effector frame's, likewise.
            orientation_error: The angle between them [rad].

        The reference frame also goes to ``/tf`` as frame ``reference`` (at ``x_ref``).
        """
        self._orientation_tail = orientation_fields(ref_quat, ee_quat, orientation_error)
        self._reference_quat = ref_quat

    def write_step(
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
        transforms: np.ndarray | None = None,
        closest: tuple[np.ndarray, np.ndarray] | None = None,
        obstacle_distances: np.ndarray | None = None,
        self_distance: float = math.inf,
        obstacle_transforms: np.ndarray | None = None,
        arm_distance: float | None = None,
        tasks: tuple[Sequence[float], Sequence[float]] | None = None,
    ) -> None:
        """Record control step ``step`` (state after the step) at sim time ``t`` [s].

        The vectors ``q``, ``x_ref``, ``link_distances`` and ``obstacle_distances`` are
        float64 arrays (packed as their bytes; the first step's are checked: ``TypeError``).

        Args:
            step: Step index k; ``log_time = t0_ns + k * ts``.
            t: Sim time [s].
            q: Joint values, shape (m,) [rad, m].
            x_ref: Reference point, shape (3,) [m].
            x_ee: End-effector point, shape (3,) [m].
            error: ``||x_ref - x_ee||`` [m].
            min_distance: Minimum robot-obstacle distance [m].
            link_distances: Per collision link, shape (L,) [m].
            objective: g after the step.
            accepted: Whether the step was accepted.
            antenna_length: lambda_k.
            step_size: delta_k.
            compute_us: Wall time of the control step [µs].
            transforms: World translation and unit quaternion of each of
                ``static.frame_names``, rows of (x, y, z, qx, qy, qz, qw), shape (F, 7)
                (``Engine.transforms``); needed only when :meth:`frame_due` (otherwise
                ignored). None skips the frame.
            closest: ``(p_robot, p_obstacle)`` world [m] of the closest pair, or None.
            obstacle_distances: Per obstacle, shape (O,) [m] (metadata ``obstacle_names``
                order); None: none logged.
            self_distance: Minimum over the self pairs [m]; +inf with self-collision off.
            obstacle_transforms: The same for ``static.moving_obstacles``, shape (M, 7),
                with ``transforms``; None writes no obstacle frame.
            arm_distance: The arm–arm minimum [m] of a run of several robots; None: not
                written (:mod:`baornn_cli.runlog.arm_fields`).
            tasks: Every task's reference and end effector (``3 T`` floats each) of a run
                of several tasks; None: not written.

        """
        enc = self._encoder
        if enc is None:  # the first step: the layout, and arrays the encoder can pack as bytes
            check_float64(q=q, x_ref=x_ref, link_distances=link_distances)
            if obstacle_distances is not None:
                check_float64(obstacle_distances=obstacle_distances)
            n_obst = 0 if obstacle_distances is None else len(obstacle_distances)
            enc = self._encoder = StepEncoder(len(q), len(link_distances), n_obst)
        ns = self.t0_ns + round(step * self._ts_ns)
        msg = enc.encode(step, t, q, x_ref, x_ee, error, min_distance, link_distances, objective,
                         accepted, antenna_length, step_size, compute_us, obstacle_distances,
                         self_distance)  # fmt: skip
        if self._q_prev is not None:
            msg += self._qdot(enc, q)
        if self._orientation_tail:
            msg += self._orientation_tail
            self._orientation_tail = b""
        if arm_distance is not None or tasks is not None:
            msg += encode_tail(arm_distance, tasks)
        self._log_step(msg, ns)
        self.steps += 1
        if transforms is not None and self.frame_due(t):
            self._write_frame(ns, t, transforms, x_ee, closest, min_distance, obstacle_transforms)
            if self._reference_quat is not None:
                pose = np.array([[*x_ref.tolist(), *self._reference_quat]])
                self._log_tf(self._tf_reference.encode(ns, pose), ns)
        self._countdown -= 1
        if self._countdown <= 0:
            self._countdown = _FLUSH_CHECK
            now = time.monotonic()
            if now >= self._next_flush:
                self._writer.flush()
                self._next_flush = now + self._flush_interval
        if self._out.error is not None:
            self._stop()

    def _qdot(self, enc: StepEncoder, q: np.ndarray) -> bytes:
        """Field 16 of this step: ``(q - q_prev) / Ts``; a step that did not move reuses zeros.

        ``q`` is the loop's array, never changed in place (a step that moves makes a new one),
        so identity says whether it moved (~3/4 of BAORNN's steps do not).
        """
        prev, self._q_prev = self._q_prev, q
        if q is prev:
            if not self._qdot_rest:
                self._qdot_rest = enc.qdot_field(np.zeros(len(q)))
            return self._qdot_rest
        return enc.qdot_field((q - prev) / self.ts)

    def _stop(self) -> None:
        """Close the log after a failed write and raise the one-line ``LogWriteError``."""
        self.close("failed", {"error": f"write failed: {self._out.error}"})
        raise write_failure(self._out, self.steps)

    def _write_frame(self, ns: int, t: float, transforms: np.ndarray, x_ee: Sequence[float],
                     closest: tuple[np.ndarray, np.ndarray] | None, d: float,
                     obstacle_transforms: np.ndarray | None = None) -> None:  # fmt: skip
        self._next_frame = (int(t * self.frame_rate_hz + 1e-6) + 1) * self._frame_dt
        self._log_tf(self._scene.transforms(ns, transforms, obstacle_transforms), ns)
        self._log_live(self._scene.live(ns, x_ee, closest, d), ns)
        if t >= self._next_static - 1e-9:
            self._next_static += self._static_period
            self._write_static(ns)

    def close(self, status: str, result: Mapping[str, object] | None = None) -> None:
        """Write metadata ``baornn.result`` and the summary; later calls do nothing.

        Args:
            status: ``"complete"``, ``"interrupted"`` or ``"failed"``.
            result: Extra result fields (JSON-able), merged after ``status``,
                ``steps`` and ``wall_time_s``.

        Raises:
            LogWriteError: A write failed (unless ``status`` is ``"failed"``: the caller is
                already raising); the file keeps what was written before it.

        """
        if self._closed:
            return
        if status not in STATUSES:
            raise ValueError(f"status {status!r} (allowed: {', '.join(STATUSES)})")
        self._closed = True
        values: dict[str, object] = {
            "status": status, "steps": self.steps,
            "wall_time_s": time.perf_counter() - self._wall0,
        }  # fmt: skip
        values.update(result or {})
        self._writer.write_metadata(RESULT_META, encode_meta(values))
        self._writer.close()
        self._out.close()
        if self._out.error is not None and status != "failed":  # the last chunk or the summary
            raise write_failure(self._out, self.steps)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:  # fmt: skip
        if exc_type is None:
            self.close("complete")
        elif issubclass(exc_type, KeyboardInterrupt):
            self.close("interrupted")
        else:
            self.close("failed", {"error": f"{exc_type.__name__}: {exc}"})
