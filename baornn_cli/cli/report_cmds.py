"""Commands that read run logs: ``report``, ``plot``, ``repair``, ``layout``, ``write-report``."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Annotated

import typer

from baornn_cli.cli.common import RunLogsArg, err_console
from baornn_cli.errors import ConfigError


def report(
    runs: RunLogsArg,
    fmt: Annotated[
        str,
        typer.Option("--format", "-f", metavar="table|markdown|csv|json", help="Output format."),
    ] = "table",
    output: Annotated[
        Path | None,
        typer.Option("--output", "-o", metavar="FILE", help="Write to FILE instead of stdout."),
    ] = None,
    settle_tol: Annotated[
        float,
        typer.Option("--settle-tol", metavar="M", help="Convergence band of the error [m]."),
    ] = 0.003,
    group_by: Annotated[
        str | None,
        typer.Option(
            "--group-by",
            metavar="config|COLUMN",
            help="Summarise over runs: 'config' (runs alike but for the seed) or a column.",
        ),
    ] = None,
    settle_tol_deg: Annotated[
        float,
        typer.Option(
            "--settle-tol-deg",
            metavar="DEG",
            help="Orientation band that convergence also needs (runs with an orientation) [°].",
        ),
    ] = 1.0,
) -> None:
    """Tracking-error and clearance tables of one or more run logs (RUN.mcap ...).

    Reads only the logs, so logs of other robots, scenes or controllers compare alike.
    """
    from baornn_cli.analysis.report import render_report

    if not math.isfinite(settle_tol) or settle_tol <= 0:
        raise ConfigError(f"--settle-tol: {settle_tol} is out of range (allowed: finite > 0)")
    if not math.isfinite(settle_tol_deg) or settle_tol_deg <= 0:
        raise ConfigError(
            f"--settle-tol-deg: {settle_tol_deg} is out of range (allowed: finite > 0)"
        )
    text = render_report(runs, fmt, settle_tol, group_by, settle_tol_deg)  # plain text
    text = text if text.endswith("\n") else text + "\n"
    if output is None:
        sys.stdout.write(text)
        return
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(text)
    err_console.print(f"wrote {output}")


def plot(
    runs: RunLogsArg,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            metavar="FILE",
            help="Figure file: .png, .pdf or .svg.",
            show_default="<first log>.png next to it",
            dir_okay=False,
        ),
    ] = None,
    size: Annotated[
        str | None,
        typer.Option(
            "--size",
            metavar="W,H",
            help="Figure size in inches, e.g. 3.5,2.6 (one paper column) or 7.16,4 (full "
            "width); fonts are sized for it.",
            show_default="18,10, a screen figure",
        ),
    ] = None,
    dpi: Annotated[
        float | None,
        typer.Option(
            "--dpi",
            metavar="DPI",
            help="Resolution in dots per inch.",
            show_default="300 with --size, else 100",
        ),
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", help="Overwrite an existing output file.")
    ] = False,
) -> None:
    """The paper's Figure 4/5 panels of a run log (RUN.mcap).

    Several logs overlay their error and clearance.
    """
    from baornn_cli.analysis.plots import parse_size, plot_runs

    wh = parse_size(size) if size is not None else None
    path = plot_runs(runs, out, size=wh, dpi=dpi, force=force)
    err_console.print(f"wrote {path}")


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
        Path,
        typer.Option("--out", "-o", metavar="FILE", help="Repaired log to write.", dir_okay=False),
    ],
    force: Annotated[
        bool, typer.Option("--force", help="Overwrite an existing output file.")
    ] = False,
) -> None:
    """Rewrite every complete record of a torn log into a valid, indexed MCAP file."""
    from baornn_cli.runlog.reader import repair as repair_log

    steps = repair_log(broken, out, overwrite=force)
    err_console.print(f"recovered {steps} steps into {out}")


def write_report(
    kind: Annotated[
        str, typer.Argument(metavar="paper|beyond|compare", help="Which summary to write.")
    ],
    out: Annotated[Path, typer.Argument(help="Markdown file to write.", dir_okay=False)],
    runs: RunLogsArg,
) -> None:
    """Write the paper-reproduction report or the controller comparison of RUN.mcap ...

    Used by make.
    """
    if kind == "paper":
        from baornn_cli.analysis.paper import paper_report

        paper_report(runs, out)
    elif kind == "beyond":
        from baornn_cli.analysis.beyond import beyond_report

        beyond_report(runs, out)
    elif kind == "compare":
        from baornn_cli.analysis.compare import write_comparison

        write_comparison(runs, out)
    else:
        raise ConfigError(f"write-report: unknown kind {kind!r} (allowed: paper, beyond, compare)")
    err_console.print(f"wrote {out}")


def layout(
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", metavar="FILE", help="Write the layout JSON to FILE."),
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
