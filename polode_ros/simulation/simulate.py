# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Run a mechanism in time: fixed-step ROS2, damping chosen by a policy at control instants."""

from dataclasses import dataclass
import math

import numpy as np

from polode_ros.mechanics.dynamics import Dynamics
from polode_ros.simulation.integrator import Ros2Integrator


class ConstantDamping:
    """A damping policy that always returns the same coefficients (a passive suspension)."""

    def __init__(self, u):
        self.u = np.array(u, float)

    def __call__(self, t, x):
        """Damping coefficients for state ``x`` at time ``t``."""
        return self.u


@dataclass
class Trajectory:
    """Samples of one run: every array has one row per sample time.

    ``u`` and ``force`` in row k are those applied from ``t[k]`` on; ``qd_guess`` seeds the
    dependent-coordinate solve when the full coordinates are rebuilt.
    """

    mech: object
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    force: np.ndarray
    qd_guess: np.ndarray


def simulate(mech, duration, step, force, policy, control_period=None, record_every=1,
             x0=None, progress=False):
    """Integrate ``mech`` for ``duration`` seconds.

    Parameters
    ----------
    mech : Mechanism
    duration, step : float
        s; ``duration`` is rounded to a whole number of steps.
    force : callable
        ``force(t)`` -> external force magnitudes; an optional ``force.rate(t)`` is used.
    policy : callable
        ``policy(t, x)`` -> damping coefficients, called at each control instant and held
        (zero-order hold) until the next.
    control_period : float, optional
        Defaults to ``step``; must be a whole multiple of it.
    record_every : int
        Keep every k-th step.
    x0 : array_like, optional
        Initial state; the given geometry at rest by default.
    progress : bool
        Show a progress bar (after one second, on a terminal).

    Returns
    -------
    Trajectory
    """
    n_steps = int(round(duration / step))
    sub = steps_per_period(step if control_period is None else control_period, step)
    dyn = Dynamics(mech)
    integ = Ros2Integrator(dyn, step, force, getattr(force, 'rate', None))
    x = dyn.initial_state() if x0 is None else np.array(x0, float)
    n_rec = n_steps // record_every + 1
    t_rec = np.empty(n_rec)
    x_rec = np.empty((n_rec, mech.nx))
    u_rec = np.empty((n_rec, len(mech.dampers)))
    f_rec = np.empty((n_rec, len(mech.forces)))
    qd_rec = np.empty((n_rec, mech.dep.size))
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=n_steps, delay=1.0, unit='step', leave=False, disable=None)
    u = None
    r = 0
    for k in range(n_steps + 1):
        t = k * step
        if k % sub == 0:
            u = np.array(policy(t, x), float)
        if k % record_every == 0:
            t_rec[r], x_rec[r], u_rec[r], f_rec[r] = t, x, u, force(t)
            qd_rec[r] = dyn.qd_last
            r += 1
        if k == n_steps:
            break
        x = integ.step(x, t, u)
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f'the state became non-finite at t = {t + step:.6g} s')
        if bar is not None and k % 100 == 0:
            bar.update(min(100, n_steps - k))
    if bar is not None:
        bar.close()
    return Trajectory(mech, t_rec[:r], x_rec[:r], u_rec[:r], f_rec[:r], qd_rec[:r])


def steps_per_period(period, step):
    """Whole number of steps in ``period``; raises ValueError if it is not whole."""
    ratio = period / step
    n = int(round(ratio))
    if n < 1 or not math.isclose(ratio, n, rel_tol=0, abs_tol=1e-9):
        raise ValueError(f'the control period {period} s is not a whole multiple of the '
                         f'step {step} s')
    return n
