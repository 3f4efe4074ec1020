# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Run a mechanism in time: fixed-step ROS2, damping chosen by a policy at control instants."""

from dataclasses import dataclass
import math

import numpy as np

from polode_ros.errors import ConfigError, ConstraintError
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


class Plant:
    """
    A mechanism advanced one control period at a time (what the plant node runs).

    :func:`simulate` is this class in a loop, so a lockstep ROS run and an offline run
    compute the same numbers.  Times are ``index * step`` and the forces are tabulated for
    the whole run up front, exactly as the offline run does.

    Parameters
    ----------
    mech : Mechanism
        The compiled mechanism.
    duration, step : float
        s.
    force : callable
        The external force law (``sample`` used when present).
    control_period : float, optional
        A whole multiple of ``step``; ``step`` by default.
    x0 : array_like, optional
        Initial state (the given geometry at rest by default).
    t0_ns : int
        Start time in nanoseconds (a run continued in blocks).
    qd0 : array_like, optional
        Dependent coordinates at ``x0`` (skips the first Newton solve).

    """

    def __init__(self, mech, duration, step, force, control_period=None, x0=None, t0_ns=0,
                 qd0=None):
        self.mech = mech
        self.step = float(step)
        self.step_ns = int(round(self.step * 1e9))
        self.n_steps = int(round(duration / step))
        self.sub = steps_per_period(step if control_period is None else control_period, step)
        self.dyn = Dynamics(mech)
        self.integ = Ros2Integrator(self.dyn, step, force, getattr(force, 'rate', None))
        # times from integer nanoseconds, as ROS stamps carry them: t = ns / 1e9 exactly
        self.t0_ns = int(t0_ns)
        self.times = (self.t0_ns + np.arange(self.n_steps + 1, dtype=np.int64)
                      * self.step_ns) / 1e9
        self.forces, self.rates = self._tabulate(self.times)
        if self.forces.shape[1] != mech.n_inputs:
            # the kernels read as many inputs as the model has: a shorter row ran on what
            # lay beyond it in memory (the MR car on tires left its range at any current)
            raise ConfigError('force', 'inputs', f'the force law gives {self.forces.shape[1]} '
                              f'inputs a step, {mech.name} takes {mech.n_inputs}')
        self.xs = np.empty((self.n_steps + 1, mech.nx))
        self.qds = np.empty((self.n_steps + 1, mech.dep.size))
        self.us = np.empty((self.n_steps + 1, len(mech.dampers)))
        self.xs[0] = self.dyn.initial_state() if x0 is None else np.array(x0, float)
        if qd0 is not None:
            self.dyn.qd_last = np.array(qd0, float)
        elif x0 is not None:    # close the links at the given start (Newton from the geometry)
            self.dyn.evaluate(self.xs[0], self.forces[0])
        self.qds[0] = self.dyn.qd_last
        self.k = 0
        self.failure = None
        self.end = None

    @property
    def t(self):
        """Return the current time, s."""
        return float(self.times[self.k])

    @property
    def t_ns(self):
        """Return the current time in integer nanoseconds (the ROS stamp)."""
        return self.t0_ns + self.k * self.step_ns

    @property
    def x(self):
        """Return the current state (q_i, qdot_i, z)."""
        return self.xs[self.k]

    @property
    def force(self):
        """Return the external force magnitudes applied now."""
        return self.forces[self.k]

    @property
    def done(self):
        """Tell whether the duration is reached or the mechanism left its range."""
        return self.k >= self.n_steps or self.failure is not None

    def _tabulate(self, times):
        """Return the force law's magnitudes and rates at ``times`` (one row per time)."""
        force = self.integ.force
        if hasattr(force, 'sample'):
            return force.sample(times)
        return (np.array([force(t) for t in times], float).reshape(times.size, -1),
                np.array([self.integ.force_rate(t) for t in times], float).reshape(
                    times.size, -1))

    def force_changed(self):
        """Tabulate the force law again from now on (its parameters were changed)."""
        forces, rates = self._tabulate(self.times[self.k:])
        self.forces[self.k:], self.rates[self.k:] = forces, rates

    def continued(self, duration):
        """
        Return a new :class:`Plant` going on from this state for ``duration`` s.

        A long real-time run is a chain of such blocks, so memory stays bounded.
        """
        return Plant(self.mech, duration, self.step, self.integ.force, self.sub * self.step,
                     x0=self.x, t0_ns=self.t_ns, qd0=self.qds[self.k])

    def full_state(self):
        """Full coordinates and velocities (n,) at the current state."""
        self.dyn.qd_last = self.qds[self.k].copy()
        ev = self.dyn.evaluate(self.x, self.force)
        return ev.q[0], ev.qdot[0]

    def advance(self, u, steps=None):
        """
        Integrate ``steps`` steps (one control period by default) with damping ``u``.

        Returns False (and sets ``failure``) where the links could not be closed.
        """
        if self.done:
            return False
        k = self.k
        u = np.asarray(u, float)
        m = min(self.sub if steps is None else steps, self.n_steps - k)
        part, qpart, failed = kernel.ros2_run(
            self.dyn.model, self.xs[k], u, self.forces[k:k + m + 1], self.rates[k:k + m],
            self.step, GAMMA, self.qds[k], self.dyn.tol, self.integ.stiff, self.mech.q_lo,
            self.mech.q_hi)
        if failed >= 0:
            self.failure = (f'the mechanism left its range at t = '
                            f'{self.times[k + failed + 1]:.6g} s (links that cannot close, '
                            'a coordinate outside its limits, or a non-finite state)')
            # keep the states whose own evaluation closed the links: up to the step before
            self.xs[k + 1:k + failed + 1] = part[1:]
            self.qds[k + 1:k + failed + 1] = qpart[1:]
            self.us[k:k + failed + 1] = u
            self.end = max(k + failed - 1, 0)
            return False
        self.xs[k + 1:k + m + 1], self.qds[k + 1:k + m + 1] = part[1:], qpart[1:]
        self.us[k:k + m] = u
        self.us[k + m] = u
        self.k = k + m
        return True

    def trajectory(self, record_every=1):
        """Return the samples so far as a :class:`Trajectory`."""
        end = self.end if self.failure is not None else self.k
        sel = slice(0, end + 1, record_every)
        return Trajectory(self.mech, self.times[sel], self.xs[sel], self.us[sel],
                          self.forces[sel], self.qds[sel], self.failure)


class HeldPlant:
    """
    A mechanism held at rest in one configuration while time goes on (a car on jacks).

    What a plant does after it left its range with ``on_divergence: hold``: it has the
    interface of :class:`Plant` (``advance``, ``full_state``, ``t_ns``, ``done``,
    ``continued``), every period advances the time only, the rates are zero and no external
    force acts.

    Parameters
    ----------
    mech : Mechanism
        The compiled mechanism.
    q : array_like
        Full coordinates to hold (n,).
    duration, step, control_period : float
        s.
    t0_ns : int
        Start time in nanoseconds.

    """

    failure = None

    def __init__(self, mech, q, duration, step, control_period, t0_ns):
        self.mech = mech
        self.q = np.array(q, float)
        self.step = float(step)
        self.step_ns = int(round(self.step * 1e9))
        self.n_steps = int(round(duration / step))
        self.sub = steps_per_period(control_period, step)
        self.t0_ns = int(t0_ns)
        self.k = 0
        self.force = np.zeros(len(mech.forces))

    @property
    def t_ns(self):
        """Return the current time in integer nanoseconds."""
        return self.t0_ns + self.k * self.step_ns

    @property
    def t(self):
        """Return the current time, s."""
        return self.t_ns / 1e9

    @property
    def done(self):
        """Tell whether the duration is reached."""
        return self.k >= self.n_steps

    def force_changed(self):
        """No force acts on a held configuration: nothing to tabulate."""

    def continued(self, duration):
        """Return the same hold going on for ``duration`` s."""
        return HeldPlant(self.mech, self.q, duration, self.step, self.sub * self.step,
                         self.t_ns)

    def full_state(self):
        """Full coordinates and (zero) velocities (n,)."""
        return self.q.copy(), np.zeros_like(self.q)

    @property
    def x(self):
        """Return the held state: at rest, internal states at their start."""
        return self.mech.state_at(self.q[self.mech.ind])

    def advance(self, u, steps=None):
        """Let one control period (or ``steps`` steps) pass; the damping does nothing."""
        self.k = min(self.k + (self.sub if steps is None else steps), self.n_steps)
        return True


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
        (zero-order hold) until the next; ``policy(t, x, force)`` if it has
        ``wants_force = True``; ``policy(t, x, force, (q, qdot))`` with the full coordinates
        as the plant node publishes them if it has ``wants_full_state = True``.  A policy
        with ``constant = True`` is called once.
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
    plant = Plant(mech, duration, step, force, control_period, x0)
    constant = getattr(policy, 'constant', False)
    wants_force = getattr(policy, 'wants_force', False)
    full = getattr(policy, 'wants_full_state', False)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=plant.n_steps, delay=1.0, unit='step', leave=False, disable=None)

    def decide():
        if full:       # the full coordinates as plant_sim publishes them (JointState)
            return np.array(policy(plant.t, plant.x, plant.force, plant.full_state()), float)
        if wants_force:
            return np.array(policy(plant.t, plant.x, plant.force), float)
        return np.array(policy(plant.t, plant.x), float)
    u = decide()
    while not plant.done:
        if not constant and plant.k % plant.sub == 0 and plant.k > 0:
            u = decide()
        before = plant.k
        ok = plant.advance(u, max(plant.sub, 1000) if constant else None)
        if bar is not None:
            bar.update(plant.k - before)
        if not ok and plant.failure is not None and not stop_on_failure:
            raise ConstraintError(plant.failure)
    if bar is not None:
        bar.close()
    return plant.trajectory(record_every)


def steps_per_period(period, step):
    """Whole number of steps in ``period``; raises ValueError if it is not whole."""
    ratio = period / step
    n = int(round(ratio))
    if n < 1 or not math.isclose(ratio, n, rel_tol=0, abs_tol=1e-9):
        raise ValueError(f'the control period {period} s is not a whole multiple of the '
                         f'step {step} s')
    return n
