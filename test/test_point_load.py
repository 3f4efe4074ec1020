# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Point loads: generalized force, potential and power agree with each other."""

import numpy as np
from polode_ros.mechanics.elements import point_load


def test_generalized_force_is_minus_the_gradient_of_the_potential():
    """For p = (x, y) + R(angle) r, Q = -dV/dq of V = -w . p."""
    w = np.array([30.0, -9.81 * 50])
    r = np.array([0.4, -0.1])
    q = np.array([0.2, 0.7, 0.3])

    def potential(q):
        c, s = np.cos(q[2]), np.sin(q[2])
        p = q[:2] + np.array([c * r[0] - s * r[1], s * r[0] + c * r[1]])
        return point_load.potential(w[0], w[1], p[0], p[1])
    c, s = np.cos(q[2]), np.sin(q[2])
    rr = np.array([c * r[0] - s * r[1], s * r[0] + c * r[1]])
    gen = np.array(point_load.generalized(w[0], w[1], rr[0], rr[1]))
    h = 1e-6
    grad = np.array([(potential(q + e) - potential(q - e)) / (2 * h) for e in np.eye(3) * h])
    assert np.allclose(gen, -grad, rtol=1e-7)
    # and its power along any rate is Q . qdot
    qdot = np.array([0.5, -0.2, 1.5])
    v = qdot[:2] + qdot[2] * np.array([-rr[1], rr[0]])
    assert np.isclose(point_load.power(w[0], w[1], v[0], v[1]), gen @ qdot)
