"""One exception root for everything baornn reports to a user.

Messages are single lines of the form ``<file>: <field>: <problem> (allowed: ...)``
so the CLI can print them as they are. ``exit_code`` is what the CLI exits with.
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


def where(source: object, field: str | None = None) -> str:
    """Return the ``file: field`` prefix of an error message.

    Args:
        source: The file (or other origin) the value came from.
        field: The dotted field name inside that file, if any.
    """
    return f"{source}: {field}" if field else f"{source}"
