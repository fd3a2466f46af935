"""Which run parameters each built-in controller reads.

``--lambda``, ``--c1`` and ``--c2`` are BAORNN's (the penalty weight and the antennae); the
baselines take their own gains (``--gain``) and ignore them. A report row, a figure's labels
and the run summary show a parameter only for controllers that read it (``null`` otherwise),
and a sweep runs a grid cell once when it differs only in parameters its controller ignores.
``d_min`` and ``Ts`` are every run's (``d_min`` also defines the clearance metrics), and the
seed names the run. A plugin declares what it reads with a class attribute ``uses`` (a
tuple of these names); without it, every parameter is taken as read.
"""

from __future__ import annotations

__all__ = ["CONTROLLER_PARAMS", "USES", "unused_params"]

CONTROLLER_PARAMS = ("Lambda", "c1", "c2")
"""Report parameters some controllers ignore (report column names)."""

USES: dict[str, frozenset[str]] = {
    "baornn": frozenset(CONTROLLER_PARAMS),
    "jmpi": frozenset(),
    "jmpi-nullspace": frozenset(),
    "qp": frozenset(),
}
"""The parameters of :data:`CONTROLLER_PARAMS` each built-in controller reads."""

RUN_KEYS = {"Lambda": "lambda", "c1": "c1", "c2": "c2"}
"""Report parameter -> the run-file key (and option, ``--lambda``) that sets it."""


def unused_params(controller: str | None, uses: frozenset[str] | None = None) -> frozenset[str]:
    """Return the report parameters ``controller`` ignores (empty if it is not known).

    Args:
        controller: A run's controller name (a built-in, or a plugin spec).
        uses: What the controller declares (a plugin's ``uses``); None: look it up in
            :data:`USES` (unknown names read everything).
    """
    if uses is None:
        uses = USES.get(controller or "")
    return frozenset() if uses is None else frozenset(CONTROLLER_PARAMS) - uses
