# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A target for the screw axis: the body swinging about a fixed axis (§3's pendulum, in 3D).

The target motion is a rotation by alpha(t) = A sin(2 pi f t) about the fixed line
through P with unit direction e: roll and pitch together when e lies between the body's
x and y axes.  Its instant screw axis is that line, with no pitch, at every instant: a
controller that tracks the target state drives the body's axode onto it.  In the minimal
coordinates of :mod:`.spatial_mechanism`,

    R_r = exp(alpha [e]x),  x_G,r = P + R_r (G_0 - P),  rotvec_r = alpha e,
    v_G,r = alpha_dot e x (x_G,r - P),  omega_r = alpha_dot e (body = world: R_r e = e).
"""

import numpy as np
from polode_ros.mechanics.spatial import attitude


class AxisReference:
    """
    Target (x_r, xdot_r) of a swing about a fixed axis, for the successive LQR.

    Parameters
    ----------
    x_g0 : array_like
        G in the reference pose.
    point, direction : array_like
        A point P of the target axis and its direction (normalized here).
    amplitude : float
        A, rad.
    frequency_hz : float
        f, Hz.
    n_states : int
        Length of the minimal state (12 plus the internal states, held as measured).

    """

    moving = True       # the target moves: u_r = -Theta(x_r)^+ [Phi(x_r) - xdot_r] (A.4)

    def __init__(self, x_g0, point, direction, amplitude, frequency_hz, n_states):
        self.x_g0 = np.asarray(x_g0, float)
        self.point = np.asarray(point, float)
        e = np.asarray(direction, float)
        self.direction = e / np.linalg.norm(e)
        self.amplitude = float(amplitude)
        self.omega = 2.0 * np.pi * float(frequency_hz)
        self.n_states = int(n_states)

    def angle(self, t):
        """Return (alpha, alpha_dot, alpha_ddot) at time t."""
        a, w = self.amplitude, self.omega
        return a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)

    def __call__(self, t, x):
        """Return (x_r, xdot_r) at t; the internal states follow the measurement."""
        alpha, rate, accel = self.angle(t)
        e = self.direction
        r = attitude.matrix(attitude.exp_map(alpha * e))
        arm = r @ (self.x_g0 - self.point)
        v_g = rate * np.cross(e, arm)
        a_g = accel * np.cross(e, arm) + rate * np.cross(e, v_g)
        x_r = np.zeros(self.n_states)
        xdot_r = np.zeros(self.n_states)
        x_r[0:3] = self.point + arm
        x_r[3:6] = alpha * e
        x_r[6:9] = v_g
        x_r[9:12] = rate * e
        x_r[12:] = x[12:]
        xdot_r[0:3] = v_g
        xdot_r[3:6] = rate * e
        xdot_r[6:9] = a_g
        xdot_r[9:12] = accel * e
        return x_r, xdot_r
