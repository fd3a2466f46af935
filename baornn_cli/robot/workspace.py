"""The arm's sampled workspace: where the end effector can go, estimated once per robot.

``Robot.reach`` (:mod:`baornn_cli.robot.loader`) is the sum of the link offsets, an upper bound
(a path beyond it is an error, :func:`~baornn_cli.inputs.reach.check_reach`). This module
estimates the reachable set itself: random configurations within the joint limits
(vectorised FK), then a few rounds of perturbing each direction's farthest sample outward,
give

- the **envelope**: the largest sampled distance of the end effector from the shoulder per
  direction bin (equal-area bins in the direction from the shoulder), and
- an **occupancy grid**: the coarse voxels any sampled end-effector position fell in.

A path point farther from the shoulder than the envelope in its direction (plus a margin),
or in a voxel whose neighbourhood no sample reached, is probably out of reach: the run goes
ahead with a warning (:func:`~baornn_cli.inputs.reach.check_workspace`). The result is kept in
the load cache (:mod:`baornn_cli.cache`), validated by the URDF's and this module's stamps,
so the sampling (~0.5 s) is paid once per robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baornn_cli.cache import cached
from baornn_cli.robot.model import Robot

#: Uniform random configurations within the limits.
UNIFORM_SAMPLES = 200_000
#: Refinement rounds (relative perturbation size of each) and children per direction bin.
_ROUNDS = (0.1, 0.05, 0.025, 0.012, 0.006, 0.003)
_CHILDREN = 24
#: Direction bins: equal-area in the polar cosine (_NZ) times azimuth (_NA).
_NZ, _NA = 24, 48
#: Voxels of the occupancy grid along the diameter of the sampled reach.
_VOXELS = 24
#: Slack before a point counts as beyond the envelope [m], plus this fraction of the reach.
MARGIN_M, MARGIN_REL = 0.01, 0.01
_CHUNK = 2048  # small batches: no page faults from fresh large arrays


@dataclass(frozen=True, slots=True)
class Workspace:
    """The sampled workspace of one robot's end effector (see the module docstring).

    Attributes:
        shoulder: World position of the first actuated joint at home [m], shape (3,).
        samples: Configurations evaluated (uniform plus refinement).
        reach: Largest sampled distance of the end effector from the shoulder [m].
        envelope: Largest sampled distance per direction bin, each bin's value the maximum
            over it and its neighbours [m], shape (_NZ, _NA); 0 where no sample went.
        origin: World position of the occupancy grid's corner [m], shape (3,).
        voxel: Edge of a grid voxel [m].
        occupied: Voxels an end-effector sample fell in or next to, shape (V, V, V).
    """

    shoulder: np.ndarray
    samples: int
    reach: float
    envelope: np.ndarray
    origin: np.ndarray
    voxel: float
    occupied: np.ndarray

    def allowed(self, points: np.ndarray) -> np.ndarray:
        """Sampled reach in the direction of each point from the shoulder [m], shape (N,)."""
        iz, ia = _bins(np.asarray(points, float) - self.shoulder)
        return self.envelope[iz, ia]

    def visited(self, points: np.ndarray) -> np.ndarray:
        """Whether each point lies in (or next to) a voxel a sample reached, shape (N,)."""
        idx = np.floor((np.asarray(points, float) - self.origin) / self.voxel).astype(np.int64)
        n = self.occupied.shape[0]
        inside = np.all((idx >= 0) & (idx < n), axis=1)
        out = np.zeros(len(idx), dtype=bool)
        i = idx[inside]
        out[inside] = self.occupied[i[:, 0], i[:, 1], i[:, 2]]
        return out


def _bins(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r = np.linalg.norm(v, axis=1)
    z = np.divide(v[:, 2], r, out=np.ones_like(r), where=r > 0)
    iz = np.clip(((z + 1.0) * 0.5 * _NZ).astype(np.int64), 0, _NZ - 1)
    az = np.arctan2(v[:, 1], v[:, 0])
    ia = np.clip(((az + math.pi) / (2 * math.pi) * _NA).astype(np.int64), 0, _NA - 1)
    return iz, ia


def _sample_box(robot: Robot) -> tuple[np.ndarray, np.ndarray] | None:
    lo = np.where(np.isfinite(robot.lower), robot.lower, -math.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, math.pi)
    prismatic = np.array([j.type == "prismatic" for j in robot.joints])
    if np.any(prismatic & ~(np.isfinite(robot.lower) & np.isfinite(robot.upper))):
        return None  # an unbounded slide: no finite workspace to sample
    return lo, hi


def sample_workspace(robot: Robot, seed: int = 0) -> Workspace | None:
    """Sample the end effector's workspace (uncached; see :func:`workspace`).

    Args:
        robot: The robot.
        seed: Seed of the random configurations.

    Returns:
        The workspace, or None when a prismatic joint has no finite limits.
    """
    box = _sample_box(robot)
    if box is None:
        return None
    lo, hi = box
    rng = np.random.default_rng(seed)
    shoulder = np.asarray(robot.shoulder, float)
    best_r = np.full(_NZ * _NA, -1.0)
    best_q = np.zeros((_NZ * _NA, robot.n_joints))
    positions: list[np.ndarray] = []

    def evaluate(Q: np.ndarray) -> None:
        for k in range(0, len(Q), _CHUNK):
            Qc = Q[k : k + _CHUNK]
            x = robot.chain.fk_batch(Qc)[:, robot.ee_frame, :3, 3]
            positions.append(x)
            v = x - shoulder
            r = np.linalg.norm(v, axis=1)
            iz, ia = _bins(v)
            b = iz * _NA + ia
            order = np.lexsort((r, b))  # per bin, the farthest sample last
            last = np.r_[b[order][1:] != b[order][:-1], True]
            top = order[last]
            better = r[top] > best_r[b[top]]
            best_r[b[top[better]]] = r[top[better]]
            best_q[b[top[better]]] = Qc[top[better]]

    evaluate(rng.uniform(lo, hi, size=(UNIFORM_SAMPLES, robot.n_joints)))
    span = hi - lo
    for scale in _ROUNDS:  # push each direction's farthest sample outward
        parents = best_q[best_r >= 0]
        children = np.repeat(parents, _CHILDREN, axis=0)
        children += rng.normal(0.0, 1.0, children.shape) * (scale * span)
        evaluate(np.clip(children, lo, hi))
    env = np.maximum(best_r, 0.0).reshape(_NZ, _NA)
    padded = np.pad(env, ((1, 1), (0, 0)), mode="edge")
    dilated = np.max(
        [
            np.roll(padded, s, axis=1)[1 + dz : 1 + dz + _NZ]
            for dz in (-1, 0, 1)
            for s in (-1, 0, 1)
        ],
        axis=0,
    )
    x = np.concatenate(positions)
    reach = float(env.max())
    voxel = max(2.0 * reach / _VOXELS, 1e-3)
    origin = shoulder - (reach + voxel)
    n = _VOXELS + 2
    idx = np.clip(np.floor((x - origin) / voxel).astype(np.int64), 0, n - 1)
    hit = np.zeros((n + 2, n + 2, n + 2), dtype=bool)
    hit[idx[:, 0] + 1, idx[:, 1] + 1, idx[:, 2] + 1] = True
    near = np.zeros((n, n, n), dtype=bool)  # a voxel next to a hit one counts as reached
    for dx in (0, 1, 2):
        for dy in (0, 1, 2):
            for dz in (0, 1, 2):
                near |= hit[dx : dx + n, dy : dy + n, dz : dz + n]
    return Workspace(shoulder, len(x), reach, dilated, origin, voxel, near)


def workspace(robot: Robot) -> Workspace | None:
    """The robot's sampled workspace, from the load cache or sampled once (~0.5 s).

    Keyed by the URDF, the end-effector link and the controlled joints; rebuilt when the
    URDF file or this module changes.
    """
    path = Path(robot.urdf_path)
    args = (
        str(path.resolve()),
        robot.ee_link,
        tuple(j.name for j in robot.joints),
        UNIFORM_SAMPLES,
        _ROUNDS,
        _CHILDREN,
    )
    return cached("workspace", args, lambda: (sample_workspace(robot), [path, Path(__file__)]))
