# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Run a mechanism in time: fixed-step ROS2, damping chosen by a policy at control instants."""

from dataclasses import dataclass
import math

import numpy as np

from polode_ros.errors import ConstraintError
from polode_ros.mechanics import kernel
from polode_ros.mechanics.dynamics import Dynamics
from polode_ros.simulation.integrator import GAMMA, Ros2Integrator


class ConstantDamping:
    """A damping policy that always returns the same coefficients (a passive suspension)."""

    constant = True

    def __init__(self, u):
        self.u = np.array(u, float)

    def __call__(self, t, x):
        """Damping coefficients for state ``x`` at time ``t``."""
        return self.u


@dataclass
class Trajectory:
    """
    Samples of one run: every array has one row per sample time.

    ``u`` and ``force`` in row k are those applied from ``t[k]`` on; ``qd_guess`` seeds the
    dependent-coordinate solve when the full coordinates are rebuilt.
    """

    mech: object
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    force: np.ndarray
    qd_guess: np.ndarray
    failure: str = None


def simulate(mech, duration, step, force, policy, control_period=None, record_every=1,
             x0=None, progress=False, stop_on_failure=False):
    """
    Integrate ``mech`` for ``duration`` seconds.

    Parameters
    ----------
    mech : Mechanism
        The compiled mechanism.
    duration, step : float
        s; ``duration`` is rounded to a whole number of steps.
    force : callable
        ``force(t)`` -> external force magnitudes; ``force.sample(times)`` (forces and
        rates at many times) is used when it exists, else ``force.rate`` or a difference.
    policy : callable
        ``policy(t, x)`` -> damping coefficients, called at each control instant and held
        (zero-order hold) until the next.  A policy with ``constant = True`` is called once.
    control_period : float, optional
        Defaults to ``step``; must be a whole multiple of it.
    record_every : int
        Keep every k-th step.
    x0 : array_like, optional
        Initial state; the given geometry at rest by default.
    progress : bool
        Show a progress bar (after one second, on a terminal).
    stop_on_failure : bool
        Return the trajectory up to the failure (with ``failure`` set) instead of raising.

    Returns
    -------
    Trajectory

    Raises
    ------
    ConstraintError
        If the links cannot be closed (the mechanism left its range), naming the time.

    """
    n_steps = int(round(duration / step))
    sub = steps_per_period(step if control_period is None else control_period, step)
    dyn = Dynamics(mech)
    integ = Ros2Integrator(dyn, step, force, getattr(force, 'rate', None))
    x = dyn.initial_state() if x0 is None else np.array(x0, float)
    times = np.arange(n_steps + 1) * step
    if hasattr(force, 'sample'):
        forces, rates = force.sample(times)
    else:
        forces = np.array([force(t) for t in times], float).reshape(times.size, -1)
        rates = np.array([integ.force_rate(t) for t in times], float).reshape(times.size, -1)
    xs = np.empty((n_steps + 1, mech.nx))
    qds = np.empty((n_steps + 1, mech.dep.size))
    us = np.empty((n_steps + 1, len(mech.dampers)))
    xs[0], qds[0] = x, dyn.qd_last
    chunk = sub
    if getattr(policy, 'constant', False):
        chunk = max(sub, 1000)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=n_steps, delay=1.0, unit='step', leave=False, disable=None)
    k = 0
    u = np.array(policy(0.0, x), float)
    while k < n_steps:
        if k % sub == 0 and not getattr(policy, 'constant', False):
            u = np.array(policy(times[k], xs[k]), float)
        m = min(chunk, n_steps - k)
        part, qpart, failed = kernel.ros2_run(
            xs[k], u, forces[k:k + m + 1], rates[k:k + m], step, GAMMA, qds[k], dyn.tol,
            integ.stiff, *dyn.arrays)
        if failed >= 0:
            message = (f'the rigid links cannot be closed at t = {times[k + failed + 1]:.6g} s:'
                       ' the mechanism left its range (or the state became non-finite)')
            if not stop_on_failure:
                raise ConstraintError(message)
            # keep the states whose own evaluation closed the links: up to the step before
            xs[k + 1:k + failed + 1], qds[k + 1:k + failed + 1] = part[1:], qpart[1:]
            us[k:k + failed + 1] = u
            end = max(k + failed - 1, 0)
            sel = slice(0, end + 1, record_every)
            return Trajectory(mech, times[sel], xs[sel], us[sel], forces[sel], qds[sel],
                              message)
        xs[k + 1:k + m + 1], qds[k + 1:k + m + 1], us[k:k + m] = part[1:], qpart[1:], u
        k += m
        if bar is not None:
            bar.update(m)
    us[n_steps] = u
    if bar is not None:
        bar.close()
    sel = slice(0, n_steps + 1, record_every)
    return Trajectory(mech, times[sel], xs[sel], us[sel], forces[sel], qds[sel])


def steps_per_period(period, step):
    """Whole number of steps in ``period``; raises ValueError if it is not whole."""
    ratio = period / step
    n = int(round(ratio))
    if n < 1 or not math.isclose(ratio, n, rel_tol=0, abs_tol=1e-9):
        raise ValueError(f'the control period {period} s is not a whole multiple of the '
                         f'step {step} s')
    return n
