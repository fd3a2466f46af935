"""One exception root for everything baornn reports to a user.

Messages are single lines of the form ``<file>: <field>: <problem> (allowed: ...)``
so the CLI can print them as they are. ``exit_code`` is what the CLI exits with.

The errors and their exit codes:

- :class:`BaornnError` (1): the root; catch it to catch every error raised on purpose.

  - :class:`InputError` (2): bad user input; nothing was run or written.

    - :class:`ModelError` (2): a URDF or robot model that cannot be used.
    - :class:`SceneError` (2): a scene file or obstacle that cannot be used.
    - :class:`TrajectoryError` (2): a trajectory file that cannot be used, or a path
      the robot cannot reach.
    - :class:`ConfigError` (2): a run or sweep configuration value that cannot be used
      (unknown key, wrong type, out of range, unknown controller or gain).
    - :class:`InfeasibleError` (2): a run that cannot start (the start pose violates a
      constraint).
    - :class:`RunLogError` (2): a run log that is not an MCAP file, or holds no steps.
    - :class:`OutputExistsError` (2): an output file exists and ``--force`` was not given.

  - :class:`LogWriteError` (1): the run log could not be written (disk full, file too
    large); the run stopped, and the log keeps the steps written before the failure.

The command line (:mod:`baornn_cli.cli.app`) also exits with 130 after Ctrl-C, with 2 on a
usage error (an unknown option, a missing argument), and with 1 on an internal error (a
bug, printed as one ``internal error:`` line).
"""

from __future__ import annotations


class BaornnError(Exception):
    """Root of all errors baornn raises on purpose; the message is user-facing."""

    exit_code = 1


class InputError(BaornnError):
    """Bad user input: a file, field or option that cannot be used (exit code 2)."""

    exit_code = 2


class ModelError(InputError):
    """A URDF or robot model that cannot be used."""


class SceneError(InputError):
    """A scene file or obstacle that cannot be used."""


class TrajectoryError(InputError):
    """A trajectory file that cannot be used, or a path the robot cannot reach."""


class ConfigError(InputError):
    """A run or sweep configuration value outside its allowed range."""


class InfeasibleError(InputError):
    """A run that cannot start: the start pose violates a constraint."""


class RunLogError(InputError):
    """A run log that is not an MCAP file, or holds no baornn steps."""


class OutputExistsError(InputError):
    """An output file exists and ``--force`` was not given."""


class LogWriteError(BaornnError):
    """The run log could not be written (disk full, file too large): the run stopped (exit 1).

    Raised by the recorder (:mod:`baornn_cli.runlog.outfile`); the steps written before the
    failure stay in the log, which ``baornn report`` reads up to the tear.
    """


def where(source: object, field: str | None = None) -> str:
    """Return the ``file: field`` prefix of an error message.

    Args:
        source: The file (or other origin) the value came from.
        field: The dotted field name inside that file, if any.
    """
    return f"{source}: {field}" if field else f"{source}"
