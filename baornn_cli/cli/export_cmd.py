"""``baornn export``: a run log as a bag for another tool chain (today: a ROS 2 bag)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from baornn_cli.cli.common import err_console
from baornn_cli.errors import ConfigError

FORMATS = ("ros2",)


def export(
    run: Annotated[
        Path,
        typer.Argument(
            metavar="RUN.mcap",
            help="A run log (complete, interrupted or torn).",
            exists=True,
            dir_okay=False,
        ),
    ],
    to: Annotated[str, typer.Option("--to", metavar="ros2", help="Format to write.")] = "ros2",
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            metavar="DIR",
            help="Bag directory to write.",
            show_default="RUN's name without .mcap, next to it",
        ),
    ] = None,
    rate: Annotated[
        float | None,
        typer.Option(
            "--rate",
            metavar="HZ",
            help="Rate of /joint_states and the other per-step topics [Hz of sim time].",
            show_default="every control step",
        ),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing bag.")] = False,
) -> None:
    """Write a rosbag2 bag (MCAP storage, CDR) of a run log for ros2 bag play, RViz, PlotJuggler.

    Topics: /joint_states, /tf, /tf_static, /robot_description, /baornn/markers,
    /baornn/reference, /baornn/error, /baornn/min_distance, /baornn/trajectory (docs/ros2.md).
    """
    from baornn_cli.runlog.ros2_export import export_ros2

    if to not in FORMATS:
        raise ConfigError(f"--to: {to!r} is not a format (allowed: {', '.join(FORMATS)})")
    bag = out if out is not None else run.with_suffix("")
    result = export_ros2(run, bag, rate, overwrite=force)
    n = sum(result.counts.values())
    err_console.print(
        f"wrote {result.bag} ({n:,} messages on {len(result.counts)} topics, "
        f"{result.size_bytes / 1e6:.1f} MB; log {result.status})"
    )
