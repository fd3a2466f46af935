"""The run parameters and joint limits recorded in a run log's ``baornn.run`` metadata.

The metadata is written by ``runner.run_metadata``: ``config`` is the resolved
``RunConfig.to_dict()`` (flat run-file keys: ``traj``, ``lambda``, ``dmin``, ``c1``,
``c2``, ``ts``, ``seed``, ``controller``, ...), next to ``trajectory``,
``joint_names``, ``joint_lower``/``joint_upper``, ``link_names``, ``t0_ns``.
Older or foreign logs may lack some keys: every getter returns None then.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

PARAM_COLUMNS = ("trajectory", "controller", "Lambda", "d_min", "c1", "c2", "Ts", "seed")
"""Run parameters copied from the run's resolved config, in display order."""

# Where each parameter may live in the resolved config (first hit wins); the first alias
# is its run-file key.
_PARAM_ALIASES: dict[str, tuple[str, ...]] = {
    "trajectory": ("traj", "trajectory"),
    "controller": ("controller",),
    "Lambda": ("lambda", "Lambda", "lam"),
    "d_min": ("dmin", "d_min"),
    "c1": ("c1",),
    "c2": ("c2",),
    "Ts": ("ts", "Ts"),
    "seed": ("seed",),
}


RUN_KEY_OF_PARAM: dict[str, str] = {col: aliases[0] for col, aliases in _PARAM_ALIASES.items()}
"""Each of :data:`PARAM_COLUMNS` -> the run-file key that sets it (``Lambda`` -> ``lambda``)."""


def param_of_key(key: str) -> str | None:
    """Return the PARAM_COLUMNS column a run-file key fills (``lambda`` -> ``Lambda``), or None."""
    return next((col for col, aliases in _PARAM_ALIASES.items() if key in aliases), None)


def run_config(meta: Mapping[str, Any]) -> dict[str, Any]:
    """Return the resolved run config from ``baornn.run`` metadata (JSON string or dict)."""
    cfg = meta.get("config", {})
    if isinstance(cfg, str | bytes):
        try:
            cfg = json.loads(cfg)
        except ValueError:
            return {}
    return dict(cfg) if isinstance(cfg, Mapping) else {}


def run_params(meta: Mapping[str, Any]) -> dict[str, Any]:
    """Return the parameters of PARAM_COLUMNS from run metadata (None where absent).

    Looks in ``config``, then ``config["params"]``, then the metadata itself (the
    metadata first for the trajectory, whose name it holds). Parameters the run's controller
    does not read are None (:mod:`baornn_cli.control.uses`: a ``qp`` run has no Lambda).
    """
    cfg = run_config(meta)
    params = cfg.get("params", {})
    scopes = [cfg, params if isinstance(params, Mapping) else {}, meta]
    out: dict[str, Any] = {}
    for col, aliases in _PARAM_ALIASES.items():
        # The trajectory's name (metadata) reads better than the path it came from (config).
        order = [meta, *scopes[:2]] if col == "trajectory" else scopes
        out[col] = next((s[a] for s in order for a in aliases if s.get(a) is not None), None)
    for col in ("Lambda", "d_min", "c1", "c2", "Ts"):
        out[col] = None if out[col] is None else float(out[col])
    out["seed"] = None if out["seed"] is None else int(out["seed"])
    for col in ("trajectory", "controller"):
        out[col] = None if out[col] is None else str(out[col])
    from baornn_cli.control.uses import unused_params  # a table, no controller code

    for col in unused_params(out["controller"]):
        out[col] = None  # a baseline's run does not have BAORNN's Lambda, c1, c2
    return out


def joint_limits(meta: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray] | None:
    """Return (lower, upper) joint limits [rad or m], shape (m,), or None if not recorded.

    Reads ``joint_lower`` / ``joint_upper`` from the metadata (or its config);
    ``None`` entries (continuous joints) become ∓inf.
    """
    cfg = run_config(meta)
    for scope in (meta, cfg):
        lo, up = scope.get("joint_lower"), scope.get("joint_upper")
        if lo is not None and up is not None:

            def arr(v: Any, inf: float) -> np.ndarray:
                if isinstance(v, str):
                    v = json.loads(v)
                return np.array([inf if x is None else float(x) for x in v], dtype=float)

            return arr(lo, -math.inf), arr(up, math.inf)
    return None
