"""The Python API for notebooks and scripts: run an experiment, read its steps back.

:func:`run` does what ``baornn run`` does (same checks, same log) without a terminal: it
returns a :class:`RunOutcome` with the log's path and the summary recorded in it.
:func:`read_steps` turns a log (also a torn one) into a ``polars.DataFrame`` with one row
per control step and one column per ``baornn.Step`` field. The loaders are re-exported by
:mod:`baornn_cli` (``load_robot``, ``load_scene``, ``load_trajectory``).

Everything here raises the package's errors (:class:`~baornn_cli.errors.BaornnError`, one
line naming the file or key), e.g. :class:`~baornn_cli.errors.ConfigError` for an unknown
or out-of-range run-file key.
"""

from __future__ import annotations

import dataclasses
import signal
import threading
import warnings
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from baornn_cli.inputs.config import RUN_DEFAULTS, RunConfig, load_run_config

if TYPE_CHECKING:
    import polars as pl

__all__ = ["RunOutcome", "RunWarning", "read_steps", "run"]

SOURCE = "baornn_cli.run()"
"""How :func:`run`'s keyword arguments are named in error messages."""


class RunWarning(UserWarning):
    """Something about a run the user should know; the run goes ahead.

    ``baornn run`` prints these as ``warning:`` lines.
    """


@dataclass(frozen=True, slots=True)
class RunOutcome:
    """What :func:`run` returns.

    Attributes:
        path: The run log (MCAP) written.
        status: ``"complete"``, or ``"interrupted"`` after Ctrl-C (the log is valid).
        steps: Control steps recorded.
        summary: The log's ``baornn.result`` record: ``status``, ``steps``, ``wall_s``,
            ``converged``, ``settle_time`` [s], ``steady_rms`` / ``steady_max`` [m],
            ``min_distance`` [m], ``collision_steps``, ``acceptance``, ...
        config: The run configuration used.
        warnings: The warnings of the run (also issued as :class:`RunWarning`).

    """

    path: Path
    status: str
    steps: int
    summary: dict[str, Any]
    config: RunConfig
    warnings: tuple[str, ...] = ()

    def read_steps(self) -> pl.DataFrame:
        """The run's step table (:func:`read_steps` of :attr:`path`)."""
        return read_steps(self.path)


def _config(config_or_path: RunConfig | Mapping[str, Any] | Path | str | None,
            overrides: Mapping[str, Any]) -> RunConfig:  # fmt: skip
    """The run configuration: a file, mapping or config, then the overrides (which win)."""
    if "lambda_" in overrides:  # ``lambda`` is a Python keyword
        overrides = {("lambda" if k == "lambda_" else k): v for k, v in overrides.items()}
    origins: dict[str, str] = {}
    if isinstance(config_or_path, Mapping):
        base = dict(config_or_path)
    elif config_or_path is None:
        base = {}
    else:
        given = config_or_path
        if not isinstance(given, RunConfig):
            given = load_run_config(Path(given), {})
        if not overrides:
            return given
        # The keys set in the file or differing from the defaults; their origins are kept.
        values, origins = given.to_dict(), dict(given.origins)
        base = {k: v for k, v in values.items()
                if k == "traj" or k in origins or v != RUN_DEFAULTS.get(k)}  # fmt: skip
    cfg = RunConfig.from_dict({**base, **overrides}, source=SOURCE)
    kept = {k: v for k, v in origins.items() if k not in overrides}
    return dataclasses.replace(cfg, origins={**cfg.origins, **kept})


@contextmanager
def _ctrl_c_stops() -> Iterator[threading.Event]:
    """An event that Ctrl-C sets (main thread only), so the run ends "interrupted"."""
    stop = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    previous = signal.signal(signal.SIGINT, lambda *_: stop.set())
    try:
        yield stop
    finally:
        signal.signal(signal.SIGINT, previous)


def run(
    config_or_path: RunConfig | Mapping[str, Any] | Path | str | None = None,
    out: Path | str | None = None,
    *,
    force: bool = False,
    **overrides: Any,
) -> RunOutcome:
    """Run one experiment and record it, as ``baornn run`` does.

    Example: ``run(traj="circle", duration=2, lambda_=0.002, seed=1, out="runs/c.mcap")``.

    Args:
        config_or_path: A run YAML file, a mapping of run-file keys, a
            :class:`~baornn_cli.inputs.config.RunConfig`, or None (the defaults).
        out: The log to write; default the config's ``out``, else
            ``runs/<traj>-lambda<L>-seed<S>.mcap`` (:func:`~baornn_cli.sim.runner.default_output`).
        force: Replace an existing log.
        **overrides: Run-file keys (``traj``, ``duration``, ``lambda_`` for ``lambda``,
            ``dmin``, ``seed``, ``controller``, ``urdf``, ``scene``, ...; see
            ``baornn run --help``); they win over ``config_or_path``.

    Returns:
        The log's path and the summary recorded in it.

    Raises:
        ConfigError: An unknown key or a value out of range (one line naming it).
        InputError: A robot, scene or trajectory that cannot be used, or ``out`` exists
            and not ``force``.
        BaornnError: The log could not be written (e.g. the disk is full).

    """
    from baornn_cli.runlog.reader import read_result
    from baornn_cli.sim.loop import prepare
    from baornn_cli.sim.runner import default_output, record_run

    cfg = _config(config_or_path, overrides)
    exp = prepare(cfg)
    for line in exp.warnings:
        warnings.warn(line, RunWarning, stacklevel=2)
    path = Path(out) if out is not None else cfg.out if cfg.out is not None else default_output(exp)
    args = ", ".join(f"{k}={v!r}" for k, v in cfg.to_dict().items() if k in cfg.origins)
    with _ctrl_c_stops() as stop:
        result = record_run(exp, path, force=force, command_line=[f"{SOURCE[:-1]}{args})"],
                            should_stop=stop.is_set)  # fmt: skip
    summary = read_result(path) or {}
    return RunOutcome(path, result.status, result.steps, summary, cfg, exp.warnings)


def read_steps(path: Path | str) -> pl.DataFrame:
    """Read the steps of a run log into a table, one row per control step.

    The columns are the fields of the ``baornn.Step`` message, in field order: ``step``,
    ``t`` [s], ``q`` [rad or m], ``x_ref``, ``x_ee`` [m], ``error`` [m], ``min_distance``
    [m], ``link_distances`` [m], ``objective``, ``accepted``, ``antenna_length``,
    ``step_size``, ``compute_us`` [µs], ... (every field the schema has); vectors are
    ``List(Float64)`` columns. A torn log (a killed run, a full disk) gives every step
    before the tear.

    The table is a polars DataFrame (polars is baornn's one table library); its
    ``.to_pandas()`` needs pandas and pyarrow, the extra ``baornn[pandas]``.

    Raises:
        RunLogError: Not a baornn run log (or not readable).

    """
    from baornn_cli.runlog.reader import read_run

    return read_run(path).steps
