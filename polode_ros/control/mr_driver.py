# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
MR damper driver: the coil currents that realize commanded damping coefficients.

What sits between a controller and MR dampers (the ``mr_damper`` element,
:mod:`polode_ros.mechanics.elements.mr_damper`).  Per damper and control period, with the
commanded coefficient c (N s/m) and the measured elongation rate l_dot:

1. the wanted force is F = c l_dot;
2. the inverse model: the applied current i* in [0, i_max] whose force T(l_dot, z, e, i*)
   is F, a root (Brent) of the element's own law at the observed internal states; where F
   is beyond the damper's reach at this instant, the end of the range nearest to it;
3. the coil lag: a current held for the period dt brings the applied one from i_a to
   i* + (i_a - i*) exp(-dt / tau); with ``compensate_lag`` the command is the current that
   lands on i* at the period's end, (i* - i_a exp(-dt/tau)) / (1 - exp(-dt/tau)), clipped
   to [0, i_max]; without it, i* itself;
4. the observer advances (z, e, i_a) over the period with the element's own rates (the
   lag exactly, z and e by implicit Euler sub-steps: the Bouc-Wen variable is stiff), so
   the next inverse starts from the damper's state.

The expected damping, T at the current the coil reaches / l_dot (the law's slope by l_dot
at no motion), is what the driver reports back.  A command that is not a finite,
non-negative vector of the dampers' length gets the fail-safe: zero current (the off-state,
the softest; ``fail_safe='zero'``) or a fixed current (``'fixed'``), counted.  No rclpy
here: the node is a thin adapter.
"""

from dataclasses import dataclass
import math

import numba as nb
import numpy as np
from polode_ros.errors import PolodeError
from polode_ros.mechanics.elements import mr_damper
from polode_ros.mechanics.jit import follow_laws, JIT
from scipy.optimize import brentq

FAIL_SAFE = ('zero', 'fixed')
SUB_STEP = 2.5e-4          # s, the observer's implicit Euler step (the Bouc-Wen z is stiff)
RATE_DEADBAND = 1e-9       # m/s: a slower elongation rate is taken as none (below any
#                            sensor's resolution; the inverse of a force of 1e-12 N is noise)


@dataclass
class DriverOutput:
    """
    One period's result: coil currents (A), expected damping (N s/m), what happened.

    ``target``: the applied current the inverse model wants (A); ``saturated``: per damper,
    the wanted force was beyond its reach or the coil's kick was clipped.
    """

    current: np.ndarray
    target: np.ndarray
    expected_damping: np.ndarray
    fail_safe: bool
    saturated: np.ndarray


@follow_laws
@nb.njit(**JIT)
def _force(p, ldot, z, i):
    """Return the element's force at the applied current i, and its slope by l_dot."""
    out = np.zeros(7)
    s = np.array([z[0], z[1], i])
    mr_damper.law(p, 0.0, ldot, 0.0, s, out)
    return out[0], out[2]


@follow_laws
@nb.njit(**JIT)
def _observe(p, ldot, u, z, dt, h):
    """
    Advance (z, e, i_a) over ``dt`` under l_dot and the held coil command u.

    The coil's lag exactly (i_a relaxes to u with exp(-t / tau)); z and e by implicit Euler
    sub-steps at the sub-step's applied current (the Bouc-Wen z is stiff).
    """
    out = np.zeros((3, 7))
    n = max(1, int(math.ceil(dt / h - 1e-9)))
    h = dt / n
    x = z.copy()
    decay = math.exp(-h / p[10])
    for _ in range(n):
        x_new = x.copy()
        x_new[2] = u + (x[2] - u) * decay
        for _it in range(10):                     # Newton on (z, e): x - x_old - h f(x)
            mr_damper.rate(p, 0.0, ldot, u, x_new, out)
            r0 = x_new[0] - x[0] - h * out[0, 0]
            r1 = x_new[1] - x[1] - h * out[1, 0]
            a, b = 1.0 - h * out[0, 4], -h * out[0, 5]
            c, d = -h * out[1, 4], 1.0 - h * out[1, 5]
            det = a * d - b * c
            d0 = (d * r0 - b * r1) / det
            d1 = (a * r1 - c * r0) / det
            x_new[0] -= d0
            x_new[1] -= d1
            if abs(d0) < 1e-15 + 1e-12 * abs(x_new[0]) and abs(d1) < 1e-15 + 1e-12 * abs(
                    x_new[1]):
                break
        x = x_new
    return x


STILL = 1e-6               # m/s: below this rate the coefficient is the law's slope


def _coefficient(p, ldot, z, i, force=None):
    """
    Return the damper's equivalent damping T / l_dot at (z, e) and applied current i, N s/m.

    At (almost) no motion, |l_dot| <= ``STILL``, the law's slope by l_dot there; ``force``:
    T where the caller has it already.
    """
    if force is None or abs(ldot) <= STILL:
        force, slope = _force(p, ldot, z, i)
        if abs(ldot) <= STILL:
            return slope
    return force / ldot


def equivalent_damping(mech, x, rates, forces=None):
    """
    Return each MR damper's equivalent damping at state ``x`` (:func:`_coefficient`).

    What plant_sim with MR dampers publishes as the applied damping; ``forces``: the
    dampers' forces at ``x`` where the caller has them (the element report).
    """
    out = np.zeros(len(mech.dampers))
    x = np.asarray(x, float)
    for j, d in enumerate(mech.dampers):
        start = 2 * mech.ni + mech.state_labels.index(f'{d}.z')
        p = np.array(mech.model.eparam[mech.elements.index(d)], float)
        out[j] = _coefficient(p, float(rates[j]), x[start:start + 2], float(x[start + 2]),
                              None if forces is None else float(forces[j]))
    return out


class MRDriver:
    """
    Coil currents for damping commands on a model's MR dampers (see the module docstring).

    Parameters
    ----------
    mech : Mechanism
        A model whose dampers are ``mr_damper`` elements.
    fail_safe : str
        ``zero`` (default) or ``fixed``.
    fail_safe_current : float
        A, the current of ``fixed``.
    compensate_lag : bool
        Command the current that lands on the target at the period's end.

    """

    def __init__(self, mech, fail_safe='zero', fail_safe_current=0.0, compensate_lag=True):
        if any(k != 'mr_damper' for k in mech.damper_kinds):
            raise PolodeError(f'{mech.name}: the MR driver needs mr_damper dampers, it has '
                              f'{sorted(set(mech.damper_kinds))}')
        if fail_safe not in FAIL_SAFE:
            raise PolodeError(f'fail_safe: expected one of {FAIL_SAFE}, got {fail_safe!r}')
        self.mech = mech
        self.index = [mech.elements.index(d) for d in mech.dampers]
        self.p = [np.array(mech.model.eparam[e], float) for e in self.index]
        self.i_max = np.asarray(mech.u_max, float)
        self.tau = np.array([p[10] for p in self.p])
        if not 0.0 <= fail_safe_current <= float(np.min(self.i_max)):
            raise PolodeError(f'fail_safe_current {fail_safe_current} A is outside [0, '
                              f'{float(np.min(self.i_max))}]')
        self.fail_safe = fail_safe
        self.fail_safe_current = float(fail_safe_current)
        self.compensate_lag = bool(compensate_lag)
        self.counts = {'commands': 0, 'fail_safe': 0, 'saturated': 0}
        self.reset()

    def reset(self):
        """Start the observer at the dampers' initial states (at rest, nominal current)."""
        z0 = self.mech.z0
        self.states = []
        for e in self.index:
            k = self.mech.elements[e]
            start = self.mech.state_labels.index(f'{k}.z')
            self.states.append(np.array(z0[start:start + 3], float))

    def applied_current(self):
        """Return the coil's applied current per damper as the observer has it, A."""
        return np.array([s[2] for s in self.states])

    def target_current(self, j, force, ldot):
        """
        Return the applied current whose force is ``force`` at the observed state, A.

        The end of [0, i_max] nearest to it where ``force`` is beyond the damper's reach.
        """
        p, z = self.p[j], self.states[j]
        top = float(self.i_max[j])
        f_lo, f_hi = _force(p, ldot, z, 0.0)[0], _force(p, ldot, z, top)[0]

        def miss(i):
            return _force(p, ldot, z, i)[0] - force
        if force == f_lo:
            return 0.0
        if np.sign(force - f_lo) == np.sign(force - f_hi):
            # beyond the reach: the end on the wanted force's side.  By sides, not by the
            # two misses' sizes: for a command of 1e21 N s/m both misses round to the same
            # number, and the softer end was taken (their product overflowed beyond 1e154)
            return top if np.sign(force - f_hi) == np.sign(f_hi - f_lo) else 0.0
        return float(brentq(miss, 0.0, top, xtol=1e-12, rtol=1e-12))

    def step(self, damping, ldot, dt):
        """
        Return the :class:`DriverOutput` for one period of ``dt`` s and advance the observer.

        ``damping``: the commanded coefficients (N s/m, damper order); ``ldot``: the measured
        elongation rates (m/s; below ``RATE_DEADBAND`` taken as 0).
        """
        n = len(self.index)
        ldot = np.asarray(ldot, float)
        ldot = np.where(np.abs(ldot) < RATE_DEADBAND, 0.0, ldot)
        self.counts['commands'] += 1
        c = np.asarray(damping, float) if np.ndim(damping) == 1 else np.zeros(0)
        bad = (c.size != n or not np.all(np.isfinite(c)) or np.any(c < 0.0)
               or ldot.size != n or not np.all(np.isfinite(ldot)))
        target = np.zeros(n)
        current = np.zeros(n)
        saturated = np.zeros(n, bool)
        decay = np.exp(-dt / self.tau)
        if bad:
            self.counts['fail_safe'] += 1
            current[:] = self.fail_safe_current if self.fail_safe == 'fixed' else 0.0
            target[:] = current
            ldot = np.where(np.isfinite(ldot), ldot, 0.0) if ldot.size == n else np.zeros(n)
        else:
            for j in range(n):
                force = c[j] * ldot[j]
                target[j] = self.target_current(j, force, ldot[j])
                i_a = self.states[j][2]
                if self.compensate_lag:
                    want = (target[j] - i_a * decay[j]) / (1.0 - decay[j])
                else:
                    want = target[j]
                current[j] = min(max(want, 0.0), float(self.i_max[j]))
                # the force beyond the damper's reach, or the coil's kick clipped
                reached = _force(self.p[j], ldot[j], self.states[j], target[j])[0]
                saturated[j] = (abs(reached - force) > 1e-6 * (abs(force) + 1.0)
                                or current[j] != want)
        self.counts['saturated'] += int(np.any(saturated))
        expected = np.zeros(n)
        for j in range(n):
            i_end = current[j] + (self.states[j][2] - current[j]) * decay[j]
            expected[j] = _coefficient(self.p[j], ldot[j], self.states[j], i_end)
            self.states[j] = _observe(self.p[j], ldot[j], current[j], self.states[j], dt,
                                      SUB_STEP)
        return DriverOutput(current, target, expected, bad, saturated)
