"""Field checks of the run-configuration dataclasses: types, finiteness and ranges.

:func:`validate_fields` is what ``ControllerParams`` and ``RunConfig``
(:mod:`baornn_cli.inputs.config`) run in ``__post_init__``: every field is checked
against its annotated type (``float``, ``float | None``, ``int``, ``bool``; ints given
for floats become floats) and, if it has one, its range in :data:`RANGES`. A failure is
a :class:`FieldError`, which carries the field so the loaders can name the run-file key
or flag that set it (``run.yaml: dmin: ...``) instead of the dataclass.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

from baornn_cli.errors import ConfigError

__all__ = ["RANGES", "FieldError", "validate_fields"]


class FieldError(ConfigError):
    """A value outside its range; carries the field so loaders can name the file key.

    Args:
        owner: The dataclass (``RunConfig``), the message's prefix.
        name: The field.
        problem: What is wrong, with the allowed values.
    """

    def __init__(self, owner: str, name: str, problem: str) -> None:
        super().__init__(f"{owner}: {name}: {problem}")
        self.name = name
        self.problem = problem


RANGES: dict[str, tuple[Callable[[Any], bool], str]] = {
    "Lambda": (lambda v: v >= 0, "Lambda ≥ 0, penalty weight"),
    "beta": (lambda v: v > 0, "beta > 0"),
    "dmin": (lambda v: v >= 0, "dmin ≥ 0 [m]"),
    "c1": (lambda v: v > 0, "c1 > 0, antenna gain; ∝ Ts"),
    "c2": (lambda v: 0 < v <= 10, "0 < c2 ≤ 10; the paper suggests 1 to 3"),
    "iterations": (lambda v: v >= 1, "integer ≥ 1"),
    "ts": (lambda v: v > 0, "ts > 0 [s]"),
    "seed": (lambda v: v >= 0, "integer ≥ 0"),
    "duration": (lambda v: v is None or v >= 0, "duration ≥ 0 [s], or null for the whole path"),
    "dself_min": (lambda v: v >= 0, "dself_min ≥ 0 [m]"),
    "orientation_weight": (lambda v: v > 0, "orientation_weight > 0 [m/rad]"),
}
"""Field -> (predicate, allowed-range text). Ints and bools are checked by type."""


def validate_fields(obj: Any) -> None:
    """Type-check and range-check every field of a config dataclass; ints become floats.

    Raises:
        FieldError: A field of the wrong type, non-finite, or out of its range.
    """
    owner = type(obj).__name__
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        kind = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
        if kind == "float" or (kind == "float | None" and value is not None):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise FieldError(owner, f.name, f"expected a number, got {value!r}")
            if not math.isfinite(value):
                raise FieldError(owner, f.name, f"non-finite value {value} (allowed: finite)")
            object.__setattr__(obj, f.name, float(value))
        elif kind == "int" and (isinstance(value, bool) or not isinstance(value, int)):
            raise FieldError(owner, f.name, f"expected an integer, got {value!r}")
        elif kind == "bool" and not isinstance(value, bool):
            raise FieldError(owner, f.name, f"expected true or false, got {value!r}")
        if f.name in RANGES:
            ok, allowed = RANGES[f.name]
            if not ok(getattr(obj, f.name)):
                raise FieldError(owner, f.name, f"{value!r} out of range (allowed: {allowed})")
