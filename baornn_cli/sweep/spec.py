"""Sweep files: a base run config, a grid of values and seeds, expanded into runs.

A sweep YAML has these keys::

    name: lambda            # optional; default: the file stem
    out: lambda/            # output directory, relative to the sweep file
    base:                   # any run-file keys (as in ``baornn run --config``)
      duration: 10
    grid:                   # run-file key -> list of values; the cartesian product is run
      traj: [rectangle, circle]
      lambda: [0.0005, 0.002, 0.005]
    seeds: 5                # a count (seeds 0..4) or a list of seeds; default [base seed or 0]

Every run gets an MCAP path in ``out`` named from its parameters, e.g.
``circle-baornn-lambda0.005-dmin0.02-seed3.mcap``: the trajectory, the controller (a
plugin ``FILE.py:CLASS`` by its class),
Lambda and d_min always, then every other grid key in grid order, then the seed.
The name is stable (it depends only on the values) and filesystem-safe.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from baornn_cli.control.registry import check_controller, resolve, short_name
from baornn_cli.control.uses import RUN_KEYS as PARAM_KEYS
from baornn_cli.errors import ConfigError
from baornn_cli.inputs.config import RUN_KEYS, RunConfig
from baornn_cli.inputs.userfiles import as_mapping, read_yaml

SWEEP_KEYS = ("name", "out", "base", "grid", "seeds")
"""Top-level keys a sweep file may have."""

GRID_KEYS = tuple(k for k in RUN_KEYS if k not in ("out", "seed"))
"""Run-file keys a grid may vary (``seed`` is set with ``seeds:``, ``out`` by the sweep)."""

_NAME_ALWAYS = ("traj", "controller", "lambda", "dmin")
_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]+")


@dataclass(frozen=True, slots=True)
class SweepPoint:
    """One run of a sweep.

    Attributes:
        index: Position in the expansion order (rows of the results table keep it).
        name: Run name, unique in the sweep; the MCAP is ``<out>/<name>.mcap``.
        values: The grid values of this run by run-file key, as written in the sweep
            file, plus ``seed``.
        out: The run's MCAP path.
        config: The fully resolved run config (``config.out == out``), or None if this
            grid cell is not a valid run config.
        error: Why ``config`` is None (one line), else None.
    """

    index: int
    name: str
    values: Mapping[str, Any]
    out: Path
    config: RunConfig | None
    error: str | None = None


@dataclass(frozen=True, slots=True)
class SweepSpec:
    """A parsed sweep file.

    Attributes:
        name: Sweep name.
        path: The sweep file (absolute).
        out: Output directory (absolute).
        base: Run-file keys shared by every run.
        grid: Run-file key -> values, in file order.
        seeds: Seeds run for every grid cell.
    """

    name: str
    path: Path
    out: Path
    base: Mapping[str, Any]
    grid: Mapping[str, tuple[Any, ...]]
    seeds: tuple[int, ...]


def _seeds(value: Any, where: str, default: int) -> tuple[int, ...]:
    if value is None:
        return (default,)
    if isinstance(value, int) and not isinstance(value, bool):
        if value < 1:
            raise ConfigError(f"{where}: {value} (allowed: a count ≥ 1 or a list of seeds ≥ 0)")
        return tuple(range(value))
    if (
        isinstance(value, list)
        and value
        and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in value)
    ):
        if len(set(value)) != len(value):
            raise ConfigError(f"{where}: repeated seeds {value} (allowed: distinct seeds)")
        return tuple(value)
    raise ConfigError(f"{where}: {value!r} (allowed: a count ≥ 1 or a list of seeds ≥ 0)")


def parse_sweep(data: Any, path: Path) -> SweepSpec:
    """Check a parsed sweep YAML document and return its spec (no run configs built yet).

    Args:
        data: The parsed YAML document.
        path: The sweep file; relative paths in it are relative to its directory.

    Raises:
        ConfigError: Unknown or missing key, empty grid list, bad seeds (one line).
    """
    path = path.resolve()
    src = str(path)
    doc = as_mapping(data, src, ConfigError)
    for key in doc:
        if key not in SWEEP_KEYS:
            raise ConfigError(f"{src}: {key}: unknown key (allowed: {', '.join(SWEEP_KEYS)})")
    if doc.get("out") is None:
        raise ConfigError(f"{src}: out: missing (required: the output directory of the runs)")
    base = dict(as_mapping(doc.get("base") or {}, f"{src}: base", ConfigError))
    for key in base:
        if key not in RUN_KEYS or key == "out":
            allowed = ", ".join(k for k in RUN_KEYS if k != "out")
            raise ConfigError(f"{src}: base.{key}: unknown run key (allowed: {allowed})")
    grid_doc = as_mapping(doc.get("grid") or {}, f"{src}: grid", ConfigError)
    grid: dict[str, tuple[Any, ...]] = {}
    for key, values in grid_doc.items():
        if key not in GRID_KEYS:
            hint = " (use seeds: for seeds)" if key == "seed" else ""
            raise ConfigError(
                f"{src}: grid.{key}: not a grid key{hint} (allowed: {', '.join(GRID_KEYS)})"
            )
        if not isinstance(values, list) or not values:
            raise ConfigError(f"{src}: grid.{key}: expected a non-empty list of values")
        grid[key] = tuple(values)
    if "traj" not in base and "traj" not in grid:
        raise ConfigError(
            f"{src}: base.traj: missing (required in base or grid: a built-in "
            "trajectory name or a trajectory file)"
        )
    base_seed = base.pop("seed", 0)
    seeds = _seeds(
        doc.get("seeds"), f"{src}: seeds", base_seed if isinstance(base_seed, int) else 0
    )
    name = doc.get("name") or path.stem
    out = Path(str(doc["out"])).expanduser()
    return SweepSpec(
        str(name), path, out if out.is_absolute() else path.parent / out, base, grid, seeds
    )


def load_sweep(path: Path, engine: str | None = None) -> SweepSpec:
    """Read and check a sweep YAML file (see the module docstring for its keys).

    Args:
        path: The sweep file.
        engine: Geometry engine for every run (``--engine``), overriding the file's ``base``.
    """
    spec = parse_sweep(read_yaml(path, ConfigError), path)
    if engine is None:
        return spec
    if "engine" in spec.grid:
        raise ConfigError(f"--engine: {path} varies engine in its grid (allowed: one or the other)")
    return dataclasses.replace(spec, base={**spec.base, "engine": engine})


def name_part(value: Any) -> str:
    """Return a parameter value as text for run names (file paths by their stem)."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list | tuple):
        return "_".join(name_part(v) for v in value)
    text = str(value)
    if "/" in text or "\\" in text or text.endswith((".yaml", ".yml", ".csv")):
        text = Path(text).stem  # a file path: its stem names it
    return text


def run_name(values: Mapping[str, Any], grid_keys: Sequence[str]) -> str:
    """Return the filesystem-safe run name for a run's resolved run-file keys.

    Args:
        values: Run-file key -> value for the run (``traj``, ``controller``, ``lambda``,
            ``dmin``, every grid key, and ``seed``).
        grid_keys: The sweep's grid keys, in order.
    """
    parts = [
        name_part(values["traj"]),
        name_part(short_name(str(values["controller"]))),
        f"lambda{name_part(values['lambda'])}",
        f"dmin{name_part(values['dmin'])}",
    ]
    for key in grid_keys:
        if key not in _NAME_ALWAYS:
            parts.append(f"{key.replace('_', '')}{name_part(values[key])}")
    parts.append(f"seed{values['seed']}")
    return _UNSAFE.sub("_", "-".join(parts))


def ignored_keys(controller: Any, grid_keys: Sequence[str]) -> list[str]:
    """Return the grid keys ``controller`` does not read (``lambda`` for ``qp``), in order.

    An unknown or unloadable controller ignores nothing (its points fail on their own).
    """
    try:
        unused = resolve(str(controller)).unused
    except ConfigError:
        return []
    keys = {PARAM_KEYS[p] for p in unused}
    return [k for k in grid_keys if k in keys]


def ignored_warnings(spec: SweepSpec) -> list[str]:
    """Return one warning per (controller, grid key with several values it does not read).

    :func:`expand` runs such cells once, with the key's first value.
    """
    controllers = spec.grid.get("controller", (spec.base.get("controller", "baornn"),))
    lines = []
    for c in dict.fromkeys(str(c) for c in controllers):
        for key in ignored_keys(c, [k for k in spec.grid if len(spec.grid[k]) > 1]):
            lines.append(
                f"{spec.path}: grid.{key}: controller {c} does not read {key} (a BAORNN "
                f"parameter): its cells run once, with {key} = {spec.grid[key][0]}, not once "
                f"per value"
            )
    return lines


def expand(spec: SweepSpec) -> list[SweepPoint]:
    """Return every run of the sweep: the grid's cartesian product × seeds, in a fixed order.

    The order is the product over grid keys in file order (last key fastest), then seeds.

    A grid cell whose values make an invalid run config (e.g. ``lambda: -1``) does not
    stop the sweep: its points carry ``config=None`` and the error, and are recorded as
    failed runs. An invalid ``base`` fails every point alike. A cell that differs from an
    earlier one only in grid keys its controller does not read (``lambda`` for ``qp``:
    :func:`ignored_keys`) is not run again: only the key's first value runs.

    Raises:
        ConfigError: Two runs get the same name (e.g. two trajectory files with one stem).
    """
    keys = list(spec.grid)
    defaults = RunConfig(traj="-").to_dict()
    points: list[SweepPoint] = []
    seen: dict[str, int] = {}
    src = str(spec.path)
    for cell in itertools.product(*(spec.grid[k] for k in keys)):
        by_key = dict(zip(keys, cell, strict=True))
        controller = by_key.get("controller", spec.base.get("controller", "baornn"))
        if any(by_key[k] != spec.grid[k][0] for k in ignored_keys(controller, keys)):
            continue  # the same run as the cell with the first value
        for seed in spec.seeds:
            values = {**by_key, "seed": seed}
            data = {**spec.base, **values}
            name = run_name({**defaults, **data}, keys)
            if name in seen:
                raise ConfigError(
                    f"{src}: grid: runs {seen[name]} and {len(points)} both get the name "
                    f"'{name}' (allowed: values whose file stems differ)"
                )
            seen[name] = len(points)
            out = spec.out / f"{name}.mcap"
            label = ", ".join(f"{k}={v}" for k, v in values.items())
            try:
                built = RunConfig.from_dict(
                    {**data, "out": out}, source=f"{src} [{label}]", base_dir=spec.path.parent
                )
                check_controller(built)  # a plugin that does not load fails its points alike
                cfg: RunConfig | None = built
                error = None
            except ConfigError as exc:
                cfg, error = None, str(exc)
            points.append(SweepPoint(len(points), name, values, out, cfg, error))
    return points
