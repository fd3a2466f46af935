"""What the ``baornn`` commands share: the consoles, warnings, and options from the run table.

Options that ``baornn run`` shares with other commands (``--urdf``, ``--scene``, ``--engine``,
...) are built from the same row of :data:`~baornn_cli.inputs.run_options.RUN_OPTIONS`, so
their flag, help and default read the same everywhere.
"""

from __future__ import annotations

import dataclasses
import inspect
import keyword
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from baornn_cli.errors import ConfigError
from baornn_cli.inputs.config import ENGINES, RUN_DEFAULTS
from baornn_cli.inputs.run_options import OPTION_OF_KEY, RunOption

out_console = Console()
err_console = Console(stderr=True)

EXIT_INTERRUPTED = 130

_TYPES: dict[str, Any] = {
    "float": float,
    "int": int,
    "str": str,
    "path": Path,
    "bool": bool,
    "paths": list[Path],
    "strs": list[str],
}

RunLogsArg = Annotated[
    list[Path],
    typer.Argument(
        metavar="RUN.mcap",
        help="Run logs (.mcap), one or more.",
        exists=True,
        dir_okay=False,
        hidden=True,  # typer would list it as "RUN.mcap <list[Path]>"; the docstring says it
    ),
]


def warn(message: str) -> None:
    """Print ``warning: message`` on stderr, one line, whatever ``--quiet`` says."""
    sys.stderr.write(f"warning: {message}\n")


def param_name(opt: RunOption) -> str:
    """The Python parameter name of a run option (``lambda`` -> ``lambda_``)."""
    return opt.key + "_" if keyword.iskeyword(opt.key) else opt.key


def run_parameter(
    opt: RunOption, extra_help: str = "", with_default: bool = True
) -> inspect.Parameter:
    """A typer parameter for run option ``opt``: its flag, help and the config's default.

    Args:
        opt: The run option.
        extra_help: Appended to the option's help (e.g. the lists of names).
        with_default: Default to the run's default (typer shows it); False: default None,
            for commands where a flag not given means "the default" too.
    """
    real = RUN_DEFAULTS.get(opt.key)
    real = None if isinstance(real, list | tuple | dict) else real
    default = real if with_default else None
    show: bool | str = True
    if real is None:
        show = opt.none or False
    elif default is None:  # shown, though the parameter's default is None
        show = opt.none or str(real)
    kind = _TYPES[opt.kind] if default is not None else _TYPES[opt.kind] | None
    help_text = f"{opt.help} {extra_help}".strip()
    extra: dict[str, Any] = {"dir_okay": False} if opt.kind == "path" else {}
    info = typer.Option(
        *opt.flags_with_short,
        help=help_text,
        metavar=opt.metavar,
        show_default=show,
        **extra,
    )
    return inspect.Parameter(
        param_name(opt),
        inspect.Parameter.KEYWORD_ONLY,
        default=default,
        annotation=Annotated[kind, info],
    )


def shared_option(key: str, none: str | None = None) -> Any:
    """The ``Annotated`` type of run option ``key`` for a command other than ``run``.

    Its parameter defaults to None; ``none``: what that means, if not the run's default.
    """
    opt = OPTION_OF_KEY[key]
    if none is not None:
        opt = dataclasses.replace(opt, none=none)
    return run_parameter(opt, with_default=False).annotation


def check_engine(name: str | None) -> str:
    """Return the geometry engine ``--engine`` names (None: the default)."""
    if name is None:
        return str(RUN_DEFAULTS["engine"])
    if name not in ENGINES:
        raise ConfigError(f"--engine: unknown {name!r} (allowed: {', '.join(ENGINES)})")
    return name


def parse_floats(text: str, option: str) -> tuple[float, ...]:
    """Comma- or space-separated finite numbers, or a ConfigError naming ``option``."""
    try:
        values = tuple(float(v) for v in text.replace(",", " ").split())
    except ValueError:
        raise ConfigError(
            f"{option}: '{text}' is not a list of numbers (allowed: e.g. \"0,0.5,0,-1,0,1,0\")"
        ) from None
    if not values or not all(v == v and abs(v) != float("inf") for v in values):
        raise ConfigError(f"{option}: '{text}' must be finite numbers")
    return values
