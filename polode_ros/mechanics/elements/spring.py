# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Linear spring with preload: T = k l - (k l_0 + P), compression preload P > 0 (N).

``preload`` is a number, ``auto`` (the preload that holds the file's geometry in static
equilibrium) or ``{from: other.yaml}`` (that of the same-named spring of another model);
:func:`polode_ros.mechanics.mechanism.resolve_preloads` fixes the last two.  k = 0 with a
preload -F is a constant pull F.  Energy k (l - l_0)^2 / 2 - P (l - l_0).
"""

import numba as nb

from polode_ros.mechanics.elements.schema import number
from polode_ros.mechanics.jit import JIT

SECTION = 'springs'
KEYS = ('stiffness', 'preload')
CONTROLLED = False
STATES = ()
PRELOADED = True        # ``preload`` may be auto or {from}: resolved by the mechanism


def parse(entry, key, source):
    """Validate a spring entry: stiffness >= 0 (N/m), preload number | auto | {from}."""
    from polode_ros.errors import ConfigError
    if 'stiffness' not in entry:
        raise ConfigError(source, key + '.stiffness', 'missing')
    pre = entry.get('preload', 0.0)
    if not (pre == 'auto' or (isinstance(pre, dict) and set(pre) == {'from'})):
        pre = number(pre, key + '.preload', source)
    return {'stiffness': number(entry['stiffness'], key + '.stiffness', source, nonneg=True),
            'preload': pre}


def parameters(fields, length, preload=0.0):
    """Return (k, l_0, k l_0 + P): the preload defaults to 0 until it is resolved."""
    k = fields['stiffness']
    return (k, length, k * length + preload)


def initial_states(fields):
    """Return no internal states."""
    return ()


@nb.njit(**JIT)
def law(p, length, ldot, u, z, out):
    """Write T = k l - (k l_0 + P) and its derivatives."""
    out[0] = p[0] * length - p[2]
    out[1] = p[0]
    out[2] = 0.0
    out[3] = 0.0


@nb.njit(**JIT)
def rate(p, length, ldot, u, z, out):
    """Return (no internal states)."""


@nb.njit(**JIT)
def energy(p, length, z):
    """Return k s^2 / 2 - P s, the stretch s = l - l_0."""
    s = length - p[1]
    return 0.5 * p[0] * s * s - (p[2] - p[0] * p[1]) * s


@nb.njit(**JIT)
def dissipation(p, length, ldot, u, z):
    """Return 0: a spring stores, it does not dissipate."""
    return 0.0 * length
