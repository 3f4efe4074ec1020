# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The compiled kernel: its small solve, its complex-step paths, its run and its report."""

import numpy as np
from polode_ros.mechanics import kernel
from polode_ros.mechanics.dynamics import Dynamics
from polode_ros.simulation.integrator import GAMMA, STIFF
import pytest


def test_small_solve_equals_lapack_in_real_and_complex():
    g = np.random.default_rng(1)
    for m in (1, 2, 4, 8):
        a = g.normal(size=(m, m)) + m * np.eye(m)
        b = g.normal(size=(m, 3))
        assert np.allclose(kernel.solve(a, b), np.linalg.solve(a, b), rtol=1e-12)
        ac = a + 1j * g.normal(size=(m, m)) * 1e-3
        assert np.allclose(kernel.solve(ac, b.astype(complex)), np.linalg.solve(ac, b))
    with pytest.raises(ZeroDivisionError):      # numba's Python error model: it says so
        kernel.solve(np.zeros((2, 2)), np.ones((2, 1)))


def test_stroke_hessian_equals_a_difference_of_gradients(mdss):
    dyn = Dynamics(mdss)
    x = dyn.initial_state()
    x[:3] += [0.01, -0.005, 0.02]
    x[3:] = [0.2, -0.1, 0.3]
    ev = dyn.evaluate(x, np.zeros(1))
    hv = kernel.stroke_hessian_along(mdss.model, x, dyn.qd_last, 1e-30)
    eps = 1e-6
    xp, xm = x.copy(), x.copy()
    xp[:3] += eps * x[3:]
    xm[:3] -= eps * x[3:]
    gp = Dynamics(mdss).evaluate(xp, np.zeros(1)).element_grad_r[0]
    gm = Dynamics(mdss).evaluate(xm, np.zeros(1)).element_grad_r[0]
    assert np.allclose(hv, (gp - gm) / (2 * eps), rtol=1e-6, atol=1e-9)
    assert ev.element_grad_r.shape == (1, len(mdss.elements), mdss.ni)


def test_a_run_stops_at_the_first_step_outside_the_limits(dass):
    dyn = Dynamics(dass)
    x = dyn.initial_state()
    x[1] = 5.0                                   # 5 rad/s of roll: out of range in 0.1 s
    forces = np.zeros((201, 1))
    xs, qds, failed = kernel.ros2_run(dass.model, x, np.full(2, 1000.0), forces,
                                      np.zeros((200, 1)), 1e-3, GAMMA, dyn.qd_last,
                                      dyn.tol, STIFF, dass.q_lo, dass.q_hi)
    assert 0 < failed < 200 and xs.shape[0] == failed + 1
    assert np.all(np.abs(xs[:, 0]) <= dass.q_hi[dass.ind[0]])


def test_report_gives_each_element_its_law(dass):
    dyn = Dynamics(dass)
    x = dyn.initial_state()
    x[:2] = [0.02, 0.3]
    ev = dyn.evaluate(x, np.zeros(1))
    u = np.array([2000.0, 30000.0])
    lens, rates, tension, energy, diss, gravity, speed = kernel.report_one(
        dass.model, ev.q[0], ev.qdot[0], u, x, np.zeros(1))
    for j, d in enumerate(dass.dampers):
        e = dass.elements.index(d)
        assert np.isclose(tension[e], u[j] * rates[e])
        assert np.isclose(diss[e], u[j] * rates[e] ** 2)
    assert np.allclose(rates[dass.model.uel], ev.ldot[0])
    assert np.isfinite(gravity) and speed.shape == (1,)
