"""The ``baornn`` command line: the typer app, its entry point and its error handling.

Each command (in ``run_cmd``, ``report_cmds``, ``sweep_cmd``, ``inspect_cmd``) parses its
options, calls one library function and renders the result. Errors that baornn raises on
purpose (:class:`~baornn_cli.errors.BaornnError`) are printed as one line and exit with their
code (2 for bad input); anything else is an internal error, printed as one line too
(``BAORNN_DEBUG=1`` shows the traceback). This package is the only one that prints or exits.
"""

from __future__ import annotations

import os
import sys
from typing import Annotated

import typer

from baornn_cli import __version__
from baornn_cli.cli import export_cmd, inspect_cmd, report_cmds, run_cmd, sweep_cmd
from baornn_cli.cli.common import EXIT_INTERRUPTED
from baornn_cli.errors import BaornnError

app = typer.Typer(
    name="baornn",
    help="Run the BAORNN tracking and obstacle-avoidance controller on a redundant arm, "
    "record every step to an MCAP log, and report on the logs.\n\n"
    "Start with 'baornn run --traj circle --duration 10' (its summary names the log), then "
    "'baornn report LOG' or 'baornn plot LOG'. 'baornn COMMAND --help' shows a command's "
    "options and their defaults.",
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
)

app.command(short_help="Run the controller along a path into an MCAP log.")(run_cmd.run)
app.command(short_help="Tables of tracking error and clearance from run logs.")(report_cmds.report)
app.command(short_help="The paper's Fig. 4/5 panels of one or more run logs.")(report_cmds.plot)
app.command(short_help="Run a grid of options x seeds; write the results tables.")(sweep_cmd.sweep)
app.command(short_help="Check a robot and scene: joints, links, distances at q.")(
    inspect_cmd.inspect
)
app.command(short_help="Make a torn run log a valid, indexed MCAP file.")(report_cmds.repair)
app.command(short_help="Print or write the Foxglove layout for run logs.")(report_cmds.layout)
app.command(short_help="Write a run log as a ROS 2 bag (rosbag2, MCAP + CDR).")(export_cmd.export)
app.command("write-report", hidden=True)(report_cmds.write_report)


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
