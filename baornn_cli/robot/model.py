"""The robot model: actuated joints, limits, link geometry and fast FK / Jacobians.

:class:`Robot` is what the controllers, the geometry engines and the run log see; it is
built by :func:`baornn_cli.robot.loader.load_robot` (URDF -> chain), whose end effector is
chosen by :mod:`baornn_cli.robot.end_effector`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baornn_cli.robot.kinematics import KinematicChain
from baornn_cli.robot.link_geometry import LinkGeometry

__all__ = ["Joint", "LinkGeometry", "Robot", "RobotPart"]


@dataclass(frozen=True, slots=True)
class Joint:
    """An actuated joint.

    Attributes:
        name: URDF joint name.
        type: ``"revolute"``, ``"continuous"`` or ``"prismatic"``.
        lower: Lower position limit [rad] or [m]; -inf for continuous joints.
        upper: Upper position limit [rad] or [m]; +inf for continuous joints.
        velocity: Velocity limit [rad/s] or [m/s]; inf if the URDF gives none.
    """

    name: str
    type: str
    lower: float
    upper: float
    velocity: float


@dataclass(frozen=True, slots=True)
class RobotPart:
    """One robot of a composed model (a ``robots:`` entry), as placed in the world.

    Attributes:
        name: The robot's name: the prefix of its joint and link names (``left/joint_1``).
        robot: The robot as loaded alone (its own names, its base at the origin).
        base: Its base pose in the world, shape (4, 4).
        joints: Its slice of the composed robot's joints (``q[joints]``).
        frames: Its slice of the composed robot's frames.
        links: Its slice of the composed robot's collision links.
    """

    name: str
    robot: Robot
    base: np.ndarray
    joints: slice
    frames: slice
    links: slice


@dataclass(frozen=True, slots=True)
class Robot:
    """A manipulator ready for control: fast FK, Jacobians, limits, link geometry.

    Attributes:
        name: Robot name from the URDF.
        urdf_path: The URDF file it was loaded from.
        joints: The m actuated joints from the root to ``ee_link``, chain order.
        frame_names: Every URDF link, topological order (root first); index of ``fk`` poses.
        collision_links: Links with collision geometry, in frame order; this is the
            order of link distances everywhere.
        collision_frames: Index into ``frame_names`` of each collision link, shape (L,).
        ee_link: End-effector link; the end effector is its frame origin.
        ee_frame: Index of ``ee_link`` in ``frame_names``.
        ee_reason: Why ``ee_link`` is the end effector (one phrase: given, or which default
            rule chose it; see :func:`~baornn_cli.robot.loader.load_robot`).
        held: Actuated joints off the chain (e.g. gripper fingers) and the value they are
            held at [rad] or [m]: 0 clipped into their limits.
        warnings: Things about the chain the user should know (one line each, without the
            URDF file that users prefix), e.g. a prismatic joint after the last revolute one
            (an ``ee_link`` on a finger).
        lower: Lower joint limits [rad] or [m], shape (m,).
        upper: Upper joint limits [rad] or [m], shape (m,).
        velocity: Joint velocity limits [rad/s] or [m/s], shape (m,).
        home: The default start pose (:func:`~baornn_cli.robot.loader.default_start`): 0 where
            0 lies strictly inside the limits, else the middle of the limits [rad] or [m],
            shape (m,).
        shoulder: World position of the first actuated joint at home [m], shape (3,).
        reach: Upper bound on ``||x_ee - shoulder||`` over all configurations [m].
        chain: The compiled kinematics.
        parts: The robots composed into this one (:mod:`baornn_cli.robot.compose`), empty
            for a robot loaded from one URDF.
        arm_of: The arm (index into ``parts``) of each collision link, shape (L,); empty
            for a robot from one URDF. Links of different arms form the arm–arm pairs.
        ee_frames: Index into ``frame_names`` of every task's end effector (``ee_frame``
            first), when the robot has several; empty for one end effector.
        ee_rule: Which rule chose ``ee_link``: ``given``, ``srdf``, or a default rule of
            :func:`~baornn_cli.robot.end_effector.choose_ee` (``last-revolute``, ``palm``,
            ``tool``, ``tip``).
        srdf: What was taken from an SRDF (file, group, state and why; the number of
            disabled pairs), or None without one.
        disabled_pairs: Link-name pairs (sorted per pair) whose collisions the SRDF
            disables: never self pairs (nor arm-arm pairs).
    """

    name: str
    urdf_path: Path
    joints: tuple[Joint, ...]
    frame_names: tuple[str, ...]
    collision_links: tuple[LinkGeometry, ...]
    collision_frames: np.ndarray
    ee_link: str
    ee_frame: int
    ee_reason: str
    held: tuple[tuple[str, float], ...]
    warnings: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    home: np.ndarray
    shoulder: np.ndarray
    reach: float
    chain: KinematicChain
    parts: tuple[RobotPart, ...] = ()
    arm_of: tuple[int, ...] = ()
    ee_frames: tuple[int, ...] = ()
    ee_rule: str = "given"
    srdf: Mapping[str, str] | None = None
    disabled_pairs: frozenset[tuple[str, str]] = frozenset()

    @property
    def n_joints(self) -> int:
        """Number m of actuated joints."""
        return len(self.joints)

    def fk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return every frame's world pose and the end-effector position.

        Args:
            q: Joint values [rad] or [m], shape (m,).

        Returns:
            ``(poses, x_ee)``: poses of ``frame_names``, shape (F, 4, 4); end-effector
            position [m], shape (3,).
        """
        P = self.chain.fk(q)
        return P, P[self.ee_frame, :3, 3].copy()

    def fk_batch(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return :meth:`fk` for N configurations at once.

        Args:
            Q: Joint values [rad] or [m], shape (N, m).

        Returns:
            ``(poses, x_ee)`` of shapes (N, F, 4, 4) and (N, 3).
        """
        P = self.chain.fk_batch(Q)
        return P, P[:, self.ee_frame, :3, 3].copy()

    def point_jacobian(
        self, q: np.ndarray, frame: int, p_world: np.ndarray, *, poses: np.ndarray | None = None
    ) -> np.ndarray:
        """Return the position Jacobian of a point rigidly attached to frame ``frame``.

        Args:
            q: Joint values [rad] or [m], shape (m,).
            frame: Index into ``frame_names`` of the frame the point moves with.
            p_world: World position of the point at ``q`` [m], shape (3,).
            poses: ``fk(q)[0]`` if already computed (saves one FK), shape (F, 4, 4).

        Returns:
            d p_world / d q, shape (3, m).
        """
        P = self.chain.fk(q) if poses is None else poses
        return self.chain.point_jacobian(P, frame, p_world)

    def ee_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Return the end-effector position Jacobian d x_ee / d q, shape (3, m)."""
        P = self.chain.fk(q)
        return self.chain.point_jacobian(P, self.ee_frame, P[self.ee_frame, :3, 3])
