# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Force laws: the harmonic force of eq. 62, its rate and its tabulation."""

import numpy as np
from polode_ros.simulation.excitation import ConstantForce, SineForce


def test_sine_force_rate_is_its_derivative_and_samples_agree():
    f = SineForce(2, 1, 2000.0, 0.7, phase=0.3)
    t = np.linspace(0.0, 3.0, 31)
    h = 1e-6
    for tk in t:
        assert f(tk)[0] == 0.0
        assert np.isclose(f(tk)[1], 2000.0 * np.sin(2 * np.pi * 0.7 * tk + 0.3))
        assert np.isclose(f.rate(tk)[1], (f(tk + h)[1] - f(tk - h)[1]) / (2 * h), rtol=1e-6)
    forces, rates = f.sample(t)
    assert np.allclose(forces, [f(tk) for tk in t])
    assert np.allclose(rates, [f.rate(tk) for tk in t])
    assert np.array_equal(ConstantForce([3.0])(7.0), [3.0])
