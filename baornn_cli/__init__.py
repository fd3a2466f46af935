"""baornn: batch experiments with the BAORNN controller for redundant manipulators.

The Python API (docs/api.md): :func:`run` an experiment and get its log and summary,
:func:`read_steps` of a log into a ``polars.DataFrame``, and the loaders
:func:`load_robot`, :func:`load_scene` and :func:`load_trajectory`. Each name is imported on
first use, so ``import baornn_cli`` stays cheap (the command line imports only what it needs).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

__all__ = [
    "BaornnError",
    "ConfigError",
    "RunOutcome",
    "__version__",
    "load_robot",
    "load_scene",
    "load_trajectory",
    "read_steps",
    "run",
]

_LAZY = {
    "run": "baornn_cli.api",
    "read_steps": "baornn_cli.api",
    "RunOutcome": "baornn_cli.api",
    "load_robot": "baornn_cli.robot.loader",
    "load_scene": "baornn_cli.inputs.scene",
    "load_trajectory": "baornn_cli.inputs.trajectory",
    "BaornnError": "baornn_cli.errors",
    "ConfigError": "baornn_cli.errors",
}

if TYPE_CHECKING:
    from baornn_cli.api import RunOutcome, read_steps, run
    from baornn_cli.errors import BaornnError, ConfigError
    from baornn_cli.inputs.scene import load_scene
    from baornn_cli.inputs.trajectory import load_trajectory
    from baornn_cli.robot.loader import load_robot


def __getattr__(name: str) -> Any:
    """Import an API name on first use (PEP 562)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'baornn_cli' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
