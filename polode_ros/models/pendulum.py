# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The reference mechanism of the paper's §3 (Fig. 6): the body fixed to a pendulum about P.

The rigid body (mass m, inertia J_G about G) is fixed to a massless rod of length l hinged at
the ground point P, so it rotates about P: G = P + l (sin theta, -cos theta), phi = theta.
It is driven by the same load as the controlled body, a force of constant magnitude F at G
directed towards the origin (Fig. 7), whose moment about P is -F l (P x e_G) / |x_G|:

    (J_G + m l^2) theta_ddot = F (x_G - P) x (-x_G / |x_G|)

The target state of eq. 40, x_r = [x_G, y_G, phi, x_G_dot, y_G_dot, phi_dot] (the package
orders the coordinates before their rates), and its rate xdot_r are this motion; the target
instant centre is P.
"""

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp


@dataclass(frozen=True)
class PendulumParams:
    """Data of the reference pendulum (SI units)."""

    mass: float
    inertia: float          # J_G about G
    length: float           # l, |G - P|
    pivot: tuple            # P
    force: float            # F, magnitude of the pull towards the origin
    theta0: float = 0.0     # initial angle from the downward vertical through P, rad
    omega0: float = 0.0     # initial rate, rad/s


def pendulum_rhs(t, y, params):
    """
    Right-hand side of the pendulum's equation of motion, y = [theta, theta_dot].

    Parameters
    ----------
    t : float
        Time, s (the system is autonomous).
    y : array_like, shape (2,)
        Angle and rate.
    params : PendulumParams
        The pendulum.

    Returns
    -------
    ndarray, shape (2,)
        [theta_dot, theta_ddot].

    """
    theta, rate = y
    return np.array([rate, pendulum_torque(theta, params)
                     / (params.inertia + params.mass * params.length ** 2)])


def pendulum_torque(theta, params):
    """Moment about P of the pull towards the origin at G, N m."""
    px, py = params.pivot
    rx, ry = params.length * np.sin(theta), -params.length * np.cos(theta)   # G - P
    gx, gy = px + rx, py + ry
    dist = np.hypot(gx, gy)
    return params.force * (rx * (-gy) - ry * (-gx)) / dist


def body_state(theta, rate, accel, params):
    """
    Body coordinates, rates and their derivatives for the pendulum at (theta, rate, accel).

    Returns
    -------
    x_r : ndarray, shape (..., 6)
        [x_G, y_G, phi, x_G_dot, y_G_dot, phi_dot] (eq. 40).
    xdot_r : ndarray, shape (..., 6)
        Its time derivative.

    """
    px, py = params.pivot
    ell = params.length
    s, c = np.sin(theta), np.cos(theta)
    x_r = np.stack([px + ell * s, py - ell * c, theta, ell * c * rate, ell * s * rate, rate],
                   axis=-1)
    xdot_r = np.stack([ell * c * rate, ell * s * rate, rate,
                       ell * (c * accel - s * rate ** 2), ell * (s * accel + c * rate ** 2),
                       accel], axis=-1)
    return x_r, xdot_r


class PendulumReference:
    """
    Target x_r(t) and xdot_r(t) from the pendulum's own motion (eq. 40), for the controller.

    Parameters
    ----------
    params : PendulumParams
        The pendulum and its initial state.
    duration : float
        T-bar, s: the motion is solved once on [0, duration] (DOP853, rtol 1e-11) and read
        from its dense output; past the end it is extended by the last state's solution.

    """

    moving = True       # the target moves: u_r = -Theta(x_r)^+ [Phi(x_r) + y - xdot_r] (A.4)

    def __init__(self, params, duration):
        self.params = params
        self.duration = float(duration)
        self.solution = solve_ivp(pendulum_rhs, (0.0, self.duration + 1.0),
                                  [params.theta0, params.omega0], args=(params,),
                                  method='DOP853', rtol=1e-11, atol=1e-12, dense_output=True)
        if not self.solution.success:
            raise ValueError(f'pendulum reference: {self.solution.message}')

    @property
    def instant_centre(self):
        """Return the target instant centre, the pivot P."""
        return np.asarray(self.params.pivot, float)

    def angle(self, t):
        """Return (theta, theta_dot, theta_ddot) at time(s) ``t``."""
        theta, rate = self.solution.sol(np.clip(t, 0.0, self.duration + 1.0))
        accel = pendulum_torque(theta, self.params) / (
            self.params.inertia + self.params.mass * self.params.length ** 2)
        return theta, rate, accel

    def states(self, t):
        """Return (x_r, xdot_r) at time(s) ``t``, shape (..., 6)."""
        return body_state(*self.angle(np.asarray(t, float)), self.params)

    def __call__(self, t, x):
        """Return (x_r, xdot_r) at ``t`` (the measured ``x`` is not used)."""
        return self.states(t)

    def energy(self, t):
        """Kinetic plus potential energy F |x_G| of the pendulum, J (constant)."""
        theta, rate, _ = self.angle(np.asarray(t, float))
        x_r, _ = body_state(theta, rate, 0.0 * rate, self.params)
        kinetic = 0.5 * (self.params.inertia + self.params.mass * self.params.length ** 2) \
            * rate ** 2
        return kinetic + self.params.force * np.hypot(x_r[..., 0], x_r[..., 1])
