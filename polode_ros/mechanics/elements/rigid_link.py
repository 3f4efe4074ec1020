# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Rigid link: the exact distance constraint of paper eq. 42 between two points.

    Gamma_k(q) = |x_a - x_b|^2 - l_k^2 = 0

Its gradient 2 (x_a - x_b) . d(x_a - x_b)/dq and its quadratic velocity term
gamma_k = 2 (|v_a - v_b|^2 + (x_a - x_b) . (c_a - c_b)) (c: centripetal accelerations),
with which Gamma_q q_ddot + gamma = 0.  The kernel closes the links with Newton's method
(coordinate partitioning, DESIGN §3) through these functions.
"""

import numba as nb

from polode_ros.mechanics.jit import JIT


@nb.njit(**JIT)
def residual(dx, dy, length):
    """Gamma = |d|^2 - l^2 for the difference d = x_a - x_b."""
    return dx * dx + dy * dy - length * length


@nb.njit(**JIT)
def residual_metres(gamma, length):
    """Return the length error in metres that Gamma corresponds to, to first order."""
    return gamma / (2.0 * length)


@nb.njit(**JIT)
def velocity_term(dx, dy, dvx, dvy, dcx, dcy):
    """Gamma = 2 (|d_dot|^2 + d . d_c), the quadratic velocity term of the constraint."""
    return 2.0 * (dvx * dvx + dvy * dvy + dx * dcx + dy * dcy)
