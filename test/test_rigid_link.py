# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The rigid-link constraint (eq. 42) and its velocity term."""

import numpy as np
from polode_ros.mechanics.elements import rigid_link


def test_residual_and_velocity_term_are_the_derivatives_of_gamma():
    g = np.random.default_rng(2)
    for _ in range(20):
        d, v, a = g.normal(size=2), g.normal(size=2), g.normal(size=2)
        length = 0.5
        gam = rigid_link.residual(d[0], d[1], length)
        assert np.isclose(gam, d @ d - length ** 2)
        # along d(t) = d + v t + a t^2 / 2: Gamma'' = 2 (|v|^2 + d . a)
        h = 1e-4

        def gamma(t):
            dt = d + v * t + 0.5 * a * t * t
            return rigid_link.residual(dt[0], dt[1], length)
        second = (gamma(h) - 2 * gamma(0.0) + gamma(-h)) / (h * h)
        assert np.isclose(rigid_link.velocity_term(d[0], d[1], v[0], v[1], a[0], a[1]),
                          second, rtol=1e-5)
    assert rigid_link.residual_metres(2 * 0.5 * 1e-6, 0.5) == 1e-6
