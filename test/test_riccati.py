# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Riccati layer against python-control on linear plants; signs of the costate."""

from conftest import rng
import control
import numpy as np
from polode_ros.control import riccati
import pytest
from scipy.integrate import solve_ivp


def _plant(seed, nx=6, nu=3):
    g = rng(seed)
    a = g.standard_normal((nx, nx))
    b = g.standard_normal((nx, nu))
    q = np.diag(g.uniform(0.5, 5.0, nx))
    r = np.diag(g.uniform(0.5, 2.0, nu))
    return a, b, q, r


@pytest.mark.parametrize('seed', range(5))
def test_steady_state_gains_equal_python_control_lqr(seed):
    a, b, q, r = _plant(seed)
    k_ref, s_ref, _ = control.lqr(a, b, q, r)
    s = riccati.care(a, b, q, r)
    k = np.linalg.solve(r, b.T @ s)
    assert np.max(np.abs(k - k_ref)) <= 1e-8 * np.max(np.abs(k_ref))
    s_warm, path = riccati.care_warm(a, b, q, r, s_ref * 1.3)
    assert path != 'scipy'
    assert np.max(np.abs(s_warm - s_ref)) <= 1e-8 * np.max(np.abs(s_ref))


def test_destabilizing_warm_start_still_gives_the_stabilizing_solution():
    """From a start that does not stabilize, the sign function (not scipy) recovers."""
    a, b, q, r = _plant(7)
    s_bad = -10.0 * np.eye(6)
    s, path = riccati.care_warm(a, b, q, r, s_bad)
    assert path != 'scipy'
    assert np.allclose(s, control.lqr(a, b, q, r)[1], rtol=1e-8, atol=1e-10)
    _, path = riccati.warm_solve(a, b, q, np.linalg.inv(r), s_bad, 1.0, 1e-11, 15, True)
    assert path == 1
    closed = a - b @ np.linalg.solve(r, b.T @ s)
    assert np.max(np.linalg.eigvals(closed).real) < 0


@pytest.mark.parametrize('seed', range(10))
def test_sign_function_equals_scipy(seed):
    a, b, q, r = _plant(20 + seed)
    s, ok = riccati.sign_function_care(a, b, q, np.linalg.inv(r), 1e-10, 60)
    assert ok
    s_ref = riccati.care(a, b, q, r)
    assert np.max(np.abs(s - s_ref)) <= 1e-7 * np.max(np.abs(s_ref))


def test_finite_horizon_converges_to_the_steady_state():
    """S(0) -> the CARE solution as T_h grows, at the rate of the slowest closed-loop mode."""
    a, b, q, r = _plant(3)
    ybar = rng(9).standard_normal(6)
    r_inv = np.linalg.inv(r)
    s_inf = riccati.care(a, b, q, r)
    p_inf = riccati.steady_costate(a, b, r_inv, s_inf, ybar)
    errors = []
    for horizon in (0.25, 1.0, 4.0, 16.0, 64.0):
        s, p = riccati.finite_horizon(a, b, q, r_inv, ybar, horizon)
        errors.append(np.max(np.abs(s - s_inf)) / np.max(np.abs(s_inf)))
    assert all(e2 < e1 for e1, e2 in zip(errors, errors[1:]))
    assert errors[-1] < 1e-8
    _, p = riccati.finite_horizon(a, b, q, r_inv, ybar, 64.0)
    assert np.allclose(p, p_inf, rtol=1e-7, atol=1e-9)


def test_finite_horizon_matches_backward_integration():
    """The Hamiltonian segments equal a direct backward integration of (A.14)."""
    a, b, q, r = _plant(4, nx=3, nu=2)
    ybar = np.array([0.3, -0.2, 0.5])
    r_inv = np.linalg.inv(r)
    g = b @ r_inv @ b.T
    horizon = 0.7

    def rhs(tau, z):
        s = z[:9].reshape(3, 3)
        p = z[9:]
        ds = a.T @ s + s @ a - s @ g @ s + q                 # dS/dtau = -dS/dt
        dp = (a - g @ s).T @ p + s @ ybar
        return np.concatenate([ds.ravel(), dp])
    sol = solve_ivp(rhs, (0.0, horizon), np.zeros(12), rtol=1e-12, atol=1e-14)
    s_ref, p_ref = sol.y[:9, -1].reshape(3, 3), sol.y[9:, -1]
    s, p = riccati.finite_horizon(a, b, q, r_inv, ybar, horizon)
    assert np.allclose(s, s_ref, rtol=1e-8, atol=1e-10)
    assert np.allclose(p, p_ref, rtol=1e-8, atol=1e-10)


def test_costate_sign_drives_the_plant_to_the_best_equilibrium():
    """
    Feedback u = -R^-1 B^T (S x + p) settles x' = A x + B u + ybar at the least cost.

    With the signs of DESIGN §6 the closed loop's equilibrium is the minimizer of
    x^T Q x + u^T R u subject to A x + B u + ybar = 0 (a KKT solve, independent of the
    Riccati code); the paper's printed signs would not get there.
    """
    a, b, q, r = _plant(11, nx=4, nu=2)
    a = a - 3.0 * np.eye(4)                       # a stable plant: the equilibrium exists
    ybar = np.array([1.0, -0.5, 0.25, 2.0])
    r_inv = np.linalg.inv(r)
    s = riccati.care(a, b, q, r)
    p = riccati.steady_costate(a, b, r_inv, s, ybar)
    k = r_inv @ b.T @ s
    x_ss = np.linalg.solve(a - b @ k, -(ybar - b @ r_inv @ b.T @ p))
    u_ss = -k @ x_ss - r_inv @ b.T @ p
    kkt = np.block([[q, np.zeros((4, 2)), a.T], [np.zeros((2, 4)), r, b.T],
                    [a, b, np.zeros((4, 4))]])
    sol = np.linalg.solve(kkt, np.concatenate([np.zeros(6), -ybar]))
    assert np.allclose(x_ss, sol[:4], rtol=1e-9, atol=1e-12)
    assert np.allclose(u_ss, sol[4:6], rtol=1e-9, atol=1e-12)
