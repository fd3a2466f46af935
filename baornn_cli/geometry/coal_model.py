"""The pinocchio model and coal shapes the coal engine queries (pinocchio and coal stay here).

The model is built from the chain the yourdfpy loader compiled (:meth:`KinematicChain.links`),
never from pinocchio's own URDF parser (see :mod:`baornn_cli.geometry.coal_engine`); link
hulls and mesh or decomposition parts are ``coal.Convex`` (coal's qhull), primitives exact
coal shapes. :func:`geometry_data` makes the per-kind ``GeometryData`` with GJK's
tolerance set.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from baornn_cli.inputs.scene import Obstacle
from baornn_cli.robot.model import Robot

#: GJK stopping tolerance, absolute [m].
GJK_TOLERANCE = 1e-12


def se3(T: np.ndarray) -> pin.SE3:
    """The pinocchio placement of a homogeneous transform, shape (4, 4)."""
    return pin.SE3(np.array(T[:3, :3]), np.array(T[:3, 3]))


def convex(points: np.ndarray) -> coal.ConvexBase:
    """A coal convex polytope: the hull of ``points`` [m], shape (N, 3), by coal's qhull."""
    vertices = coal.StdVec_Vec3s()
    for p in np.asarray(points, float):
        vertices.append(p)
    return coal.Convex.convexHull(vertices, True, "Qt")  # keep triangles: faces for GJK


def part_shape(o: Obstacle, part: int) -> coal.CollisionGeometry:
    """The exact coal shape of one obstacle part, in the obstacle frame."""
    if o.kind == "box":
        return coal.Box(*o.dims)
    if o.kind == "sphere":
        return coal.Sphere(o.dims[0])
    if o.kind == "capsule":
        return coal.Capsule(*o.dims)
    if o.kind == "cylinder":
        return coal.Cylinder(*o.dims)
    return convex(o.parts[part])  # a hull, in the obstacle frame


def geometry_data(geometry: pin.GeometryModel) -> pin.GeometryData:
    """A ``GeometryData`` of ``geometry`` whose requests run GJK to :data:`GJK_TOLERANCE`."""
    data = pin.GeometryData(geometry)
    for req in data.distanceRequests:
        req.gjk_tolerance = GJK_TOLERANCE
        req.gjk_convergence_criterion_type = coal.GJKConvergenceCriterionType.Absolute
    return data


def build_model(robot: Robot) -> tuple[pin.Model, list[int], list[pin.SE3]]:
    """The pinocchio model of a robot's compiled chain.

    Returns:
        ``(model, joint, placement)``: for each frame of ``robot.frame_names``, the pinocchio
        joint it moves with and its placement on that joint, so that its world pose is
        ``data.oMi[joint[f]] * placement[f]``.
    """
    chain = robot.chain
    model = pin.Model()
    model.name = robot.name
    n = len(robot.frame_names)
    joint, placement = [0] * n, [pin.SE3.Identity()] * n
    for f, p, j, T in chain.links():
        if j < 0:
            joint[f], placement[f] = joint[p], placement[p] * se3(T)
            continue
        axis = np.array(chain.axes[j], float)
        jm = (
            pin.JointModelPrismaticUnaligned(axis)
            if chain.prismatic[j]
            else pin.JointModelRevoluteUnaligned(axis)
        )
        joint[f] = model.addJoint(joint[p], jm, placement[p] * se3(T), robot.joints[j].name)
    return model, joint, placement
