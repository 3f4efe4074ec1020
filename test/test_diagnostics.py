# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Diagnostics against independent constructions: rigid rotation, point masses, oscillator."""

from conftest import rng
import numpy as np
from polode_ros.mechanics import diagnostics as diag
import pytest


def test_instant_centre_of_a_rigid_rotation_is_its_pivot():
    g = rng(5)
    for _ in range(50):
        pivot = g.uniform(-3, 3, 2)
        x_g = g.uniform(-3, 3, 2)
        omega = g.choice([-1, 1]) * g.uniform(0.01, 10)
        r = x_g - pivot
        v_g = omega * np.array([-r[1], r[0]])        # v = omega x r
        point, valid = diag.dynamic_instant_centre(x_g, v_g, omega)
        assert valid
        assert np.allclose(point, pivot, atol=1e-12 * max(1.0, np.abs(r).max()))


def test_instant_centre_undefined_for_translation_never_nan():
    point, valid = diag.dynamic_instant_centre([[1.0, 2.0], [0.0, 0.0]],
                                               [[3.0, 0.0], [np.nan, 0.0]], [0.0, 1.0])
    assert not valid.any()
    assert np.all(np.isfinite(point))


def _lamina_points(a, b, m, n=120):
    """Model a rectangle a x b of mass m as n x n point masses centred at the origin."""
    xs = (np.arange(n) + 0.5) / n * a - a / 2
    ys = (np.arange(n) + 0.5) / n * b - b / 2
    px, py = np.meshgrid(xs, ys)
    return np.stack([px.ravel(), py.ravel()], axis=1), np.full(n * n, m / (n * n))


def test_equivalent_inertia_equals_direct_summation():
    """Eq. 2 against the inertia tensor of point masses summed about the instant centre."""
    a, b, m = 0.75, 0.5, 1.0
    pts, w = _lamina_points(a, b, m)
    j_g = np.diag([m * b * b / 12, m * a * a / 12, m * (a * a + b * b) / 12])
    g = rng(6)
    for _ in range(5):
        angle = g.uniform(-np.pi, np.pi)
        x_g = g.uniform(-1, 1, 2)
        x_ic = g.uniform(-2, 2, 2)
        c, s = np.cos(angle), np.sin(angle)
        world = pts @ np.array([[c, -s], [s, c]]).T + x_g
        rel = np.zeros((len(w), 3))
        rel[:, :2] = world - x_ic
        direct = np.einsum('k,kij->ij', w, np.einsum('ki,ki->k', rel, rel)[:, None, None]
                           * np.eye(3) - rel[:, :, None] * rel[:, None, :])
        j_eq = diag.equivalent_inertia(m, j_g, angle, x_ic, x_g)
        assert np.allclose(j_eq, direct, rtol=2e-4, atol=1e-6)
        assert j_eq[2, 2] == pytest.approx(j_g[2, 2] + m * np.sum((x_ic - x_g) ** 2))


def test_modes_of_a_damped_oscillator():
    m, k, c = 2.0, 800.0, 12.0
    a_mat = np.array([[0.0, 1.0], [-k / m, -c / m]])
    res = diag.modes(a_mat, roll_index=0)
    wn = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    i = res.roll()
    assert res.damping_ratio[i] == pytest.approx(zeta, rel=1e-12)
    assert res.frequency_hz[i] == pytest.approx(wn * np.sqrt(1 - zeta ** 2) / (2 * np.pi),
                                                rel=1e-12)
    assert res.natural_hz[i] == pytest.approx(wn / (2 * np.pi), rel=1e-12)


def test_overdamped_modes_have_no_frequency():
    res = diag.modes(np.array([[0.0, 1.0], [-1.0, -10.0]]), roll_index=0)
    assert np.all(res.frequency_hz == 0.0) and res.roll() is None
