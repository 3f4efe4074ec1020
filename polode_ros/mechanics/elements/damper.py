# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Tunable viscous damper: T = u l_dot, the damping coefficient u (N s/m) commanded directly.

The ideal actuator: the commanded coefficient acts at once.  Dissipated power u l_dot^2.
"""

import numba as nb

from polode_ros.mechanics.elements.schema import damping_command
from polode_ros.mechanics.jit import JIT

SECTION = 'dampers'
KEYS = ('nominal', 'bounds')
CONTROLLED = True
STATES = ()


def parse(entry, key, source):
    """Validate a damper entry: nominal and bounds [u_min, u_max], N s/m."""
    return damping_command(entry, key, source)


def parameters(fields, length):
    """Return no parameters: the coefficient is the input."""
    return ()


def initial_states(fields):
    """Return no internal states."""
    return ()


@nb.njit(**JIT)
def law(p, length, ldot, u, z, out):
    """Write T = u l_dot and its derivatives."""
    out[0] = u * ldot
    out[1] = 0.0
    out[2] = u
    out[3] = ldot


@nb.njit(**JIT)
def rate(p, length, ldot, u, z, out):
    """Return (no internal states)."""


@nb.njit(**JIT)
def energy(p, length, z):
    """Return 0: a damper stores nothing."""
    return 0.0 * length


@nb.njit(**JIT)
def dissipation(p, length, ldot, u, z):
    """Return u l_dot^2."""
    return u * ldot * ldot
