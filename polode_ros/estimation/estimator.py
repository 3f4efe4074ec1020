# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The state estimator behind ``ros2 run polode_ros state_estimator``: a filter, its refusals.

:class:`StateEstimator` holds a filter (EKF or UKF) in a :class:`.timeline.Timeline`, takes
the known inputs (the damping applied, the external forces) and the sensors' readings by
their stamps, and gives the estimate predicted to a time.  Before a reading reaches the
filter it is checked, and a refused one is counted by its reason:

- ``nonfinite``: a NaN or an infinity in a channel;
- ``saturated``: a channel at its range (the sensors file's ``limit``): the reading says
  only that the truth is beyond it;
- ``stuck``: the same values ``stuck_after`` times in a row from a sensor whose noise is
  larger than its resolution (a live one repeats a whole reading with a probability below
  0.1 per sample and channel here, so twenty in a row is a dead sensor);
- ``outlier``: its NIS above the gate (:mod:`.kalman`);
- ``out_of_order``: a stamp older than the timeline's horizon;
- ``unusable``: the filter could not use it (its links cannot close at the estimate).

A start is not the truth's (the estimator may start after the plant, on a moving car): the
prior's deviations are ``sigma_x`` (by default 5 cm or 50 mrad on each coordinate, 0.5 m/s
or rad/s on each rate: a car in motion), and where ``reset_after`` readings of one sensor
in a row are refused as outliers or unusable -- an estimate that lost the car, as that
sensor sees it -- the estimate starts over from the prior (``resets``).  The NIS gate
opens only after ``warm_up`` readings were taken from a start: a start from the prior is
far from the truth, and a gate judging its first innovations by a covariance the first,
linearized-far-away updates made too small refuses the readings that would bring it there
(the DASS started at rest on a car rolling 50 mrad refused 1500 of 2100 readings in 3 s;
with the warm-up, none after it).

A sensor silent for ``sensor_timeout`` (its newest stamp that old at the estimate's time)
makes :meth:`StateEstimator.estimate` return None: the node then publishes that it has no
state (a JointState with no positions) and the controller answers it with its passive
fail-safe.  A reading with no data (a failed sensor's, ``values`` None) is counted
(``no_data``) and is not a reading seen.  An estimate is never non-finite: a
prediction that would be is refused (the filter keeps its last one), and an estimate that
is not finite is not given.
"""

import math

import numpy as np

from polode_ros.estimation.augmented import AugmentedModel
from polode_ros.estimation.ekf import ExtendedKalmanFilter
from polode_ros.estimation.timeline import Timeline
from polode_ros.estimation.ukf import UnscentedKalmanFilter

FILTERS = {'ekf': ExtendedKalmanFilter, 'ukf': UnscentedKalmanFilter}
REASONS = ('no_data', 'nonfinite', 'saturated', 'stuck', 'outlier', 'out_of_order',
           'unknown_sensor', 'unusable')


def prior_sigma(mech, sigma_q=0.05, sigma_qdot=0.5):
    """
    Return the start's standard deviations: ``sigma_q`` on each independent coordinate.

    ``sigma_qdot`` on each rate, 0 on the force elements' internal states (they start at
    rest with the model).
    """
    return np.concatenate([np.full(mech.ni, float(sigma_q)), np.full(mech.ni, float(sigma_qdot)),
                           np.zeros(mech.nz)])


class StateEstimator:
    """
    A filter on the car's sensors, with its input checks (see the module).

    Parameters
    ----------
    mech : Mechanism
    sensors : list of Sensor
    kind : {'ekf', 'ukf'}
    step : float
        The integrator's step, s (the plant's).
    accel_q, road : see :class:`.augmented.AugmentedModel`
    gate : float
        The NIS gate's probability.
    sensor_timeout : float
        s without a reading after which there is no estimate.
    stuck_after : int
        Identical readings in a row that make a sensor stuck.
    horizon : float
        How late a reading may be and still be taken, s.
    t0_ns : int, optional
        The start; by default the first stamp heard (an input's or a reading's).
    x0, sigma_x : array_like, optional
        The start and its deviations (the model at rest; 0.05 on the coordinates, 0.5 on
        the rates, 0 on internal states).
    max_gap : float
        s of stamps after which the filter's time jumps (see :meth:`_clock`).
    reset_after : int
        Outliers in a row after which the estimate starts over from the prior.
    hold : float
        The EKF's held linearizations, s (:class:`.ekf.ExtendedKalmanFilter`; 0: fresh at
        every use; the UKF has none).
    warm_up : int
        Readings taken after a start before the NIS gate judges them.
    scheduled : bool
        The EKF's linearizations are taken by :meth:`relinearize` (once a period, after an
        estimate), the readings' only past twice ``hold``.

    """

    def __init__(self, mech, sensors, kind='ekf', step=0.001, accel_q=1e-4, road=None,
                 gate=0.999, sensor_timeout=0.1, stuck_after=20, horizon=0.05, t0_ns=None,
                 x0=None, sigma_x=None, max_gap=1.0, reset_after=20, warm_up=100, hold=0.0,
                 scheduled=False):
        self.mech = mech
        self.model = AugmentedModel(mech, sensors, step, accel_q=accel_q, road=road)
        x0 = mech.dynamics().initial_state() if x0 is None else np.asarray(x0, float)
        sigma_x = prior_sigma(mech) if sigma_x is None else sigma_x
        xa, p0 = self.model.prior(x0, sigma_x=sigma_x)
        self.x_prior, self.p_prior = xa.copy(), p0.copy()
        self.reset_after = int(reset_after)
        self.gate = float(gate)
        self.warm_up = int(warm_up)
        self.since_start = 0
        held = {'hold': hold, 'scheduled': scheduled} if kind == 'ekf' else {}
        self.filt = FILTERS[kind](self.model, xa, p0, gate=1.0 if self.warm_up else gate,
                                  **held)
        self.line = Timeline(self.filt, int(round(step * 1e9)), t0_ns or 0,
                             int(round(horizon * 1e9)))
        self.started = t0_ns is not None
        self.max_gap_ns = int(round(max_gap * 1e9))
        self.sensors = {s.name: s for s in sensors}
        self.outliers_in_a_row = dict.fromkeys(self.sensors, 0)
        self.sensor_timeout_ns = int(round(sensor_timeout * 1e9))
        self.stuck_after = int(stuck_after)
        self.t0_ns = int(t0_ns or 0)
        self.last_seen = dict.fromkeys(self.sensors)
        self.repeats = dict.fromkeys(self.sensors, (None, 0))
        self.counts = {'readings': 0, 'accepted': 0, 'time_jumps': 0, 'resets': 0,
                       **dict.fromkeys(REASONS, 0)}
        self.nis_sum = {name: [0.0, 0] for name in self.sensors}    # NIS, channels
        self.last_innovation = {}
        self.last_force = None

    # ------------------------------------------------------------------- time
    def _clock(self, stamp_ns):
        """
        Start the filter's time at the first stamp; follow a jump of the stamps.

        A stamp more than ``max_gap`` after the filter's time (a clock that jumped, a plant
        restarted later) moves the filter's time there with its estimate as it was, counted
        in ``time_jumps``: predicting over the gap would take its length in steps.
        """
        stamp_ns = int(stamp_ns)
        line = self.line
        if not self.started or stamp_ns - line.t_ns > self.max_gap_ns:
            if self.started:
                self.counts['time_jumps'] += 1
            self.started = True
            line.t_ns = stamp_ns
            line.history.clear()
            held = line.inputs[-1]
            held.stamp_ns = stamp_ns
            line.inputs = [held]
            self.t0_ns = stamp_ns
            self.last_seen = dict.fromkeys(self.sensors)

    # ------------------------------------------------------------------- inputs
    def set_damping(self, stamp_ns, u):
        """Take the damping the plant applies from ``stamp_ns`` on (its applied damping)."""
        self._clock(stamp_ns)
        self.line.set_input(stamp_ns, u=np.asarray(u, float))

    def set_force(self, stamp_ns, force):
        """Take the known external forces at ``stamp_ns``, held along the slope from the last."""
        self._clock(stamp_ns)
        force = np.asarray(force, float)
        rate = np.zeros_like(force)
        if self.last_force is not None and stamp_ns > self.last_force[0]:
            rate = (force - self.last_force[1]) / ((stamp_ns - self.last_force[0]) * 1e-9)
        self.last_force = (int(stamp_ns), force.copy())
        self.line.set_input(stamp_ns, force=force, rate=rate)

    # ------------------------------------------------------------------- readings
    def _refuse(self, reason):
        self.counts[reason] += 1
        return reason

    def _stuck(self, sensor, values):
        last, n = self.repeats[sensor.name]
        n = n + 1 if last is not None and np.array_equal(last, values) else 1
        self.repeats[sensor.name] = (values.copy(), n)
        lively = any(c.noise_density * math.sqrt(sensor.rate) > c.quantum
                     for c in sensor.channels)
        return lively and n >= self.stuck_after

    def readings(self, batch):
        """
        Take a batch of ``(stamp_ns, name, values)`` readings in a fixed order; the reasons.

        By stamp, and at equal stamps in the order of the sensors list: sequential updates
        in another order give another estimate (to rounding), so a batch gathered from
        topics in the order they arrived gives the same estimate as one gathered offline.
        """
        order = {name: k for k, name in enumerate(self.sensors)}
        return [self.reading(name, stamp, values) for stamp, name, values in
                sorted(batch, key=lambda r: (r[0], order.get(r[1], len(order))))]

    def reading(self, name, stamp_ns, values):
        """
        Check and take one reading of sensor ``name``; return '' or the reason it was refused.

        A refused reading never reaches the filter; every reading counts as seen for
        ``sensor_timeout`` only once it was taken.
        """
        self.counts['readings'] += 1
        self._clock(stamp_ns)
        sensor = self.sensors.get(name)
        if sensor is None:
            return self._refuse('unknown_sensor')
        if values is None:
            return self._refuse('no_data')
        values = np.asarray(values, float)
        if values.shape != (len(sensor.channels),) or not np.isfinite(values).all():
            return self._refuse('nonfinite')
        limits = np.array([c.limit for c in sensor.channels])
        if np.any(np.abs(values) >= limits):
            return self._refuse('saturated')
        if self._stuck(sensor, values):
            return self._refuse('stuck')
        verdict = self.line.take(stamp_ns, name, values)
        if not verdict.accepted:
            reason = {'stamp out of order': 'out_of_order', 'outlier (NIS gate)': 'outlier',
                      }.get(verdict.reason, 'unusable')
            if reason == 'out_of_order':       # the timeline counts them
                self.counts['out_of_order'] = self.line.out_of_order
                return reason
            # an outlier or an unusable reading counts towards a reset, per sensor: an
            # estimate whose IMU bias took a wrong value in the warm-up refused every IMU
            # reading after it (14 389 in 30 s of the realtime loop) while the struts, taken
            # in between, kept a count over all sensors from ever reaching reset_after
            self.outliers_in_a_row[name] += 1
            if self.outliers_in_a_row[name] >= self.reset_after:
                self._reset()
            return self._refuse(reason)
        self.outliers_in_a_row[name] = 0
        self.counts['accepted'] += 1
        self.since_start += 1
        if self.since_start >= self.warm_up:
            self.filt.gate = self.gate
        self.counts['out_of_order'] = self.line.out_of_order
        acc = self.nis_sum[name]
        acc[0] += verdict.nis
        acc[1] += verdict.y.size
        self.last_innovation[name] = verdict.y.copy()
        seen = self.last_seen[name]
        self.last_seen[name] = stamp_ns if seen is None else max(seen, stamp_ns)
        return ''

    def _reset(self):
        """Start the estimate over from the prior (it lost the car), at the filter's time."""
        self.filt.x, self.filt.P = self.x_prior.copy(), self.p_prior.copy()
        self.filt.qd = self.mech.q0[self.mech.dep].copy()
        if hasattr(self.filt, 'held_a'):        # linearized where the car was: let go
            self.filt.held_a, self.filt.held_h = None, {}
        self.line.history.clear()
        self.outliers_in_a_row = dict.fromkeys(self.sensors, 0)
        self.since_start = 0
        self.filt.gate = 1.0 if self.warm_up else self.gate
        self.counts['resets'] += 1

    # ------------------------------------------------------------------- output
    def missing(self, t_ns):
        """Return the sensors with no reading taken within ``sensor_timeout`` of ``t_ns``."""
        out = []
        for name, seen in self.last_seen.items():
            since = self.t0_ns if seen is None else seen
            if t_ns - since > self.sensor_timeout_ns:
                out.append(name)
        return out

    def estimate(self, t_ns):
        """
        Return (x, P) predicted to ``t_ns``, or None while a sensor is missing.

        ``x`` is the augmented estimate (the model's state first), ``P`` its covariance.
        """
        if not self.started or self.missing(t_ns):
            return None
        x, p, ok = self.line.estimate(t_ns)
        if not (ok and np.isfinite(x).all() and np.isfinite(p).all()):
            return None
        return x, p

    def warm(self):
        """
        Run every compiled kernel the filter calls once, at the prior (the estimate stays).

        numba loads a kernel from its cache at its first call: in the realtime loop that
        was the first second's readings, which then came tens of ms late, rewound the
        filter and, at 0.37 s, had it refuse 20 IMU readings in a row and start over.
        """
        model, mech = self.model, self.mech
        x, u = self.x_prior, mech.u_nominal
        force, qd = np.zeros(len(mech.forces)), self.filt.qd.copy()
        a = model.jacobian(x, u, force, qd)
        model.discretize(a, model.step)
        for name in model.sensors:
            model.measure(x, u, force, name, qd)
            model.measurement_jacobian(x, u, force, name, qd, a=a)
        model.propagate(x, u, np.zeros((3, len(mech.forces))), np.zeros((2, len(mech.forces))),
                        qd)
        model.measure_model.dyn.qd_last = qd

    def relinearize(self, u=None):
        """Take the EKF's linearizations afresh at the estimate now (``scheduled``), at ``u``."""
        if self.started and hasattr(self.filt, 'relinearize'):
            self.filt.relinearize(max(self.filt.hold_steps, 1), u)

    def nis_per_channel(self):
        """Return each sensor's mean NIS per channel so far (1 for a consistent filter)."""
        return {n: (s / c if c else float('nan')) for n, (s, c) in self.nis_sum.items()}
