# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Magnetorheological damper: the modified Bouc-Wen model, driven by a coil current.

Spencer, Dyke, Sain and Carlson (1997), "Phenomenological model for magnetorheological
dampers", J. Eng. Mech. 123(3), 230-238, eqs. 12-16.  With the elongation l (its rate
l_dot = x_dot), the inner displacement y and e = x - y the deflection of the inner spring
k0, the Bouc-Wen variable z and the coil's applied current i_a::

    y_dot = (alpha z + c0 x_dot + k0 e) / (c0 + c1)              (eq. 13)
    e_dot = x_dot - y_dot
    z_dot = A e_dot - gamma |e_dot| z |z| - beta e_dot z^2          (eq. 14, n = 2)
    T     = c1 y_dot                                             (eq. 12, the accumulator
                                                                  k1 (x - x0) left to the
                                                                  strut spring)
    alpha, c0, c1 = (a + b i_a) of each                          (eq. 15)
    tau i_a_dot = i - i_a                                        (eq. 16, with the issue's
                                                                  lag tau for the coil)

The command u is the coil current i (A) in ``bounds`` [0, i_max]; ``nominal`` is the
current the element starts at and falls back to (0: the off-state, the softest).  The
parameters (``bouc_wen``: a named set of ``mr_dampers.yaml`` beside the model file, with its
source, in SI,
the field terms per volt of the source's driver) are scaled by ``scale`` [s_passive,
s_field]: the field-free terms c0a, c1a, k0, alpha_a by s_passive, the field terms c0b,
c1b, alpha_b by s_field times ``volts_per_ampere`` -- how ``polode_ros.simulation.mr_scaling``
fits the equivalent damping to a model's bounds.  States (z, e, i_a) start at (0, 0,
nominal).

Power and energy: the inner spring stores k0 e^2 / 2; the rest of the power T l_dot is
returned as dissipation, c1 y_dot^2 + c0 e_dot^2 + alpha z e_dot.  Its hysteretic last
term makes that briefly negative at a reversal: the element then gives back energy its
Bouc-Wen part held, and the power T l_dot it takes from the mechanism can be negative too.
Both are reported, not hidden.
"""

import os

import numba as nb

from polode_ros.errors import ConfigError
from polode_ros.mechanics.elements.schema import damping_command, need, number
from polode_ros.mechanics.jit import JIT

# Integrator step (s) a plant with these dampers defaults to: the Bouc-Wen state couples
# with a wheel off the ground into a mode of about 1,100 rad/s that the ROS2 step does not
# hold at 1 or 0.5 ms (bang-bang currents, 2 A / 0 A for 0.4 s / 0.3 s at the roll
# resonance, left the range in 12 and 5 of 60 phased 14 s runs) and held in all 60 at 0.25
STEP = 2.5e-4
SECTION = 'dampers'
KEYS = ('nominal', 'bounds', 'time_constant', 'bouc_wen', 'scale', 'volts_per_ampere')
CONTROLLED = True
STATES = ('z', 'e', 'i')
# the parameter set's keys, SI (field terms per volt of the source's current driver)
SET_KEYS = ('c0a', 'c0b', 'c1a', 'c1b', 'k0', 'alpha_a', 'alpha_b', 'gamma', 'beta', 'A')
TABLE = 'mr_dampers.yaml'       # the parameter sets, beside the model file
PASSIVE = ('c0a', 'c1a', 'k0', 'alpha_a')
FIELD = ('c0b', 'c1b', 'alpha_b')


def load_set(name, table, source):
    """Return the parameter set ``name`` of the table file ``table`` (SI values)."""
    from polode_ros import yaml_loader
    import yaml
    try:
        with open(table, encoding='utf-8') as stream:
            data = yaml_loader.load(stream)
    except FileNotFoundError:
        raise ConfigError(source, 'bouc_wen', f'no {TABLE} beside the model file ({table}): '
                          "the parameter sets are read from there (copy the package's "
                          'config/mr_dampers.yaml beside it, or name the model in base:)') \
            from None
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(source, 'bouc_wen', f'{table}: {str(exc).splitlines()[0]}') \
            from None
    sets = data.get('sets', {}) if isinstance(data, dict) else {}
    if name not in sets:
        raise ConfigError(source, 'bouc_wen', f'no parameter set {name!r} in {table} (it has '
                          f'{sorted(sets)})')
    entry = sets[name]
    return {k: number(need(entry, k, name, table), f'sets.{name}.{k}', table, nonneg=True)
            for k in SET_KEYS}


def parse(entry, key, source):
    """Validate bounds [0, i_max] (A), the coil lag tau (s), the set, its scale factors."""
    fields = damping_command(entry, key, source)
    fields['time_constant'] = number(need(entry, 'time_constant', key, source),
                                     key + '.time_constant', source, positive=True)
    name = need(entry, 'bouc_wen', key, source)
    if not isinstance(name, str):
        raise ConfigError(source, key + '.bouc_wen', f'expected a set name, got {name!r}')
    scale = entry.get('scale', [1.0, 1.0])
    if not isinstance(scale, (list, tuple)) or len(scale) != 2:
        raise ConfigError(source, key + '.scale', f'expected [s_passive, s_field], got '
                          f'{scale!r}')
    fields['scale'] = tuple(number(s, f'{key}.scale[{i}]', source, positive=True)
                            for i, s in enumerate(scale))
    fields['volts_per_ampere'] = number(entry.get('volts_per_ampere', 1.0),
                                        key + '.volts_per_ampere', source, positive=True)
    fields['set'] = load_set(name, os.path.join(os.path.dirname(os.path.abspath(source)),
                                                TABLE), source)
    fields['bouc_wen'] = name
    return fields


def scaled(values, scale, volts_per_ampere=1.0):
    """Return the set's values scaled by [s_passive, s_field], field terms per ampere."""
    out = dict(values)
    for k in PASSIVE:
        out[k] = values[k] * scale[0]
    for k in FIELD:
        out[k] = values[k] * scale[1] * volts_per_ampere
    return out


def row(values, time_constant):
    """Return the parameter row of scaled values and the coil lag."""
    return tuple(values[k] for k in SET_KEYS) + (time_constant,)


def parameters(fields, length):
    """Return (c0a, c0b, c1a, c1b, k0, alpha_a, alpha_b, gamma, beta, A, tau), SI."""
    return row(scaled(fields['set'], fields['scale'], fields['volts_per_ampere']),
               fields['time_constant'])


def initial_states(fields):
    """Start at rest (z = 0, e = 0) with the nominal current applied."""
    return (0.0, 0.0, fields['nominal'])


@nb.njit(**JIT)
def _abs(v):
    """|v| for real and complex-step arguments (the sign from the real part)."""
    if v.real < 0.0:
        return -v
    return v


@nb.njit(**JIT)
def _coefficients(p, i):
    """Return c0, c1, alpha at the applied current i (eq. 15)."""
    return p[0] + p[1] * i, p[2] + p[3] * i, p[5] + p[6] * i


@nb.njit(**JIT)
def law(p, length, ldot, u, z, out):
    """Write T = c1 y_dot (eqs. 12-13) and its derivatives by l, l_dot, u, z, e, i_a."""
    i = z[2]
    c0, c1, alpha = _coefficients(p, i)
    d = c0 + c1
    n = alpha * z[0] + c0 * ldot + p[4] * z[1]
    t = c1 * n / d
    out[0] = t
    out[1] = 0.0
    out[2] = c1 * c0 / d
    out[3] = 0.0
    out[4] = c1 * alpha / d
    out[5] = c1 * p[4] / d
    dn = p[6] * z[0] + p[1] * ldot
    out[6] = (p[3] * n + c1 * dn) / d - t * (p[1] + p[3]) / d


@nb.njit(**JIT)
def rate(p, length, ldot, u, z, out):
    """Write the rates of z (eq. 14), e and i_a (eq. 16) and their derivatives."""
    i = z[2]
    c0, c1, alpha = _coefficients(p, i)
    d = c0 + c1
    r = (c1 * ldot - alpha * z[0] - p[4] * z[1]) / d          # e_dot
    # e_dot by l, l_dot, u, z, e, i_a
    r_ldot = c1 / d
    r_z = -alpha / d
    r_e = -p[4] / d
    r_i = (p[3] * ldot - p[6] * z[0]) / d - r * (p[1] + p[3]) / d
    zz = z[0] * _abs(z[0])
    sgn = 1.0 if r.real >= 0.0 else -1.0
    g_r = p[9] - p[7] * sgn * zz - p[8] * z[0] * z[0]
    g_z = -2.0 * p[7] * _abs(r) * _abs(z[0]) - 2.0 * p[8] * r * z[0]
    out[0, 0] = p[9] * r - p[7] * _abs(r) * zz - p[8] * r * z[0] * z[0]
    out[0, 1] = 0.0
    out[0, 2] = g_r * r_ldot
    out[0, 3] = 0.0
    out[0, 4] = g_r * r_z + g_z
    out[0, 5] = g_r * r_e
    out[0, 6] = g_r * r_i
    out[1, 0] = r
    out[1, 1] = 0.0
    out[1, 2] = r_ldot
    out[1, 3] = 0.0
    out[1, 4] = r_z
    out[1, 5] = r_e
    out[1, 6] = r_i
    out[2, 0] = (u - i) / p[10]
    out[2, 1] = 0.0
    out[2, 2] = 0.0
    out[2, 3] = 1.0 / p[10]
    out[2, 4] = 0.0
    out[2, 5] = 0.0
    out[2, 6] = -1.0 / p[10]


@nb.njit(**JIT)
def energy(p, length, z):
    """Return k0 e^2 / 2, the inner spring's energy."""
    return 0.5 * p[4] * z[1] * z[1] + 0.0 * length


@nb.njit(**JIT)
def dissipation(p, length, ldot, u, z):
    """Return T l_dot - k0 e e_dot = c1 y_dot^2 + c0 e_dot^2 + alpha z e_dot."""
    c0, c1, alpha = _coefficients(p, z[2])
    d = c0 + c1
    y_dot = (alpha * z[0] + c0 * ldot + p[4] * z[1]) / d
    e_dot = ldot - y_dot
    return c1 * y_dot * y_dot + c0 * e_dot * e_dot + alpha * z[0] * e_dot
