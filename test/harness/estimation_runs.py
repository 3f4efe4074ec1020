# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Shared set-ups of the estimation tests: noiseless sensors, a seeded road, a chain run."""

import dataclasses

import numpy as np
from polode_ros.estimation.augmented import AugmentedModel
from polode_ros.estimation.ekf import ExtendedKalmanFilter
from polode_ros.estimation.offline import follow
from polode_ros.estimation.ukf import UnscentedKalmanFilter
from polode_ros.models import load_model
from polode_ros.simulation import sensors as S
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import Plant

FILTERS = {'ekf': ExtendedKalmanFilter, 'ukf': UnscentedKalmanFilter}


def noiseless(sensors):
    """Return the same sensors with every noise term at 0 (rate and latency kept)."""
    return [dataclasses.replace(s, channels=tuple(S.Channel(c.name) for c in s.channels),
                                dropout=0.0) for s in sensors]


class OURoad:
    """
    The estimator's own road as an input law: the rate an Ornstein-Uhlenbeck process.

    Sampled exactly at the integrator's steps (r_k+1 = a r_k + sd N(0, 1)), the height its
    trapezoidal integral; the heights' rates are r, the rates' their differences.
    """

    def __init__(self, mech, beta, q, step, seed):
        self.mech, self.beta, self.q, self.step, self.seed = mech, beta, q, step, seed

    def sample(self, times):
        """Return the inputs and their rates at ``times`` (N, n_inputs) each."""
        n, nf, nw = times.size, len(self.mech.forces), len(self.mech.roads)
        rng = np.random.default_rng(self.seed)
        a = np.exp(-self.beta * self.step)
        sd = np.sqrt(self.q * (1 - a * a) / (2 * self.beta))
        r = np.zeros((n, nw))
        r[0] = rng.standard_normal(nw) * np.sqrt(self.q / (2 * self.beta))
        for k in range(1, n):
            r[k] = a * r[k - 1] + sd * rng.standard_normal(nw)
        w = np.vstack([np.zeros(nw), np.cumsum(0.5 * (r[1:] + r[:-1]) * self.step, axis=0)])
        vals, rates = np.zeros((n, self.mech.n_inputs)), np.zeros((n, self.mech.n_inputs))
        vals[:, nf:nf + nw], vals[:, nf + nw:] = w, r
        rates[:, nf:nf + nw], rates[:-1, nf + nw:] = r, np.diff(r, axis=0) / self.step
        return vals, rates


def chain(name, kind='ekf', duration=1.0, noisy=True, seed=1, road=None, gate=0.999,
          sensors='sensors', accel_q=1e-4, hold=None):
    """
    Run the plant ``name`` under a 0.7 Hz lateral force (or a ``road``) with a filter on it.

    ``sensors``: a sensors file's name, or a function of the mechanism giving the sensors;
    ``accel_q``: the filter's white accelerations (the plant has none: its forces are known);
    ``hold``: the EKF's held linearizations, s.
    Returns (mech, suite, filter, run).
    """
    mech = load_model(name)
    sens = S.load_sensors(mech, sensors) if isinstance(sensors, str) else sensors(mech)
    sens = sens if noisy else noiseless(sens)
    model = AugmentedModel(mech, sens, 0.001, accel_q=accel_q, road=road)
    force = road if road is None else OURoad(mech, road[0], road[1], 0.001, seed + 100)
    if force is None:
        force = SineForce(mech.n_inputs, 0, 2000.0, 0.7)
    plant = Plant(mech, duration, 0.001, force, 0.005)
    suite = S.SensorSuite(mech, sens, seed=seed)
    x0, p0 = model.prior(plant.x, sigma_x=1e-3 if noisy else None)
    if noisy:       # the filter's start drawn from its prior (a consistent start), seeded
        rng = np.random.default_rng(seed + 200)
        x0[:mech.nx] += 1e-3 * rng.standard_normal(mech.nx)
    filt = FILTERS[kind](model, x0, p0, gate=gate, **({} if hold is None else {'hold': hold}))
    return mech, suite, filt, follow(plant, suite, filt)
