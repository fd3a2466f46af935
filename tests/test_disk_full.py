"""A run whose log cannot be written (a full disk) stops at the first failed write."""

from __future__ import annotations

import errno
import json
import re
import resource
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import BAORNN, baornn

from baornn_cli.errors import LogWriteError
from baornn_cli.runlog import outfile
from baornn_cli.runlog.outfile import GuardedFile
from baornn_cli.runlog.reader import read_run
from baornn_cli.runlog.writer import Recorder, StaticScene

LIMIT = 1_500_000  # bytes: a 20 s circle logs ~4 MB, its inputs and scene ~0.2 MB


def _small_file_limit() -> None:
    """In the child: files may not grow beyond LIMIT, and a write past it fails with EFBIG
    (SIGXFSZ ignored) as on a full disk, without root or a tmpfs. Pipes are not limited."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, LIMIT))


def test_cli_run_on_a_full_disk_prints_one_line_and_keeps_the_steps(tmp_path: Path) -> None:
    """Exit 1 with one line naming the file, the cause and the steps kept (no McapError
    flood, no internal error); ``baornn report`` reads those steps."""
    out = tmp_path / "full.mcap"
    argv = [*BAORNN, "run", "--traj", "circle", "--duration", "20", "--quiet", "--out", str(out)]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=False,
                          preexec_fn=_small_file_limit)  # fmt: skip
    assert proc.returncode == 1, proc.stderr[-2000:]
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]
    line = lines[0]
    assert line.startswith(f"error: {out}: cannot write the run log (File too large)"), line
    counts = re.search(r"stopped after (\d+) steps, (\d+) of them are in the log", line)
    assert counts is not None and line.endswith("(baornn report reads it)"), line
    stopped, kept = int(counts[1]), int(counts[2])
    assert 0 < kept <= stopped < 20001
    assert out.stat().st_size <= LIMIT
    report = baornn("report", str(out), "--format", "json")
    assert report.returncode == 0, report.stderr
    (run,) = json.loads(report.stdout)["runs"]
    assert run["status"] == "truncated"
    steps = read_run(out).steps
    assert steps.height == kept and steps["step"].to_list() == list(range(kept))


class _FillsUp:
    """A raw file that accepts ``room`` bytes, then fails with ENOSPC (a full disk)."""

    def __init__(self, f: object, room: int) -> None:
        self._f, self.room, self.failures = f, room, 0

    def write(self, data: memoryview) -> int:
        if self.room <= 0:
            self.failures += 1
            raise OSError(errno.ENOSPC, "No space left on device")
        n = self._f.write(data[: self.room])  # a short write first, as the kernel does
        self.room -= n
        return n

    def __getattr__(self, name: str) -> object:
        return getattr(self._f, name)


def _step(rec: Recorder, k: int, rng: np.random.Generator) -> None:
    q = rng.normal(size=7)
    rec.write_step(k, k * 1e-3, q, q[:3], [0.0, 0.0, 0.0], 0.1, 0.2, rng.random(8), 1.0,
                   True, 1e-3, 1e-3, 10.0, transforms=np.tile(np.eye(1, 7, 6), (3, 1)))  # fmt: skip


def test_recorder_stops_at_the_first_failed_write(tmp_path: Path, monkeypatch) -> None:
    """The step that sees the failure raises LogWriteError; nothing is written after it; the
    message's step counts match the file read back."""
    fills: list[_FillsUp] = []

    def small_disk(path: Path, mode: str, buffering: int) -> _FillsUp:
        fills.append(_FillsUp(open(path, mode, buffering=buffering), room=400_000))  # noqa: SIM115
        return fills[-1]

    monkeypatch.setattr(outfile, "open", small_disk, raising=False)
    path = tmp_path / "r.mcap"
    rec = Recorder(path, {"ts": 1e-3}, StaticScene(("a", "b", "c")), flush_interval_s=0.0)
    rng = np.random.default_rng(0)
    with pytest.raises(LogWriteError) as info:
        for k in range(200_000):
            _step(rec, k, rng)
    assert fills[0].failures == 1  # the first failure ended the run: no second write tried
    msg = str(info.value)
    assert msg.startswith(f"{path}: cannot write the run log (No space left on device)")
    kept = read_run(path).steps.height
    assert msg.endswith(f"stopped after {k + 1} steps, {kept} of them are in the log "
                        "(baornn report reads it)")  # fmt: skip
    assert 0 < kept <= k + 1 and path.stat().st_size <= 400_000
    rec.close("complete")  # already closed: nothing more


def test_guarded_file_drops_writes_after_the_first_error(tmp_path: Path) -> None:
    g = GuardedFile(tmp_path / "g.bin", overwrite=False)
    g._f = _FillsUp(g._f, room=5)  # type: ignore[assignment]
    assert g.write(b"abc") == 3 and g.error is None
    assert g.write(b"defgh") == 5 and g.error is not None  # 2 bytes fit, then ENOSPC
    assert g.error.errno == errno.ENOSPC
    assert g.write(b"ij") == 2 and g.tell() == 10  # dropped, the position still advances
    g.close()
    assert (tmp_path / "g.bin").read_bytes() == b"abcde"
    with pytest.raises(FileExistsError):
        GuardedFile(tmp_path / "g.bin", overwrite=False)


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE semantics")
def test_a_log_that_fits_is_unchanged_by_the_guard(tmp_path: Path) -> None:
    """Under the same limit, a short run completes and its log is complete."""
    out = tmp_path / "ok.mcap"
    argv = [*BAORNN, "run", "--traj", "circle", "--duration", "0.5", "--quiet", "--out", str(out)]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=False,
                          preexec_fn=_small_file_limit)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert read_run(out).status == "complete"
