"""Parameter sweeps: many recorded runs on a local process pool or a Dask cluster.

:func:`run_sweep` reads a sweep file (see :mod:`baornn_cli.sweep.spec`), runs every
point, and writes into the sweep's ``out`` directory one MCAP per run plus
``results.parquet`` / ``results.csv`` (one row per run) and ``summary.parquet`` /
``summary.csv`` (mean, std and 95 % interval over seeds; see
:mod:`baornn_cli.sweep.table`).

**Resumable.** A run whose MCAP exists, is complete and was recorded with the same
config is not run again; its row is recomputed from the file. A missing, torn,
interrupted or failed file, or one with a different config, is run again
(overwritten). **Failures are rows.** Any exception in a run (bad grid value,
unreachable path, infeasible start, a crashed worker) gives a row with
``status = "failed"`` and ``error``; the other runs go on.

**Same sweep, same seeds ⇒ same table.** Each run is a pure function of its config
and seed and every row is computed from the run's file, so the results are identical
whichever executor runs them, except :data:`~baornn_cli.sweep.table.TIMING_COLUMNS`.

**Executors.**

- Local (default): a ``concurrent.futures.ProcessPoolExecutor`` of ``workers``
  processes (default: ``os.cpu_count()``), started with ``spawn``. ``workers=0`` runs
  everything in the calling process (debugging).
- Dask distributed (``scheduler="tcp://HOST:PORT"``): the points are submitted to an
  existing cluster with ``distributed.Client(scheduler)``. Each Dask worker runs
  ``baornn_cli.sweep.worker.execute_point``, so every worker needs baornn installed (same
  version) and the sweep's ``out`` directory at the same path on a shared filesystem:
  **workers write the MCAPs there, and return each run's results row to the client**,
  which writes the tables. Input files (URDF, scene, trajectory files) are read by the
  workers from their absolute paths, so they must be shared too. Start a cluster with::

      dask scheduler                       # prints: Scheduler at tcp://10.0.0.1:8786
      dask worker tcp://10.0.0.1:8786 --nworkers 8 --nthreads 1    # on each machine
      baornn sweep sweeps/lambda.yaml --scheduler tcp://10.0.0.1:8786

  Use ``--nthreads 1`` (one run per process: a run is single-threaded Python).
  Needs ``pip install "dask[distributed]"`` on the client and every worker.
"""

from __future__ import annotations

import multiprocessing
import os
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import polars as pl

from baornn_cli.errors import ConfigError
from baornn_cli.sweep.spec import SweepPoint, SweepSpec, expand, load_sweep
from baornn_cli.sweep.table import extra_keys, results_table, summarize, write_tables
from baornn_cli.sweep.worker import execute_point, failed_row

__all__ = ["CONNECT_TIMEOUT", "Progress", "SweepResult", "run_points", "run_sweep"]

CONNECT_TIMEOUT = "20s"
"""How long to wait for the Dask scheduler before giving up."""

Progress = Callable[[int, int, str, str], None]
"""``progress(done, total, run_name, outcome)``; outcome: ``"complete"`` (ran),
``"resumed"`` (complete file reused), ``"failed"`` or another file status."""


@dataclass(frozen=True, slots=True)
class SweepResult:
    """What a sweep did.

    Attributes:
        spec: The sweep file, parsed.
        results: One row per run, in expansion order (see ``sweep_table``).
        summary: One row per grid cell, statistics over seeds.
        paths: ``results_parquet``, ``results_csv``, ``summary_parquet``, ``summary_csv``.
        ran: Runs executed now.
        resumed: Runs whose complete MCAP was reused.
        failed: Runs recorded as failed.
        executor: ``"in-process"``, ``"process pool (N workers)"`` or ``"dask tcp://..."``.
        wall_s: Wall time of the whole sweep [s].
    """

    spec: SweepSpec
    results: pl.DataFrame
    summary: pl.DataFrame
    paths: dict[str, Path]
    ran: int
    resumed: int
    failed: int
    executor: str
    wall_s: float


def _local(
    points: Sequence[SweepPoint], extra: Sequence[str], workers: int, resume: bool
) -> Iterator[tuple[SweepPoint, tuple[dict[str, Any], str]]]:
    if workers == 0:
        for p in points:
            yield p, execute_point(p, extra, resume)
        return
    ctx = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
    try:
        futures: dict[Future[Any], SweepPoint] = {
            pool.submit(execute_point, p, extra, resume): p for p in points
        }
        for fut in as_completed(futures):
            p = futures[fut]
            try:
                yield p, fut.result()
            except Exception as exc:  # the worker process died (e.g. a crash in C code)
                yield p, (failed_row(p, f"worker: {type(exc).__name__}: {exc}", extra), "failed")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _dask(
    points: Sequence[SweepPoint], extra: Sequence[str], address: str, resume: bool
) -> Iterator[tuple[SweepPoint, tuple[dict[str, Any], str]]]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise ConfigError(
            f"--scheduler: {address}: needs Dask distributed "
            '(allowed: after pip install "dask[distributed]")'
        ) from None
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise ConfigError(
            f"--scheduler: cannot connect to {address}: {exc} "
            "(allowed: the address a running `dask scheduler` prints, tcp://HOST:PORT)"
        ) from None
    tag = uuid.uuid4().hex[:8]
    try:
        futures = client.map(
            execute_point,
            list(points),
            extra=list(extra),
            resume=resume,
            key=[f"baornn-{p.name}-{tag}" for p in points],
            pure=False,
        )
        by_key = {f.key: p for f, p in zip(futures, points, strict=True)}
        for fut in dask_completed(futures):
            p = by_key[fut.key]
            try:
                yield p, fut.result()
            except Exception as exc:  # KilledWorker, lost connection, ...
                yield p, (failed_row(p, f"dask: {type(exc).__name__}: {exc}", extra), "failed")
            fut.release()
    finally:
        client.close()


def run_points(
    spec: SweepSpec,
    points: Sequence[SweepPoint],
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
    resume: bool = True,
) -> SweepResult:
    """Run the given points of ``spec`` and write the tables (see :func:`run_sweep`)."""
    start = time.perf_counter()
    extra = extra_keys(spec)
    spec.out.mkdir(parents=True, exist_ok=True)
    if scheduler is not None:
        stream = _dask(points, extra, scheduler, resume)
        executor = f"dask {scheduler}"
    else:
        n = (os.cpu_count() or 1) if workers is None else workers
        if n < 0:
            raise ConfigError(f"--workers: {n} (allowed: ≥ 1, or 0 for in-process)")
        n = min(n, len(points)) if n > 0 else 0
        stream = _local(points, extra, n, resume)
        executor = "in-process" if n == 0 else f"process pool ({n} workers)"
    rows: list[dict[str, Any]] = []
    counts = {"ran": 0, "resumed": 0, "failed": 0}
    for done, (point, (row, outcome)) in enumerate(stream, start=1):
        rows.append(row)
        counts["resumed" if outcome == "resumed" else "ran"] += 1
        counts["failed"] += row.get("status") == "failed"
        if progress is not None:
            progress(done, len(points), point.name, outcome)
    results = results_table(rows, spec)
    summary = summarize(results)
    paths = write_tables(results, summary, spec.out)
    return SweepResult(
        spec,
        results,
        summary,
        paths,
        counts["ran"],
        counts["resumed"],
        counts["failed"],
        executor,
        time.perf_counter() - start,
    )


def run_sweep(
    path: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
    resume: bool = True,
) -> SweepResult:
    """Run every point of a sweep file and write its MCAPs and tables (body of ``baornn sweep``).

    Args:
        path: Sweep YAML file.
        workers: Local worker processes (default ``os.cpu_count()``; 0: in this process).
            Ignored with ``scheduler``.
        scheduler: Dask scheduler address ``tcp://HOST:PORT``; None runs locally.
        progress: Called once per finished run as ``progress(done, total, name, outcome)``.
        resume: Reuse complete MCAPs of the same config (False reruns everything).

    Raises:
        ConfigError: Bad sweep file, bad ``workers``, unreachable scheduler (one line).
    """
    spec = load_sweep(Path(path))
    return run_points(spec, expand(spec), workers, scheduler, progress, resume)
