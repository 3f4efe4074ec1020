# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Tunable damper behind a first-order actuator lag: T = c l_dot, tau c_dot = u - c.

The applied coefficient c (N s/m) is an internal state: it follows the command u with the
time constant ``time_constant`` tau (s) instead of at once.  It starts at ``nominal``.
Entries in ``dampers`` take this law with ``type: lagged_damper``.  Dissipated power
c l_dot^2 (c stays within the bounds: it is a running average of commands within them).
"""

import numba as nb

from polode_ros.mechanics.elements.schema import damping_command, need, number
from polode_ros.mechanics.jit import JIT

SECTION = 'dampers'
KEYS = ('nominal', 'bounds', 'time_constant')
CONTROLLED = True
STATES = ('c',)


def parse(entry, key, source):
    """Validate nominal, bounds (N s/m) and the lag's time constant (s, > 0)."""
    fields = damping_command(entry, key, source)
    fields['time_constant'] = number(need(entry, 'time_constant', key, source),
                                     key + '.time_constant', source, positive=True)
    return fields


def parameters(fields, length):
    """Return (tau,)."""
    return (fields['time_constant'],)


def initial_states(fields):
    """Start at the nominal coefficient."""
    return (fields['nominal'],)


@nb.njit(**JIT)
def law(p, length, ldot, u, z, out):
    """Write T = c l_dot and its derivatives."""
    out[0] = z[0] * ldot
    out[1] = 0.0
    out[2] = z[0]
    out[3] = 0.0
    out[4] = ldot


@nb.njit(**JIT)
def rate(p, length, ldot, u, z, out):
    """Write c_dot = (u - c) / tau and its derivatives."""
    out[0, 0] = (u - z[0]) / p[0]
    out[0, 1] = 0.0
    out[0, 2] = 0.0
    out[0, 3] = 1.0 / p[0]
    out[0, 4] = -1.0 / p[0]


@nb.njit(**JIT)
def energy(p, length, z):
    """Return 0: a damper stores nothing."""
    return 0.0 * length


@nb.njit(**JIT)
def dissipation(p, length, ldot, u, z):
    """Return c l_dot^2."""
    return z[0] * ldot * ldot
