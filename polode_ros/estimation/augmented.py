# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The estimator's model: the plant's state augmented with what the car does not know.

The estimated state is ``xa = (x, w, r, b)``:

- ``x`` (nx): the model's own state (q_i, q_dot_i, z), propagated by the plant's own
  integrator (``kernel.ros2_run``, the same ROS2 steps as :class:`.simulate.Plant`), so with
  exact inputs the estimator's prediction is the plant's state to rounding;
- ``w``, ``r`` (nw each, models with tires): the road height under each track and its rate.
  The road is unknown to the car: a disturbance state, not process noise on the wheels,
  because the tire force it causes, k_t (w - y) + c_t (r - y_dot), is a function of the
  wheel's state that the filter must know to predict.  ISO 8608's G_d(n) = G_d(n0)
  (n/n0)^-2 at a speed v is a road whose rate has the flat one-sided PSD S = (2 pi n0)^2
  G_d(n0) v up to the band's edge f_c = n_max v.  The rate is modelled as the
  Ornstein-Uhlenbeck process r_dot = -beta r + white noise with beta = 2 pi f_c, whose PSD
  is S below f_c and falls off above it (a white rate would put the tire damper's force on
  the wheel as a white acceleration of several m/s^2 at a millisecond, which no road has):
  the noise's intensity is S beta^2 / 2 (:func:`road_model`);
- ``b``: the biases of the channels the filter estimates (by default each with an unknown
  bias: the IMU's three, the wheel accelerometers'), a random walk of the sensor's
  ``bias_walk`` with a prior of its ``bias_sigma``.

Process noise on x: white accelerations of spectral density ``accel_q`` on every
independent coordinate (1e-4 by default: the model's own errors, the external force
between its stamps; on the DASS under the paper's force a filter at 1e-4 has NIS per
channel 0.97, at 1e-2 0.83, at 1 0.70).  Discretization over a prediction of dt: Phi =
expm(A dt) of the augmented Jacobian A (the engine's complex-step d f/dx, and d f/d(w, r)
by a complex step on the road inputs) and Q_d by Van Loan's exponential.
"""

import math

import numpy as np
from polode_ros.mechanics import kernel
from polode_ros.mechanics.dynamics import COMPLEX_STEP
from polode_ros.simulation.integrator import GAMMA, STIFF
from polode_ros.simulation.road import BAND, CLASSES, N0
from polode_ros.simulation.sensors import MeasurementModel
import scipy.linalg


def road_model(road_class='C', speed=60.0 / 3.6, n_max=BAND[1]):
    """
    Return (beta, q): the road rate's decay rate (1/s) and its noise intensity (m^2/s^5).

    ISO 8608's road of ``road_class`` at ``speed`` (m/s), its band up to ``n_max``
    (cycle/m): beta = 2 pi n_max v, q = S beta^2 / 2 with S = (2 pi n0)^2 G_d(n0) v.
    """
    beta = 2 * math.pi * n_max * speed
    s = (2 * math.pi * N0) ** 2 * CLASSES[road_class] * speed
    return beta, 0.5 * s * beta ** 2


class AugmentedModel:
    """
    The augmented state's layout, its propagation, Jacobians and measurement functions.

    Parameters
    ----------
    mech : Mechanism
        The model the plant and the controller load.
    sensors : list of Sensor
        The car's sensors (:func:`.sensors.load_sensors`).
    step : float
        The integrator's step, s (the plant's).
    accel_q : float
        Spectral density of the white accelerations on each independent coordinate
        [(m/s^2)^2/Hz or (rad/s^2)^2/Hz].
    road : (float, float), optional
        (beta, q) of the road's rate (:func:`road_model`; class C at 60 km/h by default).
    biases : sequence of str, optional
        Channels (``<sensor>.<axis>``) whose bias is a state; by default every channel
        with an unknown bias (a ``bias_sigma`` or a ``bias_walk``).  A bias not estimated
        is taken as its constant.

    """

    def __init__(self, mech, sensors, step, accel_q=1e-4, road=None, biases=None):
        self.mech = mech
        self.measure_model = MeasurementModel(mech, sensors)
        self.sensors = {s.name: s for s in sensors}
        self.step = float(step)
        self.nx, self.nw = mech.nx, len(mech.roads)
        self.nf = len(mech.forces)
        channels = [c for s in sensors for c in s.channels]
        if biases is None:
            self.bias_channels = [c for c in channels if c.bias_sigma > 0 or c.bias_walk > 0]
        else:
            self.bias_channels = [c for c in channels if c.name in set(biases)]
        self.nb = len(self.bias_channels)
        self.nr = 2 * self.nw                       # road heights, then their rates
        self.n = self.nx + self.nr + self.nb
        self.names = (mech.state_names() + [f'road.{r}' for r in mech.roads]
                      + [f'road_rate.{r}' for r in mech.roads]
                      + [f'bias.{c.name}' for c in self.bias_channels])
        self.beta, road_q = road_model() if road is None else map(float, road)
        q = np.zeros(self.n)
        q[mech.ni:2 * mech.ni] = accel_q
        q[self.nx + self.nw:self.nx + self.nr] = road_q
        q[self.nx + self.nr:] = [c.bias_walk ** 2 for c in self.bias_channels]
        self.q_c = np.diag(q)
        self.bias_index = {c.name: self.nx + self.nr + k
                           for k, c in enumerate(self.bias_channels)}
        self.no_limits = np.full(mech.n, np.inf)
        self.road_inputs = np.arange(self.nf, self.nf + self.nr)
        self._noise = {}            # sensor -> (R, R^-1): noise_and_inverse

    # ------------------------------------------------------------------- the state
    def prior(self, x0, sigma_x=None):
        """
        Return the augmented start (n,) and its covariance (n, n).

        ``sigma_x``: the standard deviations of x's entries (0: known exactly); roads start
        at 0 m with 1 cm and their rates at 0 with the process's stationary deviation; each
        bias at its constant with the sensor's ``bias_sigma``.
        """
        rate_sigma = math.sqrt(self.q_c[self.nx + self.nw, self.nx + self.nw] / (2 * self.beta)) \
            if self.nw else 0.0
        xa = np.concatenate([np.asarray(x0, float), np.zeros(self.nr),
                             [c.bias for c in self.bias_channels]])
        sig = np.concatenate([np.zeros(self.nx) if sigma_x is None else
                              np.broadcast_to(np.asarray(sigma_x, float), (self.nx,)),
                              np.full(self.nw, 0.01), np.full(self.nw, rate_sigma),
                              [c.bias_sigma for c in self.bias_channels]])
        return xa, np.diag(sig ** 2)

    def inputs(self, xa, force):
        """Return the kernels' input vector: known forces, the road's heights and rates."""
        row = np.zeros(self.mech.n_inputs)
        row[:self.nf] = np.asarray(force, float)[:self.nf]
        row[self.nf:self.nf + self.nr] = xa[self.nx:self.nx + self.nr]
        return row

    def road_mean(self, xa, times):
        """Return the road's mean heights and rates at ``times`` after now (the OU decay)."""
        w0, r0 = xa[self.nx:self.nx + self.nw], xa[self.nx + self.nw:self.nx + self.nr]
        decay = np.exp(-self.beta * np.asarray(times, float))[:, None]
        return w0 + r0 * (1.0 - decay) / self.beta, r0 * decay

    # ------------------------------------------------------------------- prediction
    def propagate(self, xa, u, forces, rates, qd):
        """
        Advance the mean over ``len(forces) - 1`` integrator steps with damping ``u``.

        ``forces`` (m + 1, nf), ``rates`` (m, nf): the known forces at the step times and
        their rates; the roads follow their mean, the biases are held (random walks).
        Returns (xa, qd, ok).
        """
        forces = np.atleast_2d(np.asarray(forces, float))
        m = forces.shape[0] - 1
        if m < 1:
            return xa.copy(), np.array(qd, float), True
        nf, nw, nr = self.nf, self.nw, self.nr
        # the input rows of every step at once (what inputs() gives one at a time: a
        # reading's prediction spent 50 us building them row by row)
        rows = np.zeros((m + 1, self.mech.n_inputs))
        rows[:, :nf] = forces[:, :nf]
        rate_rows = np.zeros((m, self.mech.n_inputs))
        rate_rows[:, :nf] = np.asarray(rates, float).reshape(m, -1)[:, :nf]
        out = xa.copy()
        if nw:
            w, r = self.road_mean(xa, np.arange(m + 1) * self.step)
            rows[:, nf:nf + nw], rows[:, nf + nw:nf + nr] = w, r
            rate_rows[:, nf:nf + nw] = r[:-1]
            rate_rows[:, nf + nw:nf + nr] = -self.beta * r[:-1]
            out[self.nx:self.nx + nw], out[self.nx + nw:self.nx + nr] = w[-1], r[-1]
        xs, qds, failed = kernel.ros2_run(
            self.mech.model, kernel.as_row(xa[:self.nx]), kernel.as_row(u), rows, rate_rows,
            self.step, GAMMA, kernel.as_row(qd), kernel.NEWTON_TOL, STIFF,
            -self.no_limits, self.no_limits)
        out[:self.nx] = xs[-1]
        return out, qds[-1], failed < 0 and bool(np.isfinite(xs[-1]).all())

    def jacobian(self, xa, u, force, qd):
        """
        Return A = d xa_dot / d xa (n, n).

        The engine's complex-step d f/dx, d f/dw and d f/dr of the road's heights and rates
        (a complex step on the inputs: the tires' spring and damper), and the road's own
        w_dot = r, r_dot = -beta r.
        """
        dyn = self.measure_model.dyn
        dyn.qd_last = np.array(qd, float)
        row = self.inputs(xa, force)
        a = np.zeros((self.n, self.n))
        x = kernel.as_row(xa[:self.nx])
        dyn.evaluate(x, row)            # the links closed at x: the complex steps start there
        a[:self.nx, :self.nx + self.nr] = kernel.jacobian_inputs(
            self.mech.model, x, kernel.as_row(u), row, dyn.qd_last, COMPLEX_STEP,
            self.road_inputs)
        for k in range(self.nw):
            a[self.nx + k, self.nx + self.nw + k] = 1.0
            a[self.nx + self.nw + k, self.nx + self.nw + k] = -self.beta
        return a

    def transition(self, xa, u, force, qd, dt):
        """
        Return Phi = expm(A dt) and Q_d = int_0^dt Phi(s) Q_c Phi(s)^T ds over ``dt`` s.

        Van Loan's construction: one matrix exponential of [[-A, Q_c], [0, A^T]] dt gives
        both (exact for the linearized system; the road's rate decays by beta dt = 0.6 over
        2 ms at 60 km/h, where Q_c dt would be 70 % too large).
        """
        return self.discretize(self.jacobian(xa, u, force, qd), dt)

    def discretize(self, a, dt):
        """Return (Phi, Q_d) of the Jacobian ``a`` over ``dt`` s (see :meth:`transition`)."""
        n = self.n
        block = np.zeros((2 * n, 2 * n))
        block[:n, :n], block[:n, n:], block[n:, n:] = -a, self.q_c, a.T
        e = scipy.linalg.expm(block * dt)
        phi = e[n:, n:].T
        q_d = phi @ e[:n, n:]
        return phi, 0.5 * (q_d + q_d.T)

    # ------------------------------------------------------------------- measurements
    def measure(self, xa, u, force, sensor, qd=None):
        """Return what sensor ``sensor`` reads at ``xa`` (biases included, no noise)."""
        if qd is not None:
            self.measure_model.dyn.qd_last = np.array(qd, float)
        s = self.sensors[sensor]
        z = self.measure_model.exact_one(xa[:self.nx], u, self.inputs(xa, force), s)
        for k, c in enumerate(s.channels):
            j = self.bias_index.get(c.name)
            if j is not None:
                z[k] += xa[j]
        return z

    def measurement_jacobian(self, xa, u, force, sensor, qd, a=None):
        """
        H = d measure / d xa (channels, n): central differences of the compiled h.

        x's and the road's columns from :meth:`.sensors.MeasurementModel.jacobian` (the road
        enters through the kernel's inputs: the tires' heights and rates), a bias's 1.  The
        links are closed at ``xa`` first (from ``qd``), as the complex steps need.

        Given ``a``, the dynamics Jacobian :meth:`jacobian` (n, n), an IMU's or an
        accelerometer's H is the chain rule's instead, H = H_x + G a[q_ddot_i rows]
        (:meth:`.sensors.MeasurementModel.acceleration_parts`): the same matrix where ``a``
        is taken at ``xa`` (to the differences' error), for a tenth of the work.
        """
        s = self.sensors[sensor]
        mm = self.measure_model
        row = self.inputs(xa, force)
        if qd is not None:
            mm.dyn.qd_last = np.array(qd, float)
        mm.read(s, xa[:self.nx], u, row)
        hmat = np.zeros((len(s.channels), self.n))
        parts = None if a is None else mm.acceleration_parts(s, xa[:self.nx], u, row)
        if parts is not None:
            ni = self.mech.ni
            hmat[:, :self.nx] = parts[0]
            hmat += parts[1] @ np.asarray(a)[ni:2 * ni]
        else:
            hmat[:, :self.nx + self.nr] = mm.jacobian(s, xa[:self.nx], u, row,
                                                      self.road_inputs)
        for k, c in enumerate(s.channels):
            j = self.bias_index.get(c.name)
            if j is not None:
                hmat[k, j] = 1.0
        return hmat

    def accelerometer(self, sensor):
        """Whether sensor ``sensor`` reads accelerations (its H takes the dynamics' A)."""
        return self.sensors[sensor].kind != 'strut_travel'

    def noise(self, sensor):
        """R: the sensor's noise covariance per sample (diagonal; white noise, quantization)."""
        s = self.sensors[sensor]
        return np.diag([c.variance(s.rate) for c in s.channels])

    def noise_and_inverse(self, sensor):
        """Return (R, R^-1 or None where a channel is noiseless), built once per sensor."""
        held = self._noise.get(sensor)
        if held is None:
            r = self.noise(sensor)
            held = self._noise[sensor] = (r, np.diag(1.0 / np.diag(r))
                                          if np.all(np.diag(r) > 0) else None)
        return held
