# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Tire, vertical: a unilateral spring and damper from the contact patch to the road.

The element acts along the vertical (``AXIS``): its length l is the height of its first
point (the wheel's contact point W) above its second (a ground point), less the road height
under the wheel when the entry names a ``road`` track.  With the deflection
delta = l_free - l, the road pushes the wheel up with::

    F_z = k delta - c l_dot    while that is positive; 0 otherwise (the wheel lifts off)

so T = -F_z.  l_free = l_0 + F_z0 / k puts the static load F_z0 (N, ``load``: a number or
``auto``, the load that holds the file's geometry in static equilibrium) at the file's
geometry.  Energy k delta^2 / 2 while delta > 0; dissipated power c l_dot^2 in contact and
k delta l_dot while the damper's pull holds the force at zero (the spring's energy is then
lost, not returned).
"""

import numba as nb

from polode_ros.errors import ConfigError
from polode_ros.mechanics.elements.schema import need, number
from polode_ros.mechanics.jit import JIT

SECTION = 'tires'
KEYS = ('stiffness', 'damping', 'load', 'road')
CONTROLLED = False
STATES = ()
AXIS = (0.0, 1.0)
PRELOADED = True        # ``load`` is resolved like a spring's preload


def parse(entry, key, source):
    """Validate stiffness k > 0 (N/m), damping c >= 0 (N s/m), load (N | auto), road."""
    load = entry.get('load', 'auto')
    if load != 'auto':
        load = number(load, key + '.load', source, nonneg=True)
    road = entry.get('road')
    if road is not None and not (isinstance(road, str) and road):
        raise ConfigError(source, key + '.road', 'expected the name of a road track')
    return {'stiffness': number(need(entry, 'stiffness', key, source), key + '.stiffness',
                                source, positive=True),
            'damping': number(entry.get('damping', 0.0), key + '.damping', source,
                              nonneg=True),
            'preload': load, 'road': road}


def parameters(fields, length, preload=0.0):
    """Return (k, c, l_free): the static load defaults to 0 until it is resolved."""
    k = fields['stiffness']
    return (k, fields['damping'], length + preload / k)


def initial_states(fields):
    """Return no internal states."""
    return ()


@nb.njit(**JIT)
def law(p, length, ldot, u, z, out):
    """Write T = -(k delta - c l_dot) in contact, 0 lifted off; delta = l_free - l."""
    f = p[0] * (p[2] - length) - p[1] * ldot
    out[3] = 0.0
    if f.real > 0.0:
        out[0] = -f
        out[1] = p[0]
        out[2] = p[1]
    else:
        out[0] = 0.0 * f
        out[1] = 0.0
        out[2] = 0.0


@nb.njit(**JIT)
def rate(p, length, ldot, u, z, out):
    """Return (no internal states)."""


@nb.njit(**JIT)
def energy(p, length, z):
    """Return k delta^2 / 2 while compressed (delta > 0), else 0."""
    d = p[2] - length
    if d.real > 0.0:
        return 0.5 * p[0] * d * d
    return 0.0 * d


@nb.njit(**JIT)
def dissipation(p, length, ldot, u, z):
    """Return c l_dot^2 in contact, k delta l_dot while the force is held at 0, else 0."""
    d = p[2] - length
    if d.real <= 0.0:
        return 0.0 * d
    if (p[0] * d - p[1] * ldot).real > 0.0:
        return p[1] * ldot * ldot
    return p[0] * d * ldot
