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
from baornn_cli.cli.render import inspection_tables, summary_table, sweep_table
from baornn_cli.control.registry import GAIN_NAMES
from baornn_cli.errors import BaornnError, ConfigError
from baornn_cli.inputs.config import CONTROLLERS, RUN_DEFAULTS
from baornn_cli.inputs.resources import builtin_trajectories

if TYPE_CHECKING:
    from baornn_cli.sim.loop import Experiment

app = typer.Typer(
    name="baornn",
    help="Batch experiments with the BAORNN tracking and obstacle-avoidance controller.\n\n"
    "Start with 'baornn run --traj circle --duration 10' (the log it writes is in its summary), "
    "then 'baornn report' or 'baornn plot' on that log; 'baornn COMMAND --help' shows a "
    "command's options and their defaults.",
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)
out_console = Console()
err_console = Console(stderr=True)

EXIT_INTERRUPTED = 130


def _default(key: str, none: str = "", true: str = "", false: str = "") -> str:
    """Return ``[default: X]`` for run-file key ``key``, X from config.py's dataclasses.

    Run options default to None in the signatures (so a flag not given leaves a --config
    value alone); the help shows the value the run takes instead. ``none``: what a None
    default means; ``true`` / ``false``: the flag a boolean default corresponds to.
    """
    value = RUN_DEFAULTS[key]
    if value is None:
        text = none
    elif isinstance(value, bool):
        text = true if value else false
    elif isinstance(value, float):
        text = f"{value:g}"
    else:
        text = str(value)
    return f"[default: {text}]"


def _gain_help() -> str:
    per = "; ".join(f"{c}: {', '.join(g)}" for c, g in GAIN_NAMES.items() if g)
    own = [c for c, g in GAIN_NAMES.items() if not g]
    return (
        f"Controller gain NAME=VALUE (repeatable). {per}; {', '.join(own)}: none "
        "(its parameters are options: --c1, --c2, ...). [default: each gain's own]"
    )


UrdfOpt = Annotated[
    Path | None,
    typer.Option(
        "--urdf", help="Robot URDF. [default: the shipped KUKA LBR iiwa 14]", dir_okay=False
    ),
]
SceneOpt = Annotated[
    Path | None,
    typer.Option(
        "--scene",
        help="Scene YAML of obstacles. [default: the shipped scene, one rock]",
        dir_okay=False,
    ),
]
EeOpt = Annotated[
    str | None,
    typer.Option(
        "--ee-link", help="End-effector link. [default: the tip of the longest actuated chain]"
    ),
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
        help="Geometry engine: coal (pinocchio + coal) or fcl (certified python-fcl). "
        + _default("engine"),
    ),
]
PkgOpt = Annotated[
    list[Path] | None,
    typer.Option(
        "--package-path",
        metavar="DIR",
        help="Directory searched for package:// meshes (repeatable). "
        "[default: none; the URDF's own directory is always searched]",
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


@app.command(short_help="Run the controller along a path into an MCAP log.")
def run(
    traj: Annotated[
        str | None,
        typer.Option(
            "--traj",
            help="Trajectory: a built-in name "
            f"({', '.join(builtin_trajectories())}) or a YAML/CSV file. "
            "[required unless --config sets traj]",
        ),
    ] = None,
    lambda_: Annotated[
        float | None,
        typer.Option(
            "--lambda",
            help="Obstacle-penalty weight Lambda, ≥ 0 (0: no avoidance). " + _default("lambda"),
        ),
    ] = None,
    dmin: Annotated[
        float | None,
        typer.Option(
            "--dmin",
            help="Minimum link-obstacle distance d_min [m] (20 mm = 0.02). " + _default("dmin"),
        ),
    ] = None,
    beta: Annotated[
        float | None,
        typer.Option("--beta", help="Penalty exponent beta, > 0. " + _default("beta")),
    ] = None,
    c1: Annotated[
        float | None,
        typer.Option(
            "--c1",
            help="Antenna gain c1 > 0: lambda_k = c1 sqrt(g_k); ∝ Ts. " + _default("c1"),
        ),
    ] = None,
    c2: Annotated[
        float | None,
        typer.Option(
            "--c2", help="Step ratio c2 in (0, 10]: delta_k = c2 lambda_k. " + _default("c2")
        ),
    ] = None,
    ts: Annotated[
        float | None,
        typer.Option("--ts", help="Control period Ts [s] (1 ms = 0.001). " + _default("ts")),
    ] = None,
    seed: Annotated[
        int | None, typer.Option("--seed", help="Random seed, ≥ 0. " + _default("seed"))
    ] = None,
    urdf: UrdfOpt = None,
    ee_link: EeOpt = None,
    scene: SceneOpt = None,
    package_path: PkgOpt = None,
    controller: Annotated[
        str | None,
        typer.Option(
            "--controller",
            help=f"Controller: {', '.join(CONTROLLERS)}. " + _default("controller"),
        ),
    ] = None,
    gain: Annotated[
        list[str] | None,
        typer.Option("--gain", metavar="NAME=VALUE", help=_gain_help()),
    ] = None,
    engine: EngineOpt = None,
    dmin_constraint: Annotated[
        bool | None,
        typer.Option(
            "--dmin-constraint/--no-dmin-constraint",
            help="Enforce d > d_min (off: collisions allowed and recorded, paper Fig. 3). "
            + _default("dmin_constraint", true="dmin-constraint", false="no-dmin-constraint"),
            show_default=False,
        ),
    ] = None,
    q0: Annotated[
        str | None,
        typer.Option(
            "--q0",
            help="Start joint positions, comma-separated [rad; m for prismatic joints]. "
            + _default("q0", none="home: 0, or mid-range where 0 is outside the limits"),
        ),
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option(
            "--duration",
            help="Run the first S seconds [s] (0: step 0 only); past the path's end the "
            "reference holds the path's end point. " + _default("duration", none="the whole path"),
        ),
    ] = None,
    iterations: Annotated[
        int | None,
        typer.Option(
            "--iterations",
            help="Search iterations per control step, ≥ 1. " + _default("iterations"),
        ),
    ] = None,
    antenna_from_tracking: Annotated[
        bool | None,
        typer.Option(
            "--antenna-from-tracking/--antenna-from-objective",
            help="Size the antennae from the tracking term only (no penalty ripple). "
            + _default(
                "antenna_from_tracking",
                true="antenna-from-tracking",
                false="antenna-from-objective",
            ),
            show_default=False,
        ),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="Output log. "
            + _default(
                "out",
                none="runs/<traj>-lambda<L>-seed<S>.mcap, with -<robot>, -<scene> (file "
                "stems) and -<controller> after <traj> where not the shipped ones or baornn",
            ),
            dir_okay=False,
        ),
    ] = None,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config",
            help="Run YAML: keys are the flag names with underscores (traj, lambda, dmin, "
            "ee_link, gains, ...), paths relative to it; flags given override it.",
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
    from baornn_cli.inputs.config import load_run_config
    from baornn_cli.sim.loop import prepare
    from baornn_cli.sim.runner import default_output, record_run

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


@app.command(short_help="Tables of tracking error and clearance from run logs.")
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
    from baornn_cli.analysis.report import render_report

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


@app.command(short_help="The paper's Fig. 4/5 panels of one or more run logs.")
def plot(
    runs: RunLogsArg,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="Figure file: .png, .pdf or .svg (default: <first log>.png next to it).",
            dir_okay=False,
        ),
    ] = None,
    size: Annotated[
        str | None,
        typer.Option(
            "--size",
            metavar="W,H",
            help="Figure size in inches, e.g. 3.5,2.6 (one paper column) or 7.16,4 (full "
            "width); fonts are sized for it (default: 18,10, a screen figure).",
        ),
    ] = None,
    dpi: Annotated[
        float | None,
        typer.Option(
            "--dpi", help="Resolution in dots per inch (default: 300 with --size, else 100)."
        ),
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", help="Overwrite an existing output file.")
    ] = False,
) -> None:
    """The paper's Figure 4/5 panels for a run; several runs overlay error and clearance."""
    from baornn_cli.analysis.plots import parse_size, plot_runs

    wh = parse_size(size) if size is not None else None
    path = plot_runs(runs, out, size=wh, dpi=dpi, force=force)
    err_console.print(f"wrote {path}")


@app.command(short_help="Make a torn run log a valid, indexed MCAP file.")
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
    from baornn_cli.runlog.reader import repair as repair_log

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


@app.command(short_help="Run a parameter grid x seeds; write the results tables.")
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
            help="Local worker processes (0: in this process). [default: number of cores]",
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Dask scheduler address tcp://HOST:PORT (runs on that cluster). "
            "[default: none, run locally]",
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
    """Run a parameter grid (x seeds) on a process pool or a Dask cluster; write results tables.

    Ends with a table per grid cell (mean ± std over the complete seeds) and one line per
    failed run; exits 1 if any run failed (the tables are written all the same).
    """
    import polars as pl

    from baornn_cli.sweep.plot import plot_tradeoff
    from baornn_cli.sweep.pool import run_points
    from baornn_cli.sweep.spec import expand, load_sweep

    spec = load_sweep(sweep_file, engine)  # a bad sweep file fails here, before any progress bar
    with _sweep_progress(not quiet) as progress:
        result = run_points(spec, expand(spec), workers, scheduler, progress, resume=not rerun)
    if plot:
        try:
            plot_tradeoff(result.results, result.spec.out / "tradeoff.png")
        except ValueError as exc:  # nothing complete to plot
            _warn(f"--plot: {exc}")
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


@app.command("write-report", hidden=True)
def write_report(
    kind: Annotated[str, typer.Argument(metavar="paper|compare", help="Which summary to write.")],
    out: Annotated[Path, typer.Argument(help="Markdown file to write.", dir_okay=False)],
    runs: RunLogsArg,
) -> None:
    """Write the paper-reproduction report or the controller comparison (used by make)."""
    if kind == "paper":
        from baornn_cli.analysis.paper import paper_report

        paper_report(runs, out)
    elif kind == "compare":
        from baornn_cli.analysis.compare import write_comparison

        write_comparison(runs, out)
    else:
        raise ConfigError(f"write-report: unknown kind {kind!r} (allowed: paper, compare)")
    err_console.print(f"wrote {out}")


@app.command(short_help="Print or write the Foxglove layout for run logs.")
def layout(
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write the layout JSON to FILE.")
    ] = None,
) -> None:
    """The Foxglove layout for run logs (import once: Layouts → Import from file)."""
    from baornn_cli.runlog.layout import LAYOUT_FILE

    text = LAYOUT_FILE.read_text()
    if out is None:
        sys.stdout.write(text)
        return
    out.write_text(text)
    err_console.print(f"wrote {out}")


@app.command(short_help="Check a robot and scene: joints, links, distances at q.")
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
    from baornn_cli.sim.inspection import inspect_model

    info = inspect_model(
        urdf,
        scene,
        ee_link,
        tuple(package_path or ()),
        _parse_floats(q, "--q") if q is not None else None,
        geometry,
        _engine(engine),
    )
    for line in info["warnings"]:  # also in the JSON, key "warnings"
        _warn(line)
    if as_json:
        typer.echo(json.dumps(info))
        return
    for renderable in inspection_tables(info):
        out_console.print(renderable)


def _engine(name: str | None) -> str:
    from baornn_cli.inputs.config import ENGINES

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
