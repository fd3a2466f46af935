"""Controller gains from a ``name -> float`` mapping (``gains:`` in a run file, ``--gain N=V``).

Each controller declares its gains as a frozen dataclass of floats with documented defaults;
:func:`build_gains` fills one from the user's mapping and names the allowed gains when a name
is unknown, so a typo fails before the run with one line.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

from baornn_cli.errors import ConfigError

G = TypeVar("G")


def gain_names(cls: type) -> tuple[str, ...]:
    """Return the gain names a gains dataclass accepts, in declaration order."""
    return tuple(f.name for f in dataclasses.fields(cls))


def build_gains(cls: Callable[..., G] | None, values: Mapping[str, float], controller: str) -> G:
    """Build a gains dataclass from user values; unspecified gains keep their defaults.

    Args:
        cls: The gains dataclass (every field a float with a default), or None for a
            controller without gains (then ``values`` must be empty and None is returned).
        values: Gain name -> value.
        controller: Controller name, for the error message.

    Raises:
        ConfigError: Unknown gain name (the message lists the allowed ones), a value that is
            not a finite number, or one outside its range (from the dataclass).
    """
    allowed = () if cls is None else gain_names(cls)  # type: ignore[arg-type]
    kwargs: dict[str, float] = {}
    for name, value in values.items():
        if name not in allowed:
            raise ConfigError(
                f"gains: {name}: unknown gain for controller '{controller}' "
                f"(allowed: {', '.join(allowed) or 'none; use its own options'})"
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"gains: {name}: expected a number, got {value!r}")
        kwargs[name] = float(value)
    return None if cls is None else cls(**kwargs)  # type: ignore[return-value]


def check_ranges(obj: Any, ranges: Mapping[str, tuple[Callable[[float], bool], str]]) -> None:
    """Raise :class:`ConfigError` for the first gain of ``obj`` that is non-finite or out of range.

    Args:
        obj: A gains dataclass instance.
        ranges: Gain name -> (predicate, allowed-range text).
    """
    for name, (ok, allowed) in ranges.items():
        value = getattr(obj, name)
        if not (math.isfinite(value) and ok(value)):
            raise ConfigError(f"gains: {name}: {value!r} out of range (allowed: {allowed})")
