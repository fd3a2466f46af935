"""The ``baornn`` command line: the only module that prints or exits.

Each command parses its options, calls one library function and renders the result.
Errors that baornn raises on purpose (:class:`~baornn_cli.errors.BaornnError`) are printed
as one line and exit with their code (2 for bad input); anything else is an internal error,
printed as one line too (``BAORNN_DEBUG=1`` shows the traceback).
"""

from __future__ import annotations

import json
import math
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console

from baornn_cli import __version__
from baornn_cli.errors import BaornnError, ConfigError
from baornn_cli.render import inspection_tables, summary_table

if TYPE_CHECKING:
    from baornn_cli.simulate import Experiment

app = typer.Typer(
    name="baornn",
    help="Batch experiments with the BAORNN tracking and obstacle-avoidance controller.",
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)
out_console = Console()
err_console = Console(stderr=True)

EXIT_INTERRUPTED = 130

UrdfOpt = Annotated[
    Path | None,
    typer.Option(
        "--urdf", help="Robot URDF (default: the shipped KUKA LBR iiwa 14).", dir_okay=False
    ),
]
SceneOpt = Annotated[
    Path | None,
    typer.Option(
        "--scene", help="Scene YAML of obstacles (default: the shipped scene).", dir_okay=False
    ),
]
EeOpt = Annotated[
    str | None,
    typer.Option("--ee-link", help="End-effector link (default: tip of the longest chain)."),
]
RunLogsArg = Annotated[
    list[Path],
    typer.Argument(metavar="RUN.mcap", help="Run logs (.mcap).", exists=True, dir_okay=False),
]
EngineOpt = Annotated[
    str | None,
    typer.Option(
        "--engine",
        metavar="coal|fcl",
        help="Geometry engine: coal (pinocchio + coal, default) or fcl (certified python-fcl).",
    ),
]
PkgOpt = Annotated[
    list[Path] | None,
    typer.Option(
        "--package-path",
        metavar="DIR",
        help="Directory searched for package:// meshes (repeatable).",
    ),
]


def _parse_floats(text: str, option: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.replace(",", " ").split())
    except ValueError:
        raise ConfigError(
            f"{option}: '{text}' is not a list of numbers (allowed: e.g. \"0,0.5,0,-1,0,1,0\")"
        ) from None
    if not values or not all(math.isfinite(v) for v in values):
        raise ConfigError(f"{option}: '{text}' must be finite numbers")
    return values


@app.command()
def run(
    traj: Annotated[
        str | None,
        typer.Option(
            "--traj", help="Trajectory file (YAML/CSV) or built-in name: circle, rectangle, ..."
        ),
    ] = None,
    lambda_: Annotated[
        float | None,
        typer.Option("--lambda", help="Penalty weight Lambda (0: no avoidance). Default 0.005."),
    ] = None,
    dmin: Annotated[
        float | None,
        typer.Option("--dmin", help="Minimum link-obstacle distance d_min [m]. Default 0.02."),
    ] = None,
    beta: Annotated[
        float | None, typer.Option("--beta", help="Penalty exponent beta. Default 1.")
    ] = None,
    c1: Annotated[
        float | None,
        typer.Option("--c1", help="Antenna gain c1: lambda_k = c1 sqrt(g_k). Default 0.002."),
    ] = None,
    c2: Annotated[
        float | None, typer.Option("--c2", help="Step ratio c2: delta_k = c2 lambda_k. Default 2.")
    ] = None,
    ts: Annotated[
        float | None, typer.Option("--ts", help="Sampling time Ts [s]. Default 0.001.")
    ] = None,
    seed: Annotated[int | None, typer.Option("--seed", help="Random seed. Default 0.")] = None,
    urdf: UrdfOpt = None,
    ee_link: EeOpt = None,
    scene: SceneOpt = None,
    package_path: PkgOpt = None,
    controller: Annotated[
        str | None,
        typer.Option(
            "--controller", help="Controller: baornn (default), jmpi, jmpi-nullspace, qp."
        ),
    ] = None,
    gain: Annotated[
        list[str] | None,
        typer.Option(
            "--gain",
            metavar="NAME=VALUE",
            help="Controller gain NAME=VALUE (baselines; repeatable).",
        ),
    ] = None,
    engine: EngineOpt = None,
    dmin_constraint: Annotated[
        bool | None,
        typer.Option(
            "--dmin-constraint/--no-dmin-constraint",
            help="Enforce d > d_min (off: collisions allowed and recorded, paper Fig. 3).",
            show_default=False,
        ),
    ] = None,
    q0: Annotated[
        str | None, typer.Option("--q0", help="Start joint positions, comma-separated [rad].")
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option("--duration", help="Run only the first S seconds of the path [s]."),
    ] = None,
    iterations: Annotated[
        int | None, typer.Option("--iterations", help="Search iterations per control step.")
    ] = None,
    antenna_from_tracking: Annotated[
        bool | None,
        typer.Option(
            "--antenna-from-tracking/--antenna-from-objective",
            help="Size the antennae from the tracking term only (no penalty ripple).",
            show_default=False,
        ),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="Output log (default runs/<traj>-lambda<L>-seed<S>.mcap).",
            dir_okay=False,
        ),
    ] = None,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config",
            help="Run YAML; every flag can be set there, flags override it.",
            exists=True,
            dir_okay=False,
        ),
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", help="Overwrite an existing output file.")
    ] = False,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="No progress bar or summary.")
    ] = False,
) -> None:
    """Run the controller along a path and record every step to a Foxglove-ready MCAP log."""
    from baornn_cli.config import load_run_config
    from baornn_cli.runner import default_output, record_run
    from baornn_cli.simulate import prepare

    overrides: dict[str, Any] = {
        "traj": traj,
        "lambda": lambda_,
        "dmin": dmin,
        "beta": beta,
        "c1": c1,
        "c2": c2,
        "ts": ts,
        "seed": seed,
        "urdf": urdf,
        "ee_link": ee_link,
        "scene": scene,
        "package_paths": package_path,
        "controller": controller,
        "gains": gain,
        "engine": engine,
        "dmin_constraint": dmin_constraint,
        "duration": duration,
        "iterations": iterations,
        "antenna_from_tracking": antenna_from_tracking,
        "out": out,
        "q0": _parse_floats(q0, "--q0") if q0 is not None else None,
    }
    cfg = load_run_config(config, overrides)  # flags not given (None) are ignored there
    exp = prepare(cfg)
    path = cfg.out if cfg.out is not None else default_output(exp)
    for line in exp.warnings:
        _warn(line)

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


@contextmanager
def _progress(exp: Experiment, enabled: bool) -> Iterator[Callable[[int, int], None] | None]:
    """A rich progress bar (sim time, steps/s, ETA) on stderr; yields its update callback."""
    if not enabled:
        yield None
        return
    from rich.progress import (
        BarColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    ts = exp.config.ts
    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("sim {task.fields[sim]:>6.2f} s"),
        TextColumn("{task.fields[rate]:>8,.0f} steps/s"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=err_console, transient=False) as bar:
        task = bar.add_task(exp.trajectory.name, total=len(exp.times), sim=0.0, rate=0.0)

        def update(done: int, total: int) -> None:
            elapsed = bar.tasks[task].elapsed or 0.0
            rate = done / elapsed if elapsed > 0 else 0.0
            bar.update(task, completed=done, sim=done * ts, rate=rate)

        yield update


@app.command()
def report(
    runs: RunLogsArg,
    fmt: Annotated[
        str, typer.Option("--format", "-f", help="Output: table, markdown, csv or json.")
    ] = "table",
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Write to FILE instead of stdout.")
    ] = None,
    settle_tol: Annotated[
        float, typer.Option("--settle-tol", help="Convergence band of the error [m].")
    ] = 0.003,
    group_by: Annotated[
        str | None,
        typer.Option(
            "--group-by", help="Summarise over runs: 'config' (all but seed) or a column."
        ),
    ] = None,
) -> None:
    """Tracking-error and clearance tables of one or more run logs (reads only the logs)."""
    from baornn_cli.report_render import render_report

    if not math.isfinite(settle_tol) or settle_tol <= 0:
        raise ConfigError(f"--settle-tol: {settle_tol} is out of range (allowed: finite > 0)")
    text = render_report(runs, fmt, settle_tol, group_by)  # plain text in every format
    text = text if text.endswith("\n") else text + "\n"
    if output is None:
        sys.stdout.write(text)
        return
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(text)
    err_console.print(f"wrote {output}")


@app.command()
def plot(
    runs: RunLogsArg,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="PNG file (default: next to the first log).")
    ] = None,
) -> None:
    """The paper's Figure 4/5 panels for a run; several runs overlay error and clearance."""
    from baornn_cli.plots import plot_runs

    path = plot_runs(runs, out)
    err_console.print(f"wrote {path}")


@app.command()
def repair(
    broken: Annotated[
        Path,
        typer.Argument(
            metavar="BROKEN.mcap",
            help="A torn run log (e.g. from a killed run).",
            exists=True,
            dir_okay=False,
        ),
    ],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Repaired log to write.", dir_okay=False)
    ],
    force: Annotated[
        bool, typer.Option("--force", help="Overwrite an existing output file.")
    ] = False,
) -> None:
    """Rewrite every complete record of a torn log into a valid, indexed MCAP file."""
    from baornn_cli.runlog import repair as repair_log

    steps = repair_log(broken, out, overwrite=force)
    err_console.print(f"recovered {steps} steps into {out}")


@contextmanager
def _sweep_progress(enabled: bool) -> Iterator[Callable[[int, int, str, str], None] | None]:
    """A rich progress bar of a sweep's runs on stderr; yields its update callback."""
    if not enabled:
        yield None
        return
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(
        TextColumn("[bold]sweep"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[last]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=err_console,
    ) as bar:
        task = bar.add_task("sweep", total=None, last="")

        def update(done: int, total: int, name: str, outcome: str) -> None:
            bar.update(task, completed=done, total=total, last=f"{outcome}: {name}")

        yield update


@app.command()
def sweep(
    sweep_file: Annotated[
        Path,
        typer.Argument(
            metavar="SWEEP.yaml",
            help="Sweep YAML (base, grid, seeds, out).",
            exists=True,
            dir_okay=False,
        ),
    ],
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            "-w",
            help="Local worker processes (default: number of cores; 0: in-process).",
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler", help="Dask scheduler address tcp://HOST:PORT (runs on that cluster)."
        ),
    ] = None,
    plot: Annotated[bool, typer.Option("--plot", help="Also draw <out>/tradeoff.png.")] = False,
    rerun: Annotated[
        bool, typer.Option("--rerun", help="Ignore complete MCAPs; run every point again.")
    ] = False,
    engine: EngineOpt = None,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="No progress bar or summary.")
    ] = False,
) -> None:
    """Run a parameter grid (x seeds) on a process pool or a Dask cluster; write results tables."""
    import polars as pl

    from baornn_cli.sweep import run_points
    from baornn_cli.sweep_plot import plot_tradeoff
    from baornn_cli.sweep_spec import expand, load_sweep

    spec = load_sweep(sweep_file, engine)  # a bad sweep file fails here, before any progress bar
    with _sweep_progress(not quiet) as progress:
        result = run_points(spec, expand(spec), workers, scheduler, progress, resume=not rerun)
    if plot:
        plot_tradeoff(result.results, result.spec.out / "tradeoff.png")
    if not quiet:
        out_console.print(
            f"{len(result.results)} runs ({result.ran} run, {result.resumed} reused, "
            f"{result.failed} failed) in {result.wall_s:.1f} s on {result.executor}; "
            f"tables in {result.spec.out.resolve()}"
        )
    if result.failed:
        for r in result.results.filter(pl.col("status") == "failed").iter_rows(named=True):
            err_console.print(f"failed: {r['run']}: {r['error']}", markup=False, highlight=False)


@app.command("write-report", hidden=True)
def write_report(
    kind: Annotated[str, typer.Argument(metavar="paper|compare", help="Which summary to write.")],
    out: Annotated[Path, typer.Argument(help="Markdown file to write.", dir_okay=False)],
    runs: RunLogsArg,
) -> None:
    """Write the paper-reproduction report or the controller comparison (used by make)."""
    if kind == "paper":
        from baornn_cli.paper import paper_report

        paper_report(runs, out)
    elif kind == "compare":
        from baornn_cli.compare import write_comparison

        write_comparison(runs, out)
    else:
        raise ConfigError(f"write-report: unknown kind {kind!r} (allowed: paper, compare)")
    err_console.print(f"wrote {out}")


@app.command()
def layout(
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write the layout JSON to FILE.")
    ] = None,
) -> None:
    """The Foxglove layout for run logs (import once: Layouts → Import from file)."""
    from baornn_cli.layout import LAYOUT_FILE

    text = LAYOUT_FILE.read_text()
    if out is None:
        sys.stdout.write(text)
        return
    out.write_text(text)
    err_console.print(f"wrote {out}")


@app.command()
def inspect(
    urdf: UrdfOpt = None,
    scene: SceneOpt = None,
    ee_link: EeOpt = None,
    package_path: PkgOpt = None,
    q: Annotated[
        str | None,
        typer.Option("--q", help="Joint positions, comma-separated [rad] (default: home)."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    geometry: Annotated[
        bool, typer.Option("--geometry", help="With --json: world-frame hull vertices.")
    ] = False,
    engine: EngineOpt = None,
) -> None:
    """Check a robot model and scene: joints, links, end effector and distances at q."""
    from baornn_cli.inspection import inspect_model

    info = inspect_model(
        urdf,
        scene,
        ee_link,
        tuple(package_path or ()),
        _parse_floats(q, "--q") if q is not None else None,
        geometry,
        _engine(engine),
    )
    if as_json:
        typer.echo(json.dumps(info))
        return
    for renderable in inspection_tables(info):
        out_console.print(renderable)


def _engine(name: str | None) -> str:
    from baornn_cli.config import ENGINES

    if name is None:
        return ENGINES[0]
    if name not in ENGINES:
        raise ConfigError(f"--engine: unknown {name!r} (allowed: {', '.join(ENGINES)})")
    return name


def _warn(message: str) -> None:
    # Like errors: plain stderr, one line, whatever --quiet says.
    sys.stderr.write(f"warning: {message}\n")


def _fail(message: str, code: int) -> None:
    # Plain stderr, never wrapped or markup-parsed: the message is one line as written.
    sys.stderr.write(f"error: {message}\n")
    sys.exit(code)


def main() -> None:
    """Console entry point: run the app, turning errors into one line and an exit code."""
    from typer.exceptions import TyperException

    try:
        rc = app(prog_name="baornn", standalone_mode=False)
    except BaornnError as exc:
        _fail(str(exc), exc.exit_code)
    except (KeyboardInterrupt, typer.Abort):
        _fail("interrupted", EXIT_INTERRUPTED)
    except TyperException as exc:  # usage errors: bad option, missing file, wrong type
        ctx = getattr(exc, "ctx", None)
        hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
        _fail(exc.format_message().replace("\n", " ") + hint, exc.exit_code)
    except Exception as exc:  # a bug: still one line for the user
        if os.environ.get("BAORNN_DEBUG"):
            raise
        _fail(
            f"internal error: {type(exc).__name__}: {exc} "
            "(please report it; BAORNN_DEBUG=1 shows the traceback)",
            1,
        )
    sys.exit(rc if isinstance(rc, int) else 0)


@app.callback(invoke_without_command=True)
def _root(
    ctx: typer.Context,
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
) -> None:
    if version:
        typer.echo(f"baornn {__version__}")
        raise typer.Exit(0)
    if ctx.invoked_subcommand is None:  # bare `baornn`: the help, not an error
        typer.echo(ctx.get_help())
        raise typer.Exit(0)
