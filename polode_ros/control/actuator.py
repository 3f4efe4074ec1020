# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
What a controller knows of its actuator: a first-order lag, and its compensation.

A damper behind a lag does not apply the commanded coefficient u at once: its applied
coefficient c follows tau c_dot = u - c (the ``lagged_damper`` element; an MR damper's coil
current does the same, and its driver, :mod:`polode_ros.control.mr_driver`, compensates in
current).  Over one control period T with u held,

    c(t + T) = u + (c(t) - u) d,   d = exp(-T / tau).

:class:`ActuatorLag` keeps the controller's estimate of c -- from its own commands through
this law, or the measured (plant's applied, driver's expected) damping when it is given --
and, with ``compensate``, turns the damping a controller wants into the command that lands
c on it at the period's end (a prediction over the lag, inverted):

    u = (c_wanted - c d) / (1 - d),   clipped to [u_min, u_max].

Without ``compensate`` the wanted damping is commanded as it is.  Either way the estimate of
c is the damping the controller linearizes about (:meth:`Controller.u_lin`), rather than
its last command.
"""

import math

import numpy as np

from polode_ros.errors import ConfigError


class ActuatorLag:
    """
    A first-order actuator lag as a controller models it (see the module docstring).

    Parameters
    ----------
    time_constant : float
        tau, s (> 0).
    period : float
        The control period T, s (> 0).
    u_min, u_max : array_like
        The command's bounds per damper, N s/m.
    compensate : bool
        Command what lands the applied damping on the wanted one at the period's end.

    """

    def __init__(self, time_constant, period, u_min, u_max, compensate=True):
        if not (np.isfinite(time_constant) and time_constant > 0):
            raise ConfigError('controller', 'actuator.time_constant', 'must be positive')
        if not (np.isfinite(period) and period > 0):
            raise ConfigError('controller', 'actuator.period', 'must be positive')
        self.time_constant = float(time_constant)
        self.period = float(period)
        self.decay = math.exp(-self.period / self.time_constant)
        self.u_min = np.array(u_min, float)
        self.u_max = np.array(u_max, float)
        self.compensate = bool(compensate)
        self.applied = None           # set by reset (the controller's, with its pre-damping)
        self.measured = None

    def reset(self, c0):
        """Start the estimate at the applied damping ``c0`` (N s/m)."""
        self.applied = np.array(c0, float)
        self.measured = None

    def measure(self, c):
        """Take a measured applied damping for the next decision (it replaces the estimate)."""
        c = np.asarray(c, float)
        if c.shape == self.u_min.shape and np.all(np.isfinite(c)):
            self.measured = np.clip(c, self.u_min, self.u_max)

    def current(self):
        """Return the applied damping now: the measured one if given, else the estimate."""
        return self.measured if self.measured is not None else self.applied

    def command(self, wanted, compensate=True):
        """
        Return the command for the ``wanted`` damping and advance the estimate one period.

        Compensated (``self.compensate`` and ``compensate``): (c_wanted - c d) / (1 - d)
        clipped to the bounds; else c_wanted.
        """
        c = self.current()
        wanted = np.asarray(wanted, float)
        if self.compensate and compensate:
            u = np.clip((wanted - c * self.decay) / (1.0 - self.decay), self.u_min, self.u_max)
        else:
            u = wanted.copy()
        self.applied = u + (c - u) * self.decay
        self.measured = None
        return u
