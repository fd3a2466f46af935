"""What one sweep worker does: run a point, or reuse its complete MCAP, and return its row.

:func:`execute_point` is the task every executor sends (local process or Dask worker);
it is importable on the workers as ``baornn_cli.sweep.worker.execute_point``, never
raises for a failed run, and computes every row from the run's MCAP file, so a reused
file and a fresh run give the same row.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from baornn_cli.errors import BaornnError, RunLogError
from baornn_cli.inputs.config import run_command
from baornn_cli.sweep.spec import SweepPoint
from baornn_cli.sweep.table import metric_row, param_row


def _jsonable(d: dict[str, Any]) -> Any:
    return json.loads(json.dumps(d))


def complete_log(point: SweepPoint) -> Any | None:
    """Return the run log of ``point`` if its MCAP is complete and has the same config."""
    if point.config is None or not point.out.is_file():
        return None
    from baornn_cli.runlog.reader import read_run

    try:
        log = read_run(point.out)
    except (RunLogError, OSError):
        return None
    if log.status != "complete":
        return None
    want = _jsonable(point.config.to_dict())
    have = log.meta.get("config")
    if not isinstance(have, dict):
        return None
    if _sans_out(have) != _sans_out(want):
        return None
    return log


def _sans_out(config: dict[str, Any]) -> dict[str, Any]:
    """A run's config without its output path (the same run may be written elsewhere)."""
    return {k: v for k, v in config.items() if k != "out"}


def _row_from_log(point: SweepPoint, log: Any, extra: Sequence[str]) -> dict[str, Any]:
    from baornn_cli.analysis.metrics import run_row

    result = log.result or {}
    wall = result.get("wall_s")
    row = {
        "index": point.index,
        **param_row(point, extra),
        **metric_row(run_row(log, point.name), float(wall) if wall is not None else None),
    }
    row["mcap"] = point.out.name
    row["error"] = result.get("error") if log.status != "complete" else None
    return row


def failed_row(point: SweepPoint, error: str, extra: Sequence[str]) -> dict[str, Any]:
    """Return the results row of a run that failed with ``error`` (one line)."""
    return {
        "index": point.index,
        **param_row(point, extra),
        "status": "failed",
        "error": " ".join(error.split()),
        "mcap": None,
    }


def execute_point(
    point: SweepPoint, extra: Sequence[str], resume: bool = True
) -> tuple[dict[str, Any], str]:
    """Run one sweep point (or reuse its complete MCAP) and return its row and outcome.

    This is what every worker (local process or Dask) runs; it never raises for a
    failed run: the row says ``status = "failed"`` and why.

    Args:
        point: The run.
        extra: Extra grid keys (results columns besides the report parameters).
        resume: Reuse a complete MCAP recorded with the same config.

    Returns:
        (row, outcome), outcome ``"resumed"``, ``"failed"`` or the file status.
    """
    if point.config is None:
        return failed_row(point, point.error or "invalid run config", extra), "failed"
    log = complete_log(point) if resume else None
    if log is not None:
        return _row_from_log(point, log, extra), "resumed"
    try:
        from baornn_cli.runlog.reader import read_run
        from baornn_cli.sim.loop import prepare
        from baornn_cli.sim.runner import record_run

        exp = prepare(point.config)
        point.out.unlink(missing_ok=True)  # a stale or incomplete log of this point: redo it
        # The equivalent single run (a sweep has no option to redo one of its points).
        record_run(exp, point.out, force=True, command_line=run_command(point.config))
        log = read_run(point.out)
    except BaornnError as exc:
        return failed_row(point, str(exc), extra), "failed"
    except Exception as exc:
        return failed_row(point, f"{type(exc).__name__}: {exc}", extra), "failed"
    row = _row_from_log(point, log, extra)
    return row, str(row["status"])
