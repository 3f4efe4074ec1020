# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
MR damper: force-velocity loops and the scaling of a parameter set to a model's bounds.

The equivalent damping of a damper under the elongation x(t) = X sin(2 pi f t) is the
viscous coefficient that dissipates the same energy per cycle::

    c_eq = (closed integral of T dx) / (pi omega X^2)

at steady state (here the last of several cycles, the current held).  A published set
(``config/mr_dampers.yaml``) is scaled in two steps: s_passive, on the field-free terms,
puts c_eq at zero current on the model's lower bound (c_eq is proportional to it there: it
scales every force of the field-free model alike); then s_field, on the field terms, is the
root (Brent) that puts c_eq at i_max on the upper bound.  The reference motion is part of
the scaling: an MR damper's force is close to a yield force, so its c_eq falls as X omega
grows.

Usage::

    python -m polode_ros.simulation.mr_scaling [--set spencer_1997] [--bounds 1000 50000]
        [--i-max 2.0] [--volts-per-ampere 1.125] [--amplitude 0.02] [--frequency 1.5]
"""

import argparse
import json
import math
import sys

import numpy as np
from polode_ros.errors import PolodeError
from polode_ros.mechanics.elements import mr_damper
from polode_ros.models import resolve_config
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def cycle(p, current, amplitude, frequency, cycles=4, samples=2000):
    """
    Return (x, x_dot, T) over the last of ``cycles`` cycles of x = X sin(w t), current held.

    ``p`` is the element's parameter row (:func:`mr_damper.parameters`); the states (z, e)
    are integrated with Radau and the element's own analytic Jacobian.
    """
    p = np.asarray(p, float)
    w = 2.0 * math.pi * frequency
    out = np.zeros(7)
    zout = np.zeros((3, 7))

    def states(z):
        return np.array([z[0], z[1], current])

    def rhs(t, z):
        mr_damper.rate(p, 0.0, amplitude * w * math.cos(w * t), current, states(z), zout)
        return zout[:2, 0].copy()

    def jac(t, z):
        mr_damper.rate(p, 0.0, amplitude * w * math.cos(w * t), current, states(z), zout)
        return zout[:2, 4:6].copy()

    period = 1.0 / frequency
    t_eval = np.linspace((cycles - 1) * period, cycles * period, samples + 1)
    sol = solve_ivp(rhs, (0.0, cycles * period), [0.0, 0.0], method='Radau', jac=jac,
                    t_eval=t_eval, rtol=1e-8, atol=[1e-10, 1e-10])
    if not sol.success:
        raise PolodeError(f'mr_scaling: the loop did not integrate: {sol.message}')
    x = amplitude * np.sin(w * sol.t)
    v = amplitude * w * np.cos(w * sol.t)
    force = np.empty_like(x)
    for k in range(x.size):
        mr_damper.law(p, 0.0, v[k], current, states(sol.y[:, k]), out)
        force[k] = out[0]
    return x, v, force


def equivalent_damping(p, current, amplitude, frequency):
    """Return c_eq (N s/m): the energy one cycle dissipates over pi omega X^2."""
    x, v, force = cycle(p, current, amplitude, frequency)
    w = 2.0 * math.pi * frequency
    t = np.linspace(0.0, 1.0 / frequency, x.size)
    work = np.trapezoid(force * v, t)
    return float(work / (math.pi * w * amplitude ** 2))


def fit_scale(values, bounds, i_max, volts_per_ampere, amplitude, frequency, tau=0.01):
    """Return [s_passive, s_field] that put c_eq(0) and c_eq(i_max) on ``bounds``."""
    lo, hi = float(bounds[0]), float(bounds[1])

    def c_eq(scale, current):
        p = mr_damper.row(mr_damper.scaled(values, scale, volts_per_ampere), tau)
        return equivalent_damping(p, current, amplitude, frequency)
    s_passive = lo / c_eq((1.0, 1.0), 0.0)
    if hi <= lo:
        return [s_passive, 1.0]

    def miss(log_s):
        return c_eq((s_passive, math.exp(log_s)), i_max) - hi
    a, b = -10.0, 10.0
    if miss(a) > 0.0 or miss(b) < 0.0:
        raise PolodeError(f'mr_scaling: no field scale reaches {hi:g} N s/m at {i_max:g} A')
    return [s_passive, math.exp(brentq(miss, a, b, xtol=1e-10, rtol=1e-12))]


def main(argv=None):
    """Print the scale factors of a set for the bounds, and c_eq over the current range."""
    parser = argparse.ArgumentParser(prog='mr_scaling', description=__doc__.split('\n')[1])
    parser.add_argument('--set', default='spencer_1997')
    parser.add_argument('--bounds', type=float, nargs=2, default=[1000.0, 50000.0])
    parser.add_argument('--i-max', type=float, default=2.0)
    parser.add_argument('--volts-per-ampere', type=float, default=1.125)
    parser.add_argument('--amplitude', type=float, default=0.02, help='m')
    parser.add_argument('--frequency', type=float, default=1.5, help='Hz')
    args = parser.parse_args(argv)
    try:
        values = mr_damper.load_set(args.set, resolve_config(mr_damper.TABLE), 'mr_scaling')
        scale = fit_scale(values, args.bounds, args.i_max, args.volts_per_ampere,
                          args.amplitude, args.frequency)
        p = mr_damper.row(mr_damper.scaled(values, scale, args.volts_per_ampere), 0.01)
        currents = np.linspace(0.0, args.i_max, 5)
        table = [[float(i), equivalent_damping(p, i, args.amplitude, args.frequency)]
                 for i in currents]
    except PolodeError as err:
        print(f'mr_scaling: error: {err}', file=sys.stderr)
        return 2
    print(json.dumps({'set': args.set, 'scale': scale, 'bounds': args.bounds,
                      'i_max': args.i_max, 'amplitude_m': args.amplitude,
                      'frequency_hz': args.frequency, 'c_eq': table}, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
