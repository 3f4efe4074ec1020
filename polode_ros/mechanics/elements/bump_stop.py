# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Bump stop: a one-sided progressive spring that engages beyond a travel.

With the engagement d = (l_0 - travel) - l for a ``compression`` stop (the default) or
d = l - (l_0 + travel) for an ``extension`` (rebound) stop, the stop pushes back with
F = k d + k_3 d^3 while d > 0 and is free otherwise; l_0 is the length in the file's
geometry.  Elastic: energy k d^2 / 2 + k_3 d^4 / 4, nothing dissipated.
"""

import numba as nb

from polode_ros.errors import ConfigError
from polode_ros.mechanics.elements.schema import need, number
from polode_ros.mechanics.jit import JIT

SECTION = 'bump_stops'
KEYS = ('travel', 'stiffness', 'progression', 'side')
CONTROLLED = False
STATES = ()


def parse(entry, key, source):
    """Validate travel (m, >= 0), stiffness k (N/m), progression k_3 (N/m^3) and side."""
    side = entry.get('side', 'compression')
    if side not in ('compression', 'extension'):
        raise ConfigError(source, key + '.side', f'expected compression or extension, got '
                          f'{side!r}')
    return {'travel': number(need(entry, 'travel', key, source), key + '.travel', source,
                             nonneg=True),
            'stiffness': number(need(entry, 'stiffness', key, source), key + '.stiffness',
                                source, nonneg=True),
            'progression': number(entry.get('progression', 0.0), key + '.progression',
                                  source, nonneg=True),
            'side': side}


def parameters(fields, length):
    """Return (engagement length, k, k_3, +1 compression | -1 extension)."""
    if fields['side'] == 'compression':
        return (length - fields['travel'], fields['stiffness'], fields['progression'], 1.0)
    return (length + fields['travel'], fields['stiffness'], fields['progression'], -1.0)


def initial_states(fields):
    """Return no internal states."""
    return ()


@nb.njit(**JIT)
def law(p, length, ldot, u, z, out):
    """Write T = -s (k d + k_3 d^3) while engaged (d > 0), else 0; s = +1 compression."""
    d = p[3] * (p[0] - length)
    out[1] = 0.0
    out[2] = 0.0
    out[3] = 0.0
    if d.real > 0.0:
        out[0] = -p[3] * (p[1] * d + p[2] * d * d * d)
        out[1] = p[1] + 3.0 * p[2] * d * d
    else:
        out[0] = 0.0 * length


@nb.njit(**JIT)
def rate(p, length, ldot, u, z, out):
    """Return (no internal states)."""


@nb.njit(**JIT)
def energy(p, length, z):
    """Return k d^2 / 2 + k_3 d^4 / 4 while engaged."""
    d = p[3] * (p[0] - length)
    if d.real > 0.0:
        return 0.5 * p[1] * d * d + 0.25 * p[2] * d * d * d * d
    return 0.0 * length


@nb.njit(**JIT)
def dissipation(p, length, ldot, u, z):
    """Return 0: elastic."""
    return 0.0 * length
