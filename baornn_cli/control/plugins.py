"""Controller plugins: a class named ``MODULE:CLASS``, ``FILE.py:CLASS`` or by an entry point.

A plugin is a class with a ``step(q, x_ref, xdot_ref)`` method (a
:class:`~baornn_cli.control.base.Controller`) and a ``from_setup(setup)`` classmethod (a
:class:`~baornn_cli.control.base.ControllerClass`), in any importable module, in a ``.py``
file, or registered by an installed package in the entry-point group
:data:`ENTRY_POINT_GROUP`::

    [project.entry-points."baornn.controllers"]
    greedy = "my_package.greedy:GreedyBaornn"

Every failure here is one :class:`~baornn_cli.errors.ConfigError` line starting with
``where`` (the flag or the run-file key that named the plugin).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import sys
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType
from typing import Any

from baornn_cli.errors import ConfigError

ENTRY_POINT_GROUP = "baornn.controllers"
"""Entry-point group of installed controller plugins (name -> ``module:Class``)."""


def is_spec(text: str) -> bool:
    """Whether ``text`` names a class (``MODULE:CLASS`` or ``FILE.py:CLASS``)."""
    module, sep, cls = text.rpartition(":")
    return bool(sep and module and cls)


def installed() -> dict[str, str]:
    """Installed plugins: entry-point name -> ``module:Class``, sorted by name."""
    return {ep.name: ep.value for ep in sorted(entry_points(group=ENTRY_POINT_GROUP))}


def load_entry_point(name: str, where: str) -> type | None:
    """Load the class of installed plugin ``name``; None if no such entry point."""
    for ep in entry_points(group=ENTRY_POINT_GROUP, name=name):
        try:
            obj = ep.load()
        except Exception as exc:  # a plugin's own bug: still one line
            raise ConfigError(f"{where}: plugin {name!r} ({ep.value}): {_why(exc)}") from None
        return _check_class(obj, f"{name} ({ep.value})", where)
    return None


def load_spec(spec: str, where: str) -> type:
    """Load the class ``spec`` names: ``MODULE:CLASS`` or ``FILE.py:CLASS``.

    Args:
        spec: ``package.module:Class`` (importable) or ``path/to/file.py:Class``.
        where: Prefix of error messages (``command line: --controller``).

    Raises:
        ConfigError: No such file or module, the import fails, no such class, or the class
            is not a controller.
    """
    module_name, _, cls_name = spec.rpartition(":")
    module = _import_file(module_name, where) if _is_path(module_name) else None
    if module is None:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and module_name.startswith(exc.name):
                raise ConfigError(
                    f"{where}: {spec}: no module named {module_name!r} (allowed: an importable "
                    "module or a .py file, then :CLASS)"
                ) from None
            raise ConfigError(f"{where}: {spec}: import failed: {_why(exc)}") from None
        except Exception as exc:
            raise ConfigError(f"{where}: {spec}: import failed: {_why(exc)}") from None
    obj = getattr(module, cls_name, None)
    if obj is None:
        found = sorted(n for n, v in vars(module).items() if _is_controller_class(v))
        hint = f"controller classes there: {', '.join(found)}" if found else "none there"
        raise ConfigError(f"{where}: {spec}: no class {cls_name!r} in {module_name} ({hint})")
    return _check_class(obj, spec, where)


def _is_path(module_name: str) -> bool:
    return module_name.endswith(".py") or "/" in module_name or "\\" in module_name


def _import_file(path_text: str, where: str) -> ModuleType:
    """Import a ``.py`` file as a module of its own (once per resolved path and process)."""
    path = Path(path_text).expanduser()
    if not path.is_file():
        raise ConfigError(f"{where}: {path_text}: no such file (allowed: a .py file, then :CLASS)")
    resolved = path.resolve()
    digest = hashlib.sha1(str(resolved).encode()).hexdigest()[:10]
    name = f"baornn_plugin_{resolved.stem}_{digest}"  # unique, importable by pickle
    if name in sys.modules:
        return sys.modules[name]
    module_spec = importlib.util.spec_from_file_location(name, resolved)
    if module_spec is None or module_spec.loader is None:
        raise ConfigError(f"{where}: {path_text}: not a Python file")
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[name] = module  # dataclasses and pickling look the module up by name
    try:
        module_spec.loader.exec_module(module)
    except Exception as exc:  # SyntaxError, ImportError, NameError, ...: the plugin's bug
        del sys.modules[name]
        raise ConfigError(f"{where}: {path_text}: import failed: {_why(exc)}") from None
    return module


def _is_controller_class(obj: Any) -> bool:
    return (
        isinstance(obj, type)
        and callable(getattr(obj, "step", None))
        and callable(getattr(obj, "from_setup", None))
    )


def _check_class(obj: Any, spec: str, where: str) -> type:
    if not _is_controller_class(obj):
        what = f"a class without {_missing(obj)}" if isinstance(obj, type) else "not a class"
        raise ConfigError(
            f"{where}: {spec}: {what} (allowed: a controller class with step(q, x_ref, "
            "xdot_ref) and a from_setup(setup) classmethod; see docs/controllers.md)"
        )
    return obj


def _missing(cls: type) -> str:
    names = [n for n in ("step", "from_setup") if not callable(getattr(cls, n, None))]
    return " and ".join(f"{n}()" for n in names)


def _why(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    if isinstance(exc, SyntaxError) and exc.lineno is not None:
        text = f"{exc.msg} (line {exc.lineno})"
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
