# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""External excitations: the force magnitudes y(t) applied along the mechanism's forces."""

import math

import numpy as np


class SineForce:
    """
    F(t) = amplitude * sin(2 pi f t + phase) on one of the mechanism's forces.

    Parameters
    ----------
    n_forces : int
        Number of external forces of the mechanism.
    index : int
        Which of them is driven.
    amplitude : float
        N.
    frequency : float
        Hz.
    phase : float
        rad.

    """

    def __init__(self, n_forces, index, amplitude, frequency, phase=0.0):
        self.n = int(n_forces)
        self.index = int(index)
        self.amplitude = float(amplitude)
        self.frequency = float(frequency)
        self.phase = float(phase)
        self._w = 2.0 * math.pi * self.frequency

    def __call__(self, t):
        """Force magnitudes at time ``t``, shape (n_forces,)."""
        out = np.zeros(self.n)
        out[self.index] = self.amplitude * math.sin(self._w * t + self.phase)
        return out

    def rate(self, t):
        """Time derivative of :meth:`__call__`."""
        out = np.zeros(self.n)
        out[self.index] = self.amplitude * self._w * math.cos(self._w * t + self.phase)
        return out

    def sample(self, times):
        """Return forces and their rates at many times at once: two arrays (N, n_forces)."""
        times = np.asarray(times, float)
        forces = np.zeros((times.size, self.n))
        rates = np.zeros((times.size, self.n))
        arg = self._w * times + self.phase
        forces[:, self.index] = self.amplitude * np.sin(arg)
        rates[:, self.index] = self.amplitude * self._w * np.cos(arg)
        return forces, rates


class ConstantForce:
    """Constant force magnitudes (zero by default)."""

    def __init__(self, values):
        self.values = np.asarray(values, float)

    def __call__(self, t):
        """Force magnitudes at time ``t``."""
        return self.values

    def rate(self, t):
        """Zero."""
        return np.zeros_like(self.values)

    def sample(self, times):
        """Return forces and rates (zero) at many times: two arrays (N, n_forces)."""
        n = np.size(times)
        return np.tile(self.values, (n, 1)), np.zeros((n, self.values.size))


class Combined:
    """
    The sum of excitations of one input vector (forces, manoeuvre, road).

    Each part returns the whole vector (its own entries set, zeros elsewhere), as
    :class:`SineForce` and :class:`~polode_ros.simulation.manoeuvre.Profile` built with
    ``n_forces`` = the mechanism's ``n_inputs``, and
    :class:`~polode_ros.simulation.road.RoadInput`, do.
    """

    def __init__(self, *parts):
        if not parts:
            raise ValueError('Combined needs at least one excitation')
        self.parts = parts

    def __call__(self, t):
        """Return the inputs at time ``t``."""
        return sum(p(t) for p in self.parts)

    def rate(self, t):
        """Time derivative of :meth:`__call__`."""
        return sum(p.rate(t) for p in self.parts)

    def sample(self, times):
        """Return inputs and rates at many times: two arrays (N, n)."""
        values, rates = zip(*(p.sample(times) for p in self.parts))
        return sum(values), sum(rates)
