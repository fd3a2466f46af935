"""Forward kinematics and position Jacobians of a kinematic tree, compiled into arrays.

The local transform of every link (its pose in its parent's frame) is affine in
two scalars of its joint value θ::

    revolute:  T_o Rot(k, θ) = A + sin θ · B + (1 − cos θ) · C,   A = T_o, B = T_o K, C = T_o K²
    prismatic: T_o Trans(θ k) = A + θ · B,                          B = T_o [0 k; 0 0]
    fixed (or held):  T_o                                           (constant)

where K is the 4×4 cross-product matrix of the unit axis k (Rodrigues). All local
transforms come from one broadcast; world poses then take one 4×4 product per link
along the topological order. Nothing here knows about URDF files.
"""

from __future__ import annotations

import numpy as np

_EYE4 = np.eye(4)
_I1, _I2 = [1, 2, 0], [2, 0, 1]
_SMALL_BATCH = 64


class KinematicChain:
    """A compiled kinematic tree with ``m`` actuated joints and ``F`` frames (links).

    Args:
        parents: Parent frame index of each frame, shape (F,); ``parents[0] == -1``
            (the root, at the world origin) and ``parents[i] < i``.
        constant: Local transform of each frame whose joint is fixed or held at a
            constant value, shape (F, 4, 4) (rows of actuated frames are ignored).
        joint_frames: Frame index moved by each actuated joint, shape (m,), chain order.
        origins: Joint origin ``T_o`` of each actuated joint, shape (m, 4, 4).
        axes: Unit joint axes in the child frame, shape (m, 3).
        prismatic: Whether each actuated joint is prismatic, shape (m,).
    """

    __slots__ = (
        "_ABC",
        "_axes",
        "_const",
        "_joint_frames",
        "_pairs",
        "_pris_idx",
        "_prismatic",
        "ancestors",
        "n_frames",
        "n_joints",
    )  # fmt: skip

    def __init__(
        self,
        parents: np.ndarray,
        constant: np.ndarray,
        joint_frames: np.ndarray,
        origins: np.ndarray,
        axes: np.ndarray,
        prismatic: np.ndarray,
    ) -> None:
        parents = np.asarray(parents, dtype=np.int64)
        self.n_frames = len(parents)
        self.n_joints = len(joint_frames)
        if not (parents[0] == -1 and np.all(parents[1:] < np.arange(1, self.n_frames))):
            raise ValueError("frames must be in topological order, root first")
        k = np.asarray(axes, dtype=float)
        K = np.zeros((self.n_joints, 4, 4))
        K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
        K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
        E = np.zeros((self.n_joints, 4, 4))
        E[:, :3, 3] = k
        pris = np.asarray(prismatic, dtype=bool)
        A = np.asarray(origins, dtype=float)
        B = A @ np.where(pris[:, None, None], E, K)
        C = np.where(pris[:, None, None], 0.0, A @ K @ K)
        self._ABC = np.stack([A, B, C], axis=1).reshape(self.n_joints, 3, 16)
        self._axes = k.copy()
        self._prismatic = pris
        self._pris_idx = np.flatnonzero(pris)
        self._joint_frames = np.asarray(joint_frames, dtype=np.int64)
        self._const = np.asarray(constant, dtype=float).copy()
        # (frame, parent, joint index or -1): the product order of fk.
        joint_of = {int(f): j for j, f in enumerate(self._joint_frames)}
        self._pairs = tuple(
            (i, int(parents[i]), joint_of.get(i, -1)) for i in range(1, self.n_frames)
        )
        # ancestors[f, j]: joint j moves frame f.
        anc = np.zeros((self.n_frames, self.n_joints), dtype=bool)
        for i, p, j in self._pairs:
            anc[i] = anc[p]
            if j >= 0:
                anc[i, j] = True
        self.ancestors = anc

    def _local(self, Qt: np.ndarray) -> np.ndarray:
        """Return the local transforms of the actuated joints.

        Args:
            Qt: Joint values, joints first, shape (m, N).

        Returns:
            Flattened local transforms, shape (m, N, 16).
        """
        coef = np.empty((*Qt.shape, 3))
        coef[..., 0] = 1.0
        np.sin(Qt, out=coef[..., 1])
        np.cos(Qt, out=coef[..., 2])
        np.subtract(1.0, coef[..., 2], out=coef[..., 2])
        if self._pris_idx.size:
            coef[self._pris_idx, :, 1] = Qt[self._pris_idx]
            coef[self._pris_idx, :, 2] = 0.0
        # One small BLAS product per joint: (N, 3) @ (3, 16).
        return np.matmul(coef, self._ABC)

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Return the world pose of every frame for one configuration.

        Args:
            q: Joint values [rad] or [m], shape (m,).

        Returns:
            Frame poses in the world frame, shape (F, 4, 4).
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n_joints,):
            raise ValueError(f"q must have shape ({self.n_joints},), got {q.shape}")
        L = self._local(q[:, None]).reshape(self.n_joints, 4, 4)
        P = np.empty((self.n_frames, 4, 4))
        P[0] = _EYE4
        const, mm = self._const, np.matmul
        for i, p, j in self._pairs:
            mm(P[p], L[j] if j >= 0 else const[i], out=P[i])
        return P

    def fk_batch(self, Q: np.ndarray) -> np.ndarray:
        """Return the world pose of every frame for N configurations.

        Args:
            Q: Joint values [rad] or [m], shape (N, m).

        Returns:
            Frame poses in the world frame, shape (N, F, 4, 4) (a transposed view of a
            frames-first array).
        """
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.n_joints:
            raise ValueError(f"Q must have shape (N, {self.n_joints}), got {Q.shape}")
        n = Q.shape[0]
        # Frames first, so each product works on contiguous (N, 4, 4) stacks.
        P = np.empty((self.n_frames, n, 4, 4))
        P[0] = _EYE4
        const, mm = self._const, np.matmul
        if n <= _SMALL_BATCH:  # fewest calls
            L = self._local(Q.T).reshape(self.n_joints, n, 4, 4)
            for i, p, j in self._pairs:
                mm(P[p], L[j] if j >= 0 else const[i], out=P[i])
            return P.transpose(1, 0, 2, 3)
        # Large N: local transforms one joint at a time, so temporaries stay small
        # (large fresh arrays cost page faults that dominate otherwise).
        S, Cm = np.sin(Q.T), 1.0 - np.cos(Q.T)
        if self._pris_idx.size:
            S[self._pris_idx] = Q.T[self._pris_idx]
            Cm[self._pris_idx] = 0.0
        coef = np.empty((n, 3))
        coef[:, 0] = 1.0
        for i, p, j in self._pairs:
            if j >= 0:
                coef[:, 1], coef[:, 2] = S[j], Cm[j]
                mm(P[p], (coef @ self._ABC[j]).reshape(n, 4, 4), out=P[i])
            else:  # constant transform: one 2-D BLAS product
                mm(P[p].reshape(4 * n, 4), const[i], out=P[i].reshape(4 * n, 4))
        return P.transpose(1, 0, 2, 3)

    def links(self) -> list[tuple[int, int, int, np.ndarray]]:
        """Each non-root frame as ``(frame, parent, joint, T)``, topological order.

        ``joint`` is the actuated joint moving the frame (-1 if fixed or held) and ``T`` its
        joint origin ``T_o`` (actuated) or its constant local transform, shape (4, 4). With
        :attr:`axes` and :attr:`prismatic` this is the whole model (the coal engine builds
        its pinocchio model from it).
        """
        return [
            (i, p, j, (self._ABC[j, 0].reshape(4, 4) if j >= 0 else self._const[i]).copy())
            for i, p, j in self._pairs
        ]

    @property
    def axes(self) -> np.ndarray:
        """Unit axis of each actuated joint in its frame, shape (m, 3)."""
        return self._axes

    @property
    def prismatic(self) -> np.ndarray:
        """Whether each actuated joint is prismatic, shape (m,)."""
        return self._prismatic

    def point_jacobian(self, poses: np.ndarray, frame: int, p_world: np.ndarray) -> np.ndarray:
        """Return the position Jacobian of a point rigidly attached to ``frame``.

        Args:
            poses: Frame poses at the configuration, from :meth:`fk`, shape (F, 4, 4).
            frame: Index of the frame the point moves with.
            p_world: The point's world position at that configuration [m], shape (3,).

        Returns:
            d p / d q, shape (3, m): ``w × (p − o)`` for a revolute joint with world
            axis ``w`` through ``o``, ``w`` for a prismatic one, 0 for joints that do
            not move ``frame``.
        """
        jf = poses[self._joint_frames]
        w = (jf[:, :3, :3] @ self._axes[:, :, None])[..., 0]
        d = np.asarray(p_world, dtype=float) - jf[:, :3, 3]
        cols = w[:, _I1] * d[:, _I2] - w[:, _I2] * d[:, _I1]  # w x d, faster than np.cross
        if self._pris_idx.size:
            cols[self._pris_idx] = w[self._pris_idx]
        cols *= self.ancestors[frame][:, None]
        return cols.T

    def angular_jacobian(self, poses: np.ndarray, frame: int) -> np.ndarray:
        """Return the angular Jacobian of ``frame``: its world angular velocity per joint rate.

        Args:
            poses: Frame poses at the configuration, from :meth:`fk`, shape (F, 4, 4).
            frame: Index of the frame.

        Returns:
            d omega / d qdot in the world frame, shape (3, m): the world axis ``w`` of each
            revolute joint that moves ``frame``, 0 for prismatic joints and the others.
        """
        jf = poses[self._joint_frames]
        w = (jf[:, :3, :3] @ self._axes[:, :, None])[..., 0]
        if self._pris_idx.size:
            w[self._pris_idx] = 0.0
        w *= self.ancestors[frame][:, None]
        return w.T
