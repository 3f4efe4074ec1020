# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Steering manoeuvres as a lateral acceleration a_y(t) of the road frame.

In the frame that moves with the car along its path every body feels the d'Alembert force
-m a_y at its centre of mass; a model file declares that input as a force
``{name: a_y, frame_acceleration: [1.0, 0.0]}`` (see :mod:`polode_ros.mechanics.spec`), and
a manoeuvre drives its magnitude, m/s^2.  Each manoeuvre is a :class:`Profile` with the
interface of :class:`~polode_ros.simulation.excitation.SineForce` (``__call__``, ``rate``,
``sample``):

- :func:`step_steer`: a ramp to a steady a_y (ISO 7401's step input, the steering ramped in
  ``rise`` s);
- :func:`sine_sweep`: constant amplitude, frequency rising linearly from f0 to f1;
- :func:`double_lane_change`: the ISO 3888-2 obstacle-avoidance track driven at a constant
  speed, a_y = v^2 kappa along a smooth path through the lanes, limited by the tires' grip
  and smoothed by the driver's lag.
"""

import math

import numpy as np
import scipy.signal

G = 9.81

# ISO 3888-2 section lengths, m: lane 1, gap, lane 3 (the side lane), gap, lane 5
DLC_SECTIONS = (12.0, 13.5, 11.0, 12.5, 12.0)


class Profile:
    """
    A tabulated a_y(t) driving one force of a mechanism (linear between samples).

    Parameters
    ----------
    times, values : ndarray
        Samples of the magnitude (m/s^2 for a frame acceleration); constant before the
        first and after the last.
    n_forces, index : int
        The mechanism's number of external forces and the one driven.
    name : str
        What the profile is, for reports.

    """

    def __init__(self, times, values, n_forces=1, index=0, name='profile'):
        self.times = np.asarray(times, float)
        self.values = np.asarray(values, float)
        if self.times.size < 2 or np.any(np.diff(self.times) <= 0.0):
            raise ValueError('a profile needs increasing sample times')
        if not np.all(np.isfinite(self.values)):
            raise ValueError('a profile must be finite')
        self.slopes = np.gradient(self.values, self.times)
        self.n = int(n_forces)
        self.index = int(index)
        self.name = name

    @property
    def duration(self):
        """Return the time of the last sample, s."""
        return float(self.times[-1])

    def magnitude(self, t):
        """Return a_y at times ``t`` (array)."""
        return np.interp(t, self.times, self.values)

    def __call__(self, t):
        """Force magnitudes at time ``t``, shape (n_forces,)."""
        out = np.zeros(self.n)
        out[self.index] = np.interp(t, self.times, self.values)
        return out

    def rate(self, t):
        """Time derivative of :meth:`__call__`."""
        out = np.zeros(self.n)
        if self.times[0] <= t <= self.times[-1]:
            out[self.index] = np.interp(t, self.times, self.slopes)
        return out

    def sample(self, times):
        """Return magnitudes and their rates at many times: two arrays (N, n_forces)."""
        times = np.asarray(times, float)
        forces = np.zeros((times.size, self.n))
        rates = np.zeros((times.size, self.n))
        forces[:, self.index] = np.interp(times, self.times, self.values)
        inside = (times >= self.times[0]) & (times <= self.times[-1])
        rates[inside, self.index] = np.interp(times[inside], self.times, self.slopes)
        return forces, rates


def _grid(duration, dt):
    return np.arange(0.0, duration + 0.5 * dt, dt)


def step_steer(a_ss=4.0, start=1.0, rise=0.15, duration=6.0, dt=1e-3, **kw):
    """
    Return a step steer: a_y ramps (1 - cos) from 0 to ``a_ss`` m/s^2 in ``rise`` s.

    ISO 7401 asks for the steering ramp within 0.15 s at a steady 4 m/s^2.
    """
    t = _grid(duration, dt)
    s = np.clip((t - start) / rise, 0.0, 1.0)
    return Profile(t, a_ss * 0.5 * (1.0 - np.cos(math.pi * s)), name='step_steer', **kw)


def sine_sweep(amplitude=2.0, f0=0.1, f1=3.0, duration=30.0, dt=1e-3, **kw):
    """
    Return a sine sweep of constant ``amplitude`` m/s^2, frequency f0 -> f1 Hz linearly.

    a_y = A sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T))) over T = ``duration`` s.
    """
    t = _grid(duration, dt)
    phase = 2.0 * math.pi * (f0 * t + (f1 - f0) * t * t / (2.0 * duration))
    return Profile(t, amplitude * np.sin(phase), name='sine_sweep', **kw)


def _quintic(s):
    s = np.clip(s, 0.0, 1.0)
    return s ** 3 * (10.0 - 15.0 * s + 6.0 * s * s)


def lane_change_path(width=1.8):
    """
    Return the lateral offset of the car's centre through the ISO 3888-2 track, y(x).

    Lane widths from the vehicle width w: lane 1 1.1 w + 0.25, the side lane w + 1, lane 5
    1.3 w + 0.25 (at least 3 m); the side lane starts 1 m beside lane 1, so its centre line
    is offset by d = (w1 + w3) / 2 + 1.  The path is two quintic (minimum-jerk) transitions
    that start inside the lane they leave and end inside the one they enter, as far as its
    half-width margin (w_lane - w) / 2 allows: where a driver turns in.  Returns
    (x, y, d) with x from 0 (lane 1's entry) to 61 m.
    """
    w1, w3, w5 = 1.1 * width + 0.25, width + 1.0, max(1.3 * width + 0.25, 3.0)
    d = 0.5 * (w1 + w3) + 1.0
    ends = np.cumsum(DLC_SECTIONS)
    x = np.linspace(0.0, ends[-1], 6101)

    def transition(gap_start, gap_end, margin_from, margin_to, rise):
        # a symmetric extension e into both lanes with y(gap_start) within margin_from:
        # quintic(s0) d = margin at s0 = e / (L + 2 e); solved for e by bisection
        length = gap_end - gap_start
        margin = min(margin_from, margin_to)
        lo, hi = 0.0, 20.0
        for _ in range(60):
            e = 0.5 * (lo + hi)
            if _quintic(e / (length + 2.0 * e)) * abs(rise) <= margin:
                lo = e
            else:
                hi = e
        return gap_start - lo, gap_end + lo

    a0, a1 = transition(ends[0], ends[1], 0.5 * (w1 - width), 0.5 * (w3 - width), d)
    b0, b1 = transition(ends[2], ends[3], 0.5 * (w3 - width), 0.5 * (w5 - width), d)
    y = d * _quintic((x - a0) / (a1 - a0)) - d * _quintic((x - b0) / (b1 - b0))
    return x, y, d


def double_lane_change(speed_kmh=60.0, width=1.8, mu=0.9, driver_lag=0.2, lead_in=1.0,
                       run_out=3.0, dt=1e-3, **kw):
    """
    Return the ISO 3888-2 double lane change at ``speed_kmh`` as a_y(t), m/s^2.

    a_y = v^2 kappa(x = v t) along :func:`lane_change_path`, limited smoothly to the grip
    ``mu`` g (a_lim tanh(a / a_lim): the path's demand exceeds what tires give at speed,
    1.1 g at 60 km/h and 2 g at 80 km/h for a 1.8 m wide car), then passed through the
    driver's first-order lag of ``driver_lag`` s.  ``lead_in`` and ``run_out`` s of straight
    driving before and after the 61 m.
    """
    v = speed_kmh / 3.6
    x_path, y_path, _ = lane_change_path(width)
    t = _grid(lead_in + x_path[-1] / v + run_out, dt)
    dy = np.gradient(y_path, x_path)
    d2y = np.gradient(dy, x_path)
    kappa = d2y / (1.0 + dy * dy) ** 1.5
    demand = v * v * np.interp(v * (t - lead_in), x_path, kappa, left=0.0, right=0.0)
    a_lim = mu * G
    limited = a_lim * np.tanh(demand / a_lim)
    alpha = dt / (driver_lag + dt)          # backward-Euler first-order lag, from rest
    smooth = scipy.signal.lfilter([alpha], [1.0, alpha - 1.0], limited)
    return Profile(t, smooth, name=f'double_lane_change_{speed_kmh:g}', **kw)


MANOEUVRES = {'step_steer': step_steer, 'sine_sweep': sine_sweep,
              'double_lane_change': double_lane_change}


def manoeuvre(kind, **params):
    """Return the manoeuvre ``kind`` (a key of :data:`MANOEUVRES`) built with ``params``."""
    if kind not in MANOEUVRES:
        raise ValueError(f'unknown manoeuvre {kind!r}: expected one of {sorted(MANOEUVRES)}')
    return MANOEUVRES[kind](**params)
