"""``baornn sweep``: a grid of run options x seeds, on a process pool or a Dask cluster."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import RenderableType
from rich.progress import Progress
from rich.text import Text

from baornn_cli.cli.common import err_console, out_console, shared_option, warn
from baornn_cli.cli.render import sweep_table
from baornn_cli.errors import BaornnError
from baornn_cli.sweep.spec import GRID_KEYS


class SweepProgress(Progress):
    """The sweep's progress bar, with the last finished run on a line of its own below it.

    The run name is never cut (a long one wraps) and the bar line keeps its count and ETA
    at any terminal width from 80 columns.
    """

    last: str = ""

    def get_renderables(self) -> Iterable[RenderableType]:
        """The bar, then ``outcome: run name`` of the last finished run."""
        yield self.make_tasks_table(self.tasks)
        if self.last:
            yield Text(self.last, overflow="fold")


def sweep_progress_bar(console: Any, auto_refresh: bool = True) -> SweepProgress:
    """The sweep's progress display on ``console`` (see :class:`SweepProgress`)."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return SweepProgress(
        TextColumn("[bold]sweep"),
        BarColumn(bar_width=None),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=console,
        auto_refresh=auto_refresh,
    )


@contextmanager
def _sweep_progress(enabled: bool) -> Iterator[Callable[[int, int, str, str], None] | None]:
    """A rich progress bar of a sweep's runs on stderr; yields its update callback."""
    if not enabled:
        yield None
        return
    with sweep_progress_bar(err_console) as bar:
        task = bar.add_task("sweep", total=None)

        def update(done: int, total: int, name: str, outcome: str) -> None:
            bar.last = f"last run: {name} ({outcome})"
            bar.update(task, completed=done, total=total)

        yield update


def sweep(
    sweep_file: Annotated[
        Path,
        typer.Argument(
            metavar="SWEEP.yaml",
            help="Sweep YAML: name, out, base, grid, seeds (see 'baornn sweep --help').",
            exists=True,
            dir_okay=False,
        ),
    ],
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            "-w",
            metavar="N",
            help="Local worker processes (0: in this process).",
            show_default="the number of cores",
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            metavar="tcp://HOST:PORT",
            help="Dask scheduler address: run on that cluster instead of locally.",
        ),
    ] = None,
    plot: Annotated[bool, typer.Option("--plot", help="Also draw <out>/tradeoff.png.")] = False,
    rerun: Annotated[
        bool,
        typer.Option("--rerun", help="Run every point again, even those with a complete log."),
    ] = False,
    engine: shared_option("engine", none="the sweep file's, else coal") = None,  # type: ignore[valid-type]
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="No progress bar or summary.")
    ] = False,
) -> None:
    """Run a grid of run options (x seeds) on a process pool or a Dask cluster.

    The sweep file has out (the output directory, relative to the file), base (run-file keys
    shared by every run), grid (run-file key -> list of values; every combination runs) and
    seeds (a count or a list). Ends with a table per grid cell (mean ± std over the complete
    seeds) and one line per failed run; exits 1 if any run failed (the tables are written
    all the same). A complete log of the same run is reused unless --rerun.
    """
    import polars as pl

    from baornn_cli.sweep.plot import plot_tradeoff, tradeoff_warnings
    from baornn_cli.sweep.pool import run_points
    from baornn_cli.sweep.spec import expand, ignored_warnings, load_sweep

    spec = load_sweep(sweep_file, engine)  # a bad sweep file fails here, before any progress bar
    for line in ignored_warnings(spec):
        warn(line)
    with _sweep_progress(not quiet) as progress:
        result = run_points(spec, expand(spec), workers, scheduler, progress, resume=not rerun)
    if plot:
        for line in tradeoff_warnings(result.results):
            warn(f"--plot: {line}")
        try:
            plot_tradeoff(result.results, result.spec.out / "tradeoff.png")
        except ValueError as exc:  # nothing complete to plot
            warn(f"--plot: {exc}")
    if not quiet:
        out_console.print(sweep_table(result.summary, tuple(result.spec.grid)))
        out_console.print(
            f"{len(result.results)} runs ({result.ran} run, {result.resumed} reused, "
            f"{result.failed} failed) in {result.wall_s:.1f} s on {result.executor}; "
            f"tables in {result.spec.out.resolve()}",
            markup=False,
            highlight=False,
            soft_wrap=True,
        )
    if result.failed:
        for r in result.results.filter(pl.col("status") == "failed").iter_rows(named=True):
            sys.stderr.write(f"failed: {r['run']}: {r['error']}\n")  # one line each, unwrapped
        raise BaornnError(
            f"{spec.path}: {result.failed} of {len(result.results)} runs failed (listed above; "
            f"also in {result.paths['results_csv']})"
        )


sweep.__doc__ = (sweep.__doc__ or "") + (
    f"\n\n    Grid keys: {', '.join(GRID_KEYS)} (the run options; see 'baornn run --help')."
)
