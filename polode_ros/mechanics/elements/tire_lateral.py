# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Tire, lateral: a linear spring and damper from the contact patch to the ground.

The element acts along the horizontal (``AXIS``): its length l is the lateral position of
its first point (the contact point W) relative to its second (a ground point), measured
from the file's geometry, so T = k_y (l - l_0) + c_y l_dot holds the patch where it
started (the tire's lateral stiffness, no sliding).  Energy k_y (l - l_0)^2 / 2,
dissipated power c_y l_dot^2.
"""

import numba as nb

from polode_ros.mechanics.elements.schema import need, number
from polode_ros.mechanics.jit import JIT

SECTION = 'tires_lateral'
KEYS = ('stiffness', 'damping')
CONTROLLED = False
STATES = ()
AXIS = (1.0, 0.0)


def parse(entry, key, source):
    """Validate stiffness k_y >= 0 (N/m) and damping c_y >= 0 (N s/m)."""
    return {'stiffness': number(need(entry, 'stiffness', key, source), key + '.stiffness',
                                source, nonneg=True),
            'damping': number(entry.get('damping', 0.0), key + '.damping', source,
                              nonneg=True)}


def parameters(fields, length):
    """Return (k_y, c_y, l_0)."""
    return (fields['stiffness'], fields['damping'], length)


def initial_states(fields):
    """Return no internal states."""
    return ()


@nb.njit(**JIT)
def law(p, length, ldot, u, z, out):
    """Write T = k_y (l - l_0) + c_y l_dot and its derivatives."""
    out[0] = p[0] * (length - p[2]) + p[1] * ldot
    out[1] = p[0]
    out[2] = p[1]
    out[3] = 0.0


@nb.njit(**JIT)
def rate(p, length, ldot, u, z, out):
    """Return (no internal states)."""


@nb.njit(**JIT)
def energy(p, length, z):
    """Return k_y (l - l_0)^2 / 2."""
    s = length - p[2]
    return 0.5 * p[0] * s * s


@nb.njit(**JIT)
def dissipation(p, length, ldot, u, z):
    """Return c_y l_dot^2."""
    return p[1] * ldot * ldot
