"""``baornn inspect``: a robot and scene at one configuration and time, as tables or JSON."""

from __future__ import annotations

import json
import math
from typing import Annotated

import typer

from baornn_cli.cli.common import check_engine, out_console, parse_floats, shared_option, warn
from baornn_cli.cli.render import inspection_tables
from baornn_cli.errors import ConfigError


def inspect(
    urdf: shared_option("urdf") = None,  # type: ignore[valid-type]
    scene: shared_option("scene") = None,  # type: ignore[valid-type]
    ee_link: shared_option("ee_link") = None,  # type: ignore[valid-type]
    package_path: shared_option("package_paths") = None,  # type: ignore[valid-type]
    srdf: shared_option("srdf") = None,  # type: ignore[valid-type]
    group: shared_option("group") = None,  # type: ignore[valid-type]
    state: shared_option("state") = None,  # type: ignore[valid-type]
    find_srdf: shared_option("find_srdf", none="--find-srdf") = None,  # type: ignore[valid-type]
    q: Annotated[
        str | None,
        typer.Option(
            "--q",
            metavar="Q1,Q2,...",
            help="Joint positions, comma-separated [rad; m for prismatic joints].",
            show_default="the default start pose",
        ),
    ] = None,
    t: Annotated[
        float,
        typer.Option("--t", metavar="S", help="Time [s] of the obstacles' poses (moving ones)."),
    ] = 0.0,
    self_collision: Annotated[
        bool,
        typer.Option("--self-collision", help="Also list the link-link pairs and their distances."),
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    geometry: Annotated[
        bool, typer.Option("--geometry", help="With --json: world-frame hull vertices.")
    ] = False,
    engine: shared_option("engine", none="coal") = None,  # type: ignore[valid-type]
    robots: shared_option("robots") = None,  # type: ignore[valid-type]
) -> None:
    """Check a robot model and scene: joints, links, end effector and distances at q."""
    from baornn_cli.sim import inspection

    if not math.isfinite(t) or t < 0:
        raise ConfigError(f"--t: {t} is out of range (allowed: finite ≥ 0 [s])")
    info = inspection.inspect_model(
        urdf,
        scene,
        ee_link,
        tuple(package_path or ()),
        parse_floats(q, "--q") if q is not None else None,
        geometry,
        check_engine(engine),
        t=t,
        self_collision=self_collision,
        robots=robots,
        srdf=srdf,
        group=group,
        state=state,
        find_srdf=find_srdf is not False,
    )
    for line in info["warnings"]:  # also in the JSON, key "warnings"
        warn(line)
    if as_json:
        typer.echo(json.dumps(info))
        return
    for renderable in inspection_tables(info):
        out_console.print(renderable)
