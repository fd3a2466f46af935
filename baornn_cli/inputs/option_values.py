"""The value parsers of the run options: how each run-file key's value is checked.

Each parser is ``parse(value, where, base_dir)`` (:data:`Parse`): it returns the checked,
converted value or raises :class:`~baornn_cli.errors.ConfigError` naming ``where`` (the
file key or flag, ``run.yaml: dmin``). Relative paths are relative to ``base_dir`` (a run
file's directory) when it is given. The rows of
:data:`~baornn_cli.inputs.run_options.RUN_OPTIONS` name one parser each.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from baornn_cli.errors import ConfigError
from baornn_cli.inputs.userfiles import as_bool, as_int, as_mapping, as_number, as_str

__all__ = [
    "BOOL",
    "INT",
    "NUMBER",
    "STR",
    "Parse",
    "as_controller",
    "as_gains",
    "as_path",
    "as_paths",
    "as_q0",
    "as_traj",
]

_E = ConfigError
Parse = Callable[[Any, str, Path | None], Any]
"""``parse(value, where, base_dir)``: the checked value, or ConfigError naming ``where``."""


def _scalar(check: Callable[[Any, str, type[ConfigError]], Any]) -> Parse:
    return lambda v, where, base: check(v, where, _E)


NUMBER, INT, BOOL, STR = _scalar(as_number), _scalar(as_int), _scalar(as_bool), _scalar(as_str)
"""Parsers of a finite number, an integer, true/false and a string."""


def as_path(value: Any, where: str, base: Path | None) -> Path:
    """A path; relative ones are relative to ``base`` (a run file's directory) if given."""
    p = Path(value).expanduser() if isinstance(value, Path) else Path(as_str(value, where, _E))
    return p if base is None or p.is_absolute() else base / p.expanduser()


def as_traj(value: Any, where: str, base: Path | None) -> str:
    """A built-in trajectory name as given, else a trajectory file's path (see :func:`as_path`)."""
    from baornn_cli.inputs.trajectory import is_builtin_name  # deferred: keeps config light

    text = str(value) if isinstance(value, Path) else as_str(value, where, _E)
    if isinstance(value, str) and is_builtin_name(text):
        return text
    return str(as_path(text, where, base))


def as_controller(value: Any, where: str, base: Path | None) -> str:
    """A controller name or ``MODULE:CLASS``; a ``FILE.py:CLASS`` is relative to ``base``."""
    text = as_str(value, where, _E).strip()
    module, sep, cls = text.rpartition(":")
    if sep and module.endswith(".py") and base is not None:
        return f"{as_path(module, where, base)}:{cls}"
    return text


def as_q0(value: Any, where: str, base: Path | None) -> tuple[float, ...]:
    """Joint values: a list of numbers, or a comma- or space-separated string of them."""
    if isinstance(value, str):
        try:
            return tuple(float(v) for v in value.replace(",", " ").split())
        except ValueError:
            raise _E(
                f"{where}: expected comma-separated numbers (e.g. 0,0.5,0,-1,0,1,0), got {value!r}"
            ) from None
    if not isinstance(value, list | tuple) or not value:
        raise _E(f"{where}: expected a list of joint values, got {value!r}")
    return tuple(as_number(v, f"{where}[{i}]", _E) for i, v in enumerate(value))


def as_ee_offset(value: Any, where: str, base: Path | None) -> tuple[float, ...]:
    """A tool offset: six numbers ``x, y, z, roll, pitch, yaw``, a list or a string of them."""
    text = isinstance(value, str)
    try:
        values = as_q0(value, where, base)
    except _E:
        values = ()
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        shown = value if text else list(value) if isinstance(value, list | tuple) else value
        raise _E(f"{where}: {shown!r} (allowed: six finite numbers x,y,z [m],roll,pitch,yaw [rad])")
    return values


def as_gains(value: Any, where: str, base: Path | None) -> dict[str, float]:
    """Gain name -> number: a mapping, or the command line's ``["K=20", ...]``."""
    if isinstance(value, list | tuple):  # command line: ["K=20", ...]
        pairs: dict[str, Any] = {}
        for item in value:
            name, sep, number = str(item).partition("=")
            if not sep or not name.strip():
                raise _E(f"{where}: expected NAME=VALUE, got {item!r}")
            try:
                pairs[name.strip()] = float(number)
            except ValueError:
                raise _E(f"{where}: {name.strip()}: expected a number, got {number!r}") from None
        value = pairs
    data = as_mapping(value, where, _E)
    return {str(k): as_number(v, f"{where}: {k}", _E) for k, v in data.items()}


def as_paths(value: Any, where: str, base: Path | None) -> tuple[Path, ...]:
    """One path or a list of them (see :func:`as_path`)."""
    items = value if isinstance(value, list | tuple) else [value]
    return tuple(as_path(v, f"{where}[{i}]", base) for i, v in enumerate(items))
