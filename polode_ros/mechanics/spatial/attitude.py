# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Attitude on SO(3): unit quaternions (scalar first, body to world) and rotation matrices.

The body's attitude is integrated as a quaternion (no Euler-angle singularity); the paper's
phi, theta, psi (roll about x, pitch about y, yaw about z; R = R_z(psi) R_y(theta)
R_x(phi)) are computed for output only.
"""

import numpy as np


def matrix(q):
    """Return the rotation matrix R (body to world) of the unit quaternion q = (w, x, y, z)."""
    from polode_ros.mechanics.spatial.spatial_kernel import matrix as compiled
    return compiled(np.ascontiguousarray(q, float))


def product(a, b):
    """Return the quaternion product a b (the rotation b, then a)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


def rate(q, omega_body):
    """Return dq/dt = q (0, omega) / 2 for the angular velocity in body axes."""
    return 0.5 * product(q, np.array([0.0, *omega_body]))


def exp_map(rotation_vector):
    """Return the unit quaternion of a rotation vector (axis times angle, rad)."""
    from polode_ros.mechanics.spatial.spatial_kernel import exp_map_into
    q = np.empty(4)
    exp_map_into(np.ascontiguousarray(rotation_vector, float), q)
    return q


def from_euler(phi, theta, psi):
    """Return the quaternion of R = R_z(psi) R_y(theta) R_x(phi)."""
    return product(product(exp_map([0.0, 0.0, psi]), exp_map([0.0, theta, 0.0])),
                   exp_map([phi, 0.0, 0.0]))


def euler(q):
    """Return (phi, theta, psi) of a quaternion (output only: singular at theta = +-pi/2)."""
    r = matrix(q)
    theta = float(np.arcsin(np.clip(-r[2, 0], -1.0, 1.0)))
    return float(np.arctan2(r[2, 1], r[2, 2])), theta, float(np.arctan2(r[1, 0], r[0, 0]))


def normalized(q):
    """Return q scaled to unit length, its scalar part made non-negative."""
    q = np.asarray(q, float) / np.linalg.norm(q)
    return -q if q[0] < 0.0 else q
