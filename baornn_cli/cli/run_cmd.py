"""``baornn run``: its options are the rows of the run-option table, plus a few of its own.

The signature of :func:`run` is built from
:data:`~baornn_cli.inputs.run_options.RUN_OPTIONS`; each option defaults to the run's
default (typer shows it), and only the flags given on the command line override a
``--config`` file (click reports where each value came from).
"""

from __future__ import annotations

import inspect
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from baornn_cli.cli.common import (
    EXIT_INTERRUPTED,
    err_console,
    out_console,
    param_name,
    run_parameter,
    warn,
)
from baornn_cli.cli.render import summary_table
from baornn_cli.control.plugins import installed
from baornn_cli.control.registry import CONTROLLERS
from baornn_cli.errors import InputError
from baornn_cli.inputs.resources import builtin_trajectories
from baornn_cli.inputs.run_options import RUN_OPTIONS

if TYPE_CHECKING:
    from baornn_cli.sim.loop import Experiment

_GIVEN = ("COMMANDLINE", "ENVIRONMENT")  # ParameterSource names (typer vendors its own click)


def _extra_help() -> dict[str, str]:
    """Help that lists names: trajectories, controllers, gains (from their own tables)."""
    plugins = installed()
    controllers = ", ".join(f"{n} ({e.summary})" for n, e in CONTROLLERS.items())
    if plugins:
        controllers += f"; installed plugins: {', '.join(plugins)}"
    gains = ", ".join(f"{n} ({', '.join(e.gain_names)})" for n, e in CONTROLLERS.items() if e.gains)
    own = [n for n, e in CONTROLLERS.items() if e.gains is None]
    return {
        "traj": f"Built-in: {', '.join(builtin_trajectories())}. "
        "[required unless --config sets traj]",
        "controller": f"Built-ins: {controllers}.",
        "gains": f"Names: {gains}; {', '.join(own)}: none, its parameters are options.",
    }


def check_writable(path: Path, where: str = "--out") -> None:
    """Raise a one-line InputError (exit 2) if a log cannot be written at ``path``.

    Creates the missing parent directories (as the run would) and a temporary file next
    to ``path``, so a read-only or special place (``/proc``) fails before the run starts.

    Args:
        path: The log to write.
        where: Prefix of the message: the flag or run-file key that set ``path``.
    """
    where = f"{where}: {path}"
    if path.is_dir():
        raise InputError(f"{where}: is a directory (allowed: a file path)")
    existing = next(p for p in path.parents if p.exists())
    if not existing.is_dir():
        raise InputError(f"{where}: cannot write there ({existing} is not a directory)")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise InputError(f"{where}: cannot create the directory {path.parent} ({why})") from None
    try:
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=".baornn-", suffix=".tmp"):
            pass
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise InputError(f"{where}: cannot write in {path.parent} ({why})") from None


def refuse_existing(path: Path, force: bool) -> None:
    """Raise OutputExistsError (exit 2) if ``path`` exists and not ``force``."""
    from baornn_cli.errors import OutputExistsError

    if path.exists() and not force:
        raise OutputExistsError(f"{path}: exists already (allowed: a new path, or --force)")


def run(
    ctx: typer.Context,
    config: Path | None,
    force: bool,
    quiet: bool,
    **options: Any,
) -> None:
    """Run the controller along a path and record every step to a Foxglove-ready MCAP log.

    Options are also run-file keys (--config FILE): the flag names with underscores
    (lambda, dmin, ee_link, gains, ...); flags given override the file. The log's path
    is in the summary; 'baornn report' and 'baornn plot' read it.
    """
    from baornn_cli.inputs.config import load_run_config
    from baornn_cli.sim.loop import prepare
    from baornn_cli.sim.runner import default_output, record_run

    overrides = {
        opt.key: options[param_name(opt)]
        for opt in RUN_OPTIONS
        if getattr(ctx.get_parameter_source(param_name(opt)), "name", None) in _GIVEN
    }
    cfg = load_run_config(config, overrides)
    if cfg.out is not None:  # before the model loads: a refused --out costs nothing
        refuse_existing(cfg.out, force)
    exp = prepare(cfg)  # first checks the controller and gains, naming the flag or file key
    path = cfg.out if cfg.out is not None else default_output(exp)
    refuse_existing(path, force)  # the default name is known only now; before any progress
    for line in exp.warnings:
        warn(line)
    check_writable(path, cfg.origin("out") if cfg.out is not None else "default output")

    stop = threading.Event()  # Ctrl-C / SIGTERM: the loop ends at the next step, log intact
    previous = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with _progress(exp, enabled=not quiet) as progress:
            result = record_run(exp, path, force=force, progress=progress, should_stop=stop.is_set)
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if not quiet:
        out_console.print(summary_table(exp, result, path))
    if result.status == "interrupted":
        err_console.print(f"interrupted after {result.steps} steps; the log is valid: {path}")
        raise typer.Exit(EXIT_INTERRUPTED)


def _signature() -> inspect.Signature:
    """``run``'s signature: the table's options, then --config, --force, --quiet."""
    extra = _extra_help()
    kw = inspect.Parameter.KEYWORD_ONLY
    params = [
        inspect.Parameter("ctx", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation=typer.Context)
    ]
    params += [run_parameter(opt, extra.get(opt.key, "")) for opt in RUN_OPTIONS]
    own = {
        "config": (
            Path | None,
            typer.Option(
                "--config",
                metavar="FILE",
                help="Run YAML file: keys are the flag names with underscores (traj, lambda, "
                "ee_link, gains, ...); relative paths are relative to it.",
                exists=True,
                dir_okay=False,
            ),
            None,
        ),
        "force": (bool, typer.Option("--force", help="Overwrite an existing output file."), False),
        "quiet": (bool, typer.Option("--quiet", "-q", help="No progress bar or summary."), False),
    }
    params += [
        inspect.Parameter(n, kw, default=d, annotation=Annotated[t, o])
        for n, (t, o, d) in own.items()
    ]
    return inspect.Signature(params)


run.__signature__ = _signature()  # type: ignore[attr-defined]
run.__annotations__ = {p.name: p.annotation for p in run.__signature__.parameters.values()}  # type: ignore[attr-defined]


def progress_columns() -> tuple[Any, ...]:
    """The run progress bar: name, bar, sim time, steps/s, elapsed, ETA."""
    from rich.progress import BarColumn, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    return (
        TextColumn("[bold]{task.description}"),
        BarColumn(bar_width=None),
        TextColumn("sim {task.fields[sim]:>6.2f} s"),
        TextColumn("{task.fields[rate]:>8,.0f} steps/s"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )


@contextmanager
def _progress(exp: Experiment, enabled: bool) -> Iterator[Callable[[int, int], None] | None]:
    """A rich progress bar (sim time, steps/s, ETA) on stderr; yields its update callback."""
    if not enabled:
        yield None
        return
    from rich.progress import Progress

    ts = exp.config.ts
    with Progress(*progress_columns(), console=err_console, transient=False) as bar:
        task = bar.add_task(exp.trajectory.name, total=len(exp.times), sim=0.0, rate=0.0)

        def update(done: int, total: int) -> None:
            elapsed = bar.tasks[task].elapsed or 0.0
            rate = done / elapsed if elapsed > 0 else 0.0
            bar.update(task, completed=done, sim=done * ts, rate=rate)

        yield update
