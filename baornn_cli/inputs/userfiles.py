"""Read user-written YAML files and check their fields, with one-line errors.

Every checker takes ``where`` (the ``file: field`` prefix of the message) and the
error class to raise, so trajectory, run and sweep files share one set of rules:
numbers are finite ints or floats (never booleans), vectors have exactly three
components, and every message ends with what is allowed.

YAML is read with PyYAML's safe loader plus YAML 1.2 float syntax, so ``1e-3``
is the number 0.001 (plain PyYAML would read it as a string).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from baornn_cli.errors import InputError


class _Loader(yaml.SafeLoader):
    """Safe loader that also reads ``1e-3`` and ``5E2`` as floats (YAML 1.2)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def read_yaml(path: Path, error: type[InputError]) -> Any:
    """Parse a YAML file.

    Args:
        path: File to read.
        error: Exception class raised for every problem.

    Raises:
        error: If the file cannot be read or is not valid YAML: one line
            ``file:line:column: invalid YAML: problem`` (see :func:`yaml_error`).

    """
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise error(f"{path}: cannot read file: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise error(yaml_error(path, exc)) from exc
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise error(yaml_error(path, exc, text)) from exc


def yaml_error(
    path: Path | str, exc: yaml.YAMLError | UnicodeDecodeError, text: str | None = None
) -> str:
    """Return the one-line message of a YAML file that does not parse.

    ``file:line:column: invalid YAML: problem (while ... at line L, column C)``, lines and
    columns counted from 1 (PyYAML's ``problem_mark`` and ``context_mark``), so editors
    and terminals can jump to the spot.

    Args:
        path: The file, as the user named it.
        exc: What PyYAML (or decoding the file) raised.
        text: The file's text, to place errors PyYAML reports by character offset
            (control characters); read from ``path`` if None.
    """
    if isinstance(exc, UnicodeDecodeError):
        return f"{path}: not UTF-8 text (byte {exc.start}: {exc.reason}; allowed: UTF-8 YAML)"
    if isinstance(exc, yaml.reader.ReaderError):  # a character YAML does not allow
        if text is None:
            try:
                text = Path(path).read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError):
                text = ""
        pos = exc.position
        line, col = text.count("\n", 0, pos) + 1, pos - (text.rfind("\n", 0, pos) + 1) + 1
        char = f"U+{exc.character:04X}" if isinstance(exc.character, int) else repr(exc.character)
        return f"{path}:{line}:{col}: invalid YAML: character {char} is not allowed in YAML"
    if not isinstance(exc, yaml.MarkedYAMLError) or exc.problem_mark is None:
        return f"{path}: invalid YAML: {' '.join(str(exc).split())}"
    mark = exc.problem_mark
    problem = " ".join(str(exc.problem or exc.context or "syntax error").split())
    if "'\\t'" in problem:  # PyYAML names a tab as '\t'
        return (
            f"{path}:{mark.line + 1}:{mark.column + 1}: invalid YAML: tab character "
            "(allowed: indent with spaces)"
        )
    context = ""
    if exc.context and exc.problem:
        ctx = exc.context_mark
        at = (
            f" that started at line {ctx.line + 1}, column {ctx.column + 1}"
            if ctx is not None and (ctx.line, ctx.column) != (mark.line, mark.column)
            else ""
        )
        context = f" ({' '.join(exc.context.split())}{at})"
    return f"{path}:{mark.line + 1}:{mark.column + 1}: invalid YAML: {problem}{context}"


def check_keys(
    data: dict[str, Any],
    where: str,
    error: type[InputError],
    required: tuple[str, ...],
    optional: tuple[str, ...] = (),
) -> None:
    """Check that a mapping has every required key and no unknown one.

    Args:
        data: The parsed mapping.
        where: Message prefix, usually the file name.
        error: Exception class raised on a problem.
        required: Keys that must be present.
        optional: Keys that may be present.

    """
    allowed = (*required, *optional)
    for key in data:
        if key not in allowed:
            raise error(f"{where}: {key}: unknown key (allowed: {', '.join(allowed)})")
    for key in required:
        if key not in data:
            raise error(f"{where}: {key}: missing (required: {', '.join(required)})")


def as_mapping(value: Any, where: str, error: type[InputError]) -> dict[str, Any]:
    """Return ``value`` if it is a mapping with string keys, else raise ``error``."""
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise error(f"{where}: expected a mapping of keys to values, got {_kind(value)}")
    return value


def as_number(value: Any, where: str, error: type[InputError]) -> float:
    """Return ``value`` as a finite float (ints accepted, booleans and strings not)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise error(f"{where}: expected a number, got {_kind(value)} (allowed: finite numbers)")
    if not math.isfinite(value):
        raise error(f"{where}: non-finite value {value} (allowed: finite numbers)")
    return float(value)


def as_int(value: Any, where: str, error: type[InputError]) -> int:
    """Return ``value`` if it is an int (not a bool), else raise ``error``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise error(f"{where}: expected an integer, got {_kind(value)}")
    return value


def as_bool(value: Any, where: str, error: type[InputError]) -> bool:
    """Return ``value`` if it is a bool, else raise ``error``."""
    if not isinstance(value, bool):
        raise error(f"{where}: expected true or false, got {_kind(value)}")
    return value


def as_str(value: Any, where: str, error: type[InputError]) -> str:
    """Return ``value`` if it is a non-empty string, else raise ``error``."""
    if not isinstance(value, str):
        raise error(f"{where}: expected a string, got {_kind(value)}")
    if not value.strip():
        raise error(f"{where}: empty string (allowed: a non-empty string)")
    return value


def as_vector3(value: Any, where: str, error: type[InputError]) -> np.ndarray:
    """Return ``value`` as a (3,) float array: a list of three finite numbers [m]."""
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise error(f"{where}: expected a list of 3 numbers [x, y, z], got {_kind(value)}")
    return np.array([as_number(v, f"{where}[{i}]", error) for i, v in enumerate(value)])


def as_vectors(value: Any, where: str, error: type[InputError]) -> np.ndarray:
    """Return ``value`` as an (N,3) float array: a list of [x, y, z] lists [m]."""
    if not isinstance(value, list | tuple):
        raise error(f"{where}: expected a list of [x, y, z] points, got {_kind(value)}")
    rows = [as_vector3(v, f"{where}[{i}]", error) for i, v in enumerate(value)]
    return np.array(rows).reshape(len(rows), 3)


def as_numbers(value: Any, where: str, error: type[InputError]) -> np.ndarray:
    """Return ``value`` as an (N,) float array: a list of finite numbers."""
    if not isinstance(value, list | tuple):
        raise error(f"{where}: expected a list of numbers, got {_kind(value)}")
    return np.array([as_number(v, f"{where}[{i}]", error) for i, v in enumerate(value)])


def _kind(value: Any) -> str:
    """Describe a value's type for an error message."""
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"boolean {value}"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, list | tuple):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a mapping"
    return f"{type(value).__name__} {value!r}"
