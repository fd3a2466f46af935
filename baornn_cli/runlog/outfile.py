"""The run log's output file: stop at the first failed write, keep what was written.

Given a path, foxglove-sdk's MCAP writer reports a failed write (a full disk, a file-size
limit) on stderr as ``error logging message: McapError(...)``, once per message logged
after it, and goes on: a 20 s run on a full disk printed ~1,900 such lines, then failed
on close. Given a :class:`GuardedFile` instead (``foxglove.open_mcap`` takes any object
with ``write``, ``seek`` and ``flush``), the writer sees every write succeed: the first
``OSError`` is kept in :attr:`GuardedFile.error`, later writes are dropped, and the
recorder (:class:`baornn_cli.runlog.writer.Recorder`) checks ``error`` after each step and
ends the run with :class:`~baornn_cli.errors.LogWriteError`. The bytes written before the
failure stay on disk: a torn log that :func:`baornn_cli.runlog.reader.read_run` (and
``baornn report``) reads up to the tear.

Measured: the writer hands over whole chunks (about 250 ``write`` calls per 2 MB); a run
through this file object took 9.7 µs per step against 9.5 µs through the path (A/B of
30,000 steps with ``/tf`` every step, six runs each).
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

from baornn_cli.errors import LogWriteError, RunLogError

__all__ = ["GuardedFile", "write_failure"]


class GuardedFile:
    """A binary output file that keeps its first write error instead of raising it.

    Args:
        path: The file to create.
        overwrite: Replace an existing file; False fails if it exists.

    Attributes:
        path: The file.
        error: The first ``OSError`` of a write, or None.

    """

    __slots__ = ("_f", "error", "path")

    def __init__(self, path: Path, overwrite: bool) -> None:
        self.path = path
        self.error: OSError | None = None
        self._f = open(path, "wb" if overwrite else "xb", buffering=0)  # noqa: SIM115

    def write(self, data: bytes | bytearray | memoryview) -> int:
        """Write all of ``data``; after a failure, drop it (the position still advances)."""
        view = memoryview(data)
        if self.error is None:
            try:
                while view:
                    n = self._f.write(view)
                    if not n:  # no progress (never seen on a regular file): no endless loop
                        raise OSError(errno.EIO, "the write made no progress")
                    view = view[n:]
            except OSError as exc:  # ENOSPC, EFBIG, EIO: the first one is what the user sees
                self.error = exc
        if view:
            self._f.seek(len(view), os.SEEK_CUR)  # keeps the writer's offsets consistent
        return len(data)

    def seek(self, offset: int, whence: int = os.SEEK_SET) -> int:
        """Move the file position; return the new absolute position."""
        return self._f.seek(offset, whence)

    def tell(self) -> int:
        """The file position."""
        return self._f.tell()

    def flush(self) -> None:
        """Nothing to do: the file is unbuffered (every write went to the OS)."""

    def close(self) -> None:
        """Close the file (the writer must be closed first)."""
        self._f.close()


def write_failure(out: GuardedFile, steps: int) -> LogWriteError:
    """The one-line error of a run stopped by a failed write to ``out`` (already closed).

    Names the file, the cause and how many steps the file keeps, counted by reading it
    back as ``baornn report`` will.

    Args:
        out: The output file, with its ``error``.
        steps: Steps handed to the writer before the run stopped.

    """
    from baornn_cli.runlog.reader import read_run

    try:
        kept = read_run(out.path).steps.height
    except RunLogError:
        kept = 0
    exc = out.error
    cause = (exc.strerror or str(exc)) if exc is not None else "unknown error"
    return LogWriteError(
        f"{out.path}: cannot write the run log ({cause}); the run stopped after {steps} steps, "
        f"{kept} of them are in the log (baornn report reads it)"
    )
