"""First-order models of the arm's geometry near a state, with rigorous remainders (no FK).

Around a base configuration ``q0`` (all joints revolute) every point ``p`` rigidly attached
to a link moves, for ``q = q0 + Δ`` along the straight joint-space segment, as

    p(q) = p(q0) + J_p(q0) Δ + r,    |r| <= (1/2) sum_k a_k ρ_k (3 S_k + a_k)  =:  a^T W a,

with ``a = |Δ|``, ``S_k = sum_{j<k} a_j`` over the joints that move the point, and ``ρ_k``
a configuration-independent bound on the point's distance from joint k's axis point.
(``ṗ = Σ Δ_j w_j × (p − o_j)``; differentiating once more, ``ẇ_j`` and ``ȯ_j`` come from
the joints before j, so ``|p̈| <= Σ_k a_k ρ_k (3 S_k + a_k)``; Taylor's remainder is half
its maximum.) On the paper's path a step moves the joints by ~1e-3 rad, and the
remainder is a few µm.

A :class:`LocalModel` applies this to everything a BAORNN comparison needs:

- the end effector: the tracking term ``||x_ref − f(q)||`` within ``± r_ee``;
- each *contender* link (one whose distance can be the minimum nearby): the base witness
  point carried with the link bounds its distance above, and the link's support along
  the base certificate's slab normal, vertex by vertex, bounds it below;
- every other link: its base distance minus its largest point motion, a floor far above
  the minimum (contenders are chosen with a margin for steps up to :data:`D_CAP`).

So most comparisons of the optimised controller are decided with one small matrix
product and no FK and no distance query; the intervals enclose the *computed* values
(FK rounding, the certificate's ``EXACT_TOL``), so a decision taken from them is the
plain path's decision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baornn_cli.collision import BOUND_EPS, Witnesses
from baornn_cli.convex import EXACT_TOL

#: Largest joint step ``max(lambda, delta) * |b|_1`` [rad] a model answers for (steady
#: tracking on the paper's path: ~3e-3).
D_CAP = 0.006
#: Slack on every interval [m]: FK and product rounding (~1e-15 m) and the certificate.
_SLACK = EXACT_TOL + BOUND_EPS


def remainder_forms(reach: np.ndarray, moves: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Quadratic forms ``W`` of the remainder bound ``a^T W a``, one per frame.

    Args:
        reach: :meth:`KinematicChain.joint_reach` of the frames, shape (n, m).
        moves: Which joints move each frame, shape (n, m) bool.
        radius: Largest distance of the frame's points from its origin [m], shape (n,)
            (0 for the frame origin itself, the hull radius for a link's hull).

    Returns:
        Shape (n, m, m): ``W[k, k] = ρ_k / 2`` and ``W[k, j] = 3 ρ_k / 2`` for ``j < k``,
        ``ρ_k`` the reach plus the radius, over the joints that move the frame (0 elsewhere).
    """
    mv = moves.astype(float)
    rho = (reach + radius[:, None]) * mv  # (n, m)
    m = reach.shape[1]
    below = np.tril(np.ones((m, m)), -1)[None] * mv[:, None, :]  # j < k, j moves the frame
    return 1.5 * rho[:, :, None] * below + 0.5 * rho[:, :, None] * np.eye(m)[None]


@dataclass(frozen=True, slots=True)
class LinkConstants:
    """What models of one robot and world share (configuration independent).

    Attributes:
        moves: Which joints move the end effector (row 0) and each link, shape (1 + L, m).
        W: Remainder forms of the end effector (0) and each link's hull, shape (1 + L, m, m).
        spread: How far each link's computed distance can move for a step within reach
            [m], L floats: its largest point speed per unit ``|Δ|_1`` [m/rad] times
            :data:`D_CAP`, plus twice the slack.
        hulls_h: Padded homogeneous link hulls, link frame, shape (L, 4, V).
    """

    moves: np.ndarray
    W: np.ndarray
    spread: list[float]
    hulls_h: np.ndarray


def link_constants(
    reach: np.ndarray,
    moves: np.ndarray,
    ee: int,
    frames: np.ndarray,
    radius: np.ndarray,
    hulls_h: np.ndarray,
) -> LinkConstants:
    """:class:`LinkConstants` from :meth:`KinematicChain.joint_reach` and ``ancestors``.

    Args:
        reach: Joint reach of every frame, shape (F, m).
        moves: Which joints move every frame, shape (F, m) bool.
        ee: End-effector frame.
        frames: Frame of each collision link, shape (L,).
        radius: Hull radius of each link [m], shape (L,).
        hulls_h: Padded homogeneous link hulls, shape (L, 4, V).
    """
    rows = np.concatenate([[ee], frames])
    rad = np.concatenate([[0.0], radius])
    rate = ((reach[frames] + radius[:, None]) * moves[frames]).max(axis=1)
    spread = (rate * D_CAP + 2 * _SLACK).tolist()
    W = remainder_forms(reach[rows], moves[rows], rad)
    return LinkConstants(moves[rows].astype(float), W, spread, hulls_h)


@dataclass(frozen=True, slots=True)
class LocalModel:
    """A base state's geometry, linear in ``Δ = q − q0`` (rows: see :func:`build_model`).

    Attributes:
        q0: Base configuration, shape (m,).
        c0: Row values at ``q0``: ``−x_ee``, then ``p_obs − p_w`` per contender, then the
            support ``u·v`` of each contender's hull vertices that can be its maximum,
            shape (R,).
        M: Row derivatives, shape (R, m).
        contenders: Link indices of the C contender links, shape (C,).
        starts: First support row of each contender (relative to the support rows), (C,).
        obs_min: Obstacle support ``min u·x`` of each contender's slab, C floats.
        W: Remainder forms of the end effector and each contender, shape (1 + C, m, m).
        floor: Lower bound of every other link's computed distance for steps up to
            :data:`D_CAP` [m] (inf if there are none).
    """

    q0: np.ndarray
    c0: np.ndarray
    M: np.ndarray
    contenders: np.ndarray
    starts: np.ndarray
    obs_min: tuple[float, ...]
    W: np.ndarray
    floor: float

    @property
    def n_contenders(self) -> int:
        """Number C of contender links."""
        return len(self.contenders)


#: ``skew(w).ravel() == w @ _SKEW``: the cross-product matrix of a vector.
_SKEW = np.zeros((3, 9))
_SKEW[2, 1], _SKEW[1, 2], _SKEW[2, 3] = -1.0, 1.0, 1.0
_SKEW[0, 5], _SKEW[1, 6], _SKEW[0, 7] = -1.0, -1.0, 1.0


def build_model(
    q0: np.ndarray,
    axes: tuple[np.ndarray, np.ndarray],
    x_ee: np.ndarray,
    k: LinkConstants,
    links: tuple[np.ndarray, np.ndarray, Witnesses],
) -> LocalModel | None:
    """The local model of a base state: its end effector and its links.

    Args:
        q0: Base configuration, shape (m,).
        axes: :meth:`KinematicChain.joint_axes` at the base, ``(w, o)`` each (m, 3).
        x_ee: End-effector position [m], shape (3,).
        k: The robot's and world's :class:`LinkConstants`.
        links: ``(T_links (L, 4, 4), d (L,), witnesses)``: the links' base poses, computed
            distances [m] and witnesses (one obstacle without radius).

    Returns:
        The model, or None if a link touches the obstacle at the base.
    """
    wj, oj = axes
    m = len(q0)
    K = (wj @ _SKEW).reshape(m, 3, 3)  # w_j × p = K_j p
    Ks, kc = K.reshape(3 * m, 3), (K @ oj[:, :, None]).reshape(3 * m, 1)
    T, d, w = links
    if not (d > 0).all():
        return None
    # Contenders: links whose distance can come within reach of the minimum for any step
    # up to D_CAP; the others share one floor.
    dl, spread = d.tolist(), k.spread
    top = min(di + si for di, si in zip(dl, spread, strict=True))
    cl = [i for i, (di, si) in enumerate(zip(dl, spread, strict=True)) if di - si <= top]
    others = [di - si for di, si in zip(dl, spread, strict=True) if di - si > top]
    floor = min(others, default=math.inf)
    cont, rows = np.array(cl), [0, *(i + 1 for i in cl)]  # rows: ee, then the contenders
    mv = k.moves[rows]  # (1 + C, m)
    # Cross products with the joint axes, in one product: the end effector's and the
    # contenders' witness points (point Jacobians), and the slab normals u (u × w_j).
    u = w.normal[cont]
    X = Ks @ np.vstack([x_ee, w.p_link[cont], u]).T  # (3m, 1 + 2C)
    C = len(cl)
    J = (X[:, : 1 + C] - kc).reshape(m, 3, -1).transpose(2, 1, 0) * mv[:, None, :]
    uw = -X[:, 1 + C :].reshape(m, 3, -1).transpose(2, 0, 1) * mv[1:, :, None]  # (C, m, 3)
    # Supports u·v of the hull vertices along u, and their derivatives
    # u·(w_j × (v − o_j)) = (v − o_j)·(u × w_j). A vertex whose support is more than
    # twice the spread below the maximum cannot become the maximum: it is left out.
    Vh = T[cont, :3, :] @ k.hulls_h[cont]  # (C, 3, V) world vertices
    s0 = (u[:, None, :] @ Vh)[:, 0]  # (C, V)
    keep = s0 >= s0.max(axis=1, keepdims=True) - 2 * np.array(spread)[cont, None]
    ci, vi = np.nonzero(keep)
    G = Vh.transpose(0, 2, 1) @ uw.transpose(0, 2, 1)  # (C, V, m)
    G_k = G[ci, vi] - (oj[None] * uw).sum(axis=2)[ci]
    c0 = np.concatenate([-x_ee, (w.p_obs[cont] - w.p_link[cont]).ravel(), s0[ci, vi]])
    M = np.concatenate([-J.reshape(-1, m), G_k])
    starts = np.searchsorted(ci, np.arange(len(cont)))
    obs_min = tuple(w.obs_min[cont].tolist())
    return LocalModel(q0, c0, M, cont, starts, obs_min, k.W[rows], floor)


@dataclass(frozen=True, slots=True)
class Columns:
    """A model evaluated at N configurations (columns) in G groups of N/G columns.

    Column n is ``q0 + s_n b_g`` (clipped to the joint limits), ``g = n // (N/G)``: each
    group one direction ``b_g``, each column one step ``s_n`` along it. Bounds are read
    column by column (:meth:`bounds`), only for the columns a caller needs.

    Attributes:
        model: The model.
        ee: The linearised end effector, negated: ``-(x_ee + J Δ)``, 3 x N (lists).
        norms: Each contender's linearised witness gap, C x N.
        support: Each contender's largest linearised vertex support, C x N.
        quad: Remainder forms ``|b_g|^T W |b_g|`` of the end effector and each contender,
            (1 + C) x G.
        scale2: ``s_n**2`` of each column, N floats.
        per_group: Columns per group, N/G.
    """

    model: LocalModel
    ee: list[list[float]]
    norms: list[list[float]]
    support: list[list[float]]
    quad: list[list[float]]
    scale2: list[float]
    per_group: int

    def bounds(self, n: int, x_ref: list[float]) -> tuple[float, float, float, float]:
        """``(e_lo, e_hi, d_lo, d_hi)`` of column n against reference ``x_ref`` [m].

        The computed tracking term and the computed minimum link distance lie in these
        intervals (``d_lo`` is -inf where contact cannot be excluded).
        """
        ee, quad, s2, g = self.ee, self.quad, self.scale2[n], n // self.per_group
        e0, e1, e2 = x_ref[0] + ee[0][n], x_ref[1] + ee[1][n], x_ref[2] + ee[2][n]
        e = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        r = quad[0][g] * s2 + BOUND_EPS
        e_lo, e_hi = max(e - r, 0.0), e + r
        m = self.model
        lo, hi, norms, support = m.floor, math.inf, self.norms, self.support
        for c, om in enumerate(m.obs_min):
            r = quad[c + 1][g] * s2 + _SLACK
            hi = min(hi, norms[c][n] + r)
            lo = min(lo, om - support[c][n] - r)
        return e_lo, e_hi, (lo if lo > 0.0 else -math.inf), hi


def local_columns(model: LocalModel, Q: np.ndarray, a: np.ndarray, scale: np.ndarray) -> Columns:
    """Evaluate a model at configurations near its base (see :class:`Columns`).

    Args:
        model: The base's model.
        Q: The columns' configurations, shape (N, m).
        a: ``|b_g|`` of each group's direction, shape (G, m).
        scale: ``|s_n|`` of each column, shape (N,), with ``s_n |b_g|_1 <= D_CAP``;
            ``|Q[n] - q0| <= |s_n| |b_g|`` componentwise.

    Returns:
        The :class:`Columns`.
    """
    C = model.n_contenders
    Z = model.M @ (Q - model.q0).T  # (R, N)
    Z += model.c0[:, None]
    g = Z[3 : 3 * (1 + C)]
    norms = np.sqrt((g * g).reshape(C, 3, -1).sum(axis=1)).tolist()
    quad = ((a @ model.W) * a).sum(axis=2).tolist()  # (1 + C, G)
    support = np.maximum.reduceat(Z[3 * (1 + C) :], model.starts, axis=0).tolist()
    s2 = (scale * scale).tolist()
    return Columns(model, Z[:3].tolist(), norms, support, quad, s2, len(Q) // len(a))
