"""The angular rows of a velocity controller's task: the orientation part of a 6-D (or 5-D) task.

For a rotation target, with ``e_o = log(R_ref R^T)`` (the world-frame rotation vector that
takes the end-effector frame onto the reference, length ``theta``)::

    w_o J_o qdot = w_o (omega_ref + K e_o)              3 rows

and for an ``axis`` target (the frame's ``axis`` ``a = R axis`` along ``toward``), whose spin
about ``a`` is free, the same restricted to the two directions ``P`` perpendicular to ``a``::

    w_o P J_o qdot = w_o P (K e_o),   e_o = theta (a x toward) / |a x toward|   2 rows

``J_o`` is the geometric Jacobian's angular part (world frame,
:meth:`~baornn_cli.geometry.engine.Engine.ee_angular_jacobian`). The rows are weighted by
``w_o`` [m/rad] so that a damped pseudo-inverse trades metres and radians as BAORNN's
objective does. scipy's ``Rotation`` gives the logarithm.
"""

from __future__ import annotations

import numpy as np

from baornn_cli.control.objective import State
from baornn_cli.control.oriented import OrientedObjective

__all__ = ["orientation_rows"]


def orientation_rows(
    objective: OrientedObjective, state: State, K: float, poses: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The weighted angular rows ``(J_o, v_o)`` of the task at ``state`` (module docstring).

    Args:
        objective: The objective with its step's orientation reference set.
        state: The configuration's state (with ``R_ee``).
        K: Feedback gain [1/s].
        poses: The engine's frame poses at ``state.q`` if already known.

    Returns:
        ``(J_o (3, m), v_o (3,))``, or ``(2, m)`` and ``(2,)`` for an ``axis`` target.
    """
    from scipy.spatial.transform import Rotation  # here: a position-only start needs no scipy

    assert state.R_ee is not None
    w = objective.weight
    Jo = objective.engine.ee_angular_jacobian(state.q, poses)
    R = np.array(state.R_ee).reshape(3, 3)
    if objective.axis is None:
        R_ref = np.array(objective.reference).reshape(3, 3)
        e = Rotation.from_matrix(R_ref @ R.T).as_rotvec()
        return w * Jo, w * (np.asarray(objective.angular_velocity) + K * e)
    a = R @ np.array(objective.axis)
    toward = np.array(objective.reference)
    c = np.cross(a, toward)
    s = float(np.linalg.norm(c))
    e = c / s * objective.orientation_error(state) if s > 1e-12 else np.zeros(3)
    # Two unit directions perpendicular to a: the spin about a is left out of the task.
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    P = np.vstack([u, np.cross(a, u)])
    return w * (P @ Jo), w * (P @ (K * e))
