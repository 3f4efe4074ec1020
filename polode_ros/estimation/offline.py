# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The offline chain: the plant, its sensors and a filter, one control period at a time.

What ``plant_sim`` and ``state_estimator`` do in a ROS graph, in one process: the plant
advances a period with the damping the policy chose, its sensors sample the true states
on their grids, the filter predicts with the known forces and corrects with each reading
as it is delivered (after its latency), and the policy decides on the estimate.

The filter runs in a :class:`.timeline.Timeline`: each reading taken at its own stamp
(a late one rewound in), the known inputs held from their stamps -- here one per
integrator step, the plant's own table (``held_inputs``: one per period, as a node hears
them) -- and the estimate of each period predicted to its end.
"""

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Run:
    """A chain's record: per period the time, true state, estimate and its deviations."""

    times: list = field(default_factory=list)
    truth: list = field(default_factory=list)
    estimate: list = field(default_factory=list)
    sigma: list = field(default_factory=list)
    nees: list = field(default_factory=list)
    innovations: list = field(default_factory=list)
    damping: list = field(default_factory=list)

    def arrays(self):
        """Return the record as arrays: times, truth, estimate, sigma, nees, damping."""
        return tuple(np.array(v) for v in (self.times, self.truth, self.estimate, self.sigma,
                                           self.nees, self.damping))

    def nis(self, sensor=None):
        """Return each accepted innovation's NIS and its channel count, of one sensor or all."""
        rows = [(i.nis, i.y.size) for i in self.innovations
                if i.accepted and (sensor is None or i.sensor == sensor)]
        return np.array(rows).reshape(-1, 2)


def _nees(e, p):
    """Return the normalized estimation error squared e^T P^-1 e (NaN where P is singular)."""
    if np.linalg.matrix_rank(p) < p.shape[0]:
        return np.nan
    return float(e @ np.linalg.solve(p, e))


def follow(plant, suite, filt, policy=None, held_inputs=False, horizon_ns=50_000_000):
    """
    Run ``plant`` to its end with ``suite``'s sensors and the filter ``filt`` following it.

    Parameters
    ----------
    plant : simulate.Plant
        The truth, at its start.
    suite : sensors.SensorSuite
        The car's sensors on it.
    filt : ekf.ExtendedKalmanFilter or ukf.UnscentedKalmanFilter
        The filter, at the plant's start.
    policy : callable, optional
        ``policy(t, x_estimate) -> damping``; the nominal damping by default.
    held_inputs : bool
        Give the filter the forces once a period, as a node hears them (their rate from the
        last two), not at every step.
    horizon_ns : int
        The timeline's horizon for late readings.

    Returns
    -------
    Run
        ``timeline`` holds the filter's counts (rewinds, out of order).

    """
    from polode_ros.estimation.timeline import Timeline
    mech = plant.mech
    nx, nf = mech.nx, len(mech.forces)
    line = Timeline(filt, plant.step_ns, plant.t_ns, horizon_ns)
    run = Run()
    run.timeline = line
    u = mech.u_nominal.copy()
    last = None                         # the force last heard, and when (held_inputs)
    while not plant.done:
        k0 = plant.k
        if not plant.advance(u):
            break
        for k in range(k0, plant.k + 1):
            t_ns = plant.t0_ns + k * plant.step_ns
            if not held_inputs:
                line.set_input(t_ns, u=plant.us[k], force=plant.forces[k, :nf],
                               rate=plant.rates[k, :nf])
            elif k == k0:               # as a node hears it: once a period, at its stamp
                force, t = plant.forces[k, :nf], plant.times[k]
                slope = np.zeros(nf) if last is None else (force - last[0]) / (t - last[1])
                line.set_input(t_ns, u=plant.us[k], force=force, rate=slope)
                last = (force.copy(), t)
            if k > k0:               # the sensors sample inside the period
                suite.sample(t_ns, plant.xs[k], plant.us[k], plant.forces[k])
        for reading in sorted(suite.deliver(plant.t_ns), key=lambda r: r.stamp_ns):
            if reading.values is None:      # a failed sensor's: no data to take
                continue
            run.innovations.append(line.take(reading.stamp_ns, reading.sensor, reading.values))
        x, p, _ = line.estimate(plant.t_ns)
        run.times.append(plant.t)
        run.truth.append(plant.x.copy())
        run.estimate.append(x[:nx].copy())
        run.sigma.append(np.sqrt(np.clip(np.diag(p)[:nx], 0.0, None)))
        run.nees.append(_nees(x[:nx] - plant.x, p[:nx, :nx]))
        run.damping.append(u.copy())
        if policy is not None:
            u = np.asarray(policy(plant.t, x[:nx]), float)
    return run


def lockstep_chain(plant, suite, est, policy, fallback=None):
    """
    Run the ROS lockstep loop plant -> state_estimator -> controller in one process.

    As ``state_estimator`` runs it in lockstep: at each state's stamp t_k the estimator has
    the force F_k and the damping applied from t_(k-1), takes the readings the plant
    delivered by t_(k-1) (:meth:`.StateEstimator.readings`) and estimates at t_k; the command
    ``policy(t, x_estimate, force)`` (the damping the plant applies) holds from t_k.

    Parameters
    ----------
    plant : simulate.Plant
        The truth, at its start.
    suite : sensors.SensorSuite
        The car's sensors on it (the plant's ``sensor_seed``).
    est : estimator.StateEstimator
        The node's estimator, not yet started.
    policy : callable
        ``policy(t, x_estimate, force) -> damping`` the plant applies.
    fallback : array_like, optional
        The damping applied where the estimator has no estimate because a sensor is missing
        (past its ``sensor_timeout``): the node then publishes that it has no state and the
        controller answers with its fail-safe.  Without it such a period is an error.

    Returns
    -------
    Run
        Per period the time, truth, estimate, deviations and the damping applied (the
        estimate and its sigma NaN where there was none).

    """
    mech = plant.mech
    nx, nf = mech.nx, len(mech.forces)
    run = Run()
    delivered, before = [], None
    while True:
        t_ns, k = plant.t_ns, plant.k
        if before is not None:
            est.set_damping(before[0], before[1])
        est.set_force(t_ns, plant.forces[k, :nf])
        if before is not None:
            est.readings([(r.stamp_ns, r.sensor, r.values) for r in delivered])
        delivered = suite.deliver(t_ns)
        out = est.estimate(t_ns)
        if out is None and (fallback is None or not est.missing(t_ns)):
            raise RuntimeError(f'no estimate at {t_ns} ns')
        run.times.append(plant.t)
        run.truth.append(plant.x.copy())
        if out is None:
            u = np.asarray(fallback, float).copy()
            run.estimate.append(np.full(nx, np.nan))
            run.sigma.append(np.full(nx, np.nan))
            run.nees.append(np.nan)
        else:
            x, p = out
            u = np.asarray(policy(plant.t, x[:nx].copy(), plant.forces[k, :nf].copy()), float)
            run.estimate.append(x[:nx].copy())
            run.sigma.append(np.sqrt(np.clip(np.diag(p)[:nx], 0.0, None)))
            run.nees.append(_nees(x[:nx] - plant.x, p[:nx, :nx]))
        run.damping.append(u.copy())
        if plant.done or not plant.advance(u):
            break
        for j in range(k + 1, plant.k + 1):
            suite.sample(plant.t0_ns + j * plant.step_ns, plant.xs[j], plant.us[j],
                         plant.forces[j])
        before = (t_ns, u)
    return run
