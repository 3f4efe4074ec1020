# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Point loads: a force w (N, global axes) at a point.

A body's weight at its centre of mass, or an external force of given direction and
magnitude.

Generalized force w . dp/dq; potential of a constant load -w . p; power w . v_p.
"""

import numba as nb

from polode_ros.mechanics.jit import JIT


@nb.njit(**JIT)
def generalized(wx, wy, rx, ry):
    """(Q_x, Q_y, Q_angle) of w at a point with rotated offset R r from its body's frame."""
    return wx, wy, -ry * wx + rx * wy


@nb.njit(**JIT)
def potential(wx, wy, px, py):
    """Return -w . p, the potential of a constant load at p."""
    return -(wx * px + wy * py)


@nb.njit(**JIT)
def power(wx, wy, vx, vy):
    """Return w . v, the power of the load at a point moving with v."""
    return wx * vx + wy * vy
