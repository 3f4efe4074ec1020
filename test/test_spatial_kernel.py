# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The 3D engine's compiled pieces: a link's w_j (eq. 31) and the compiled RK4 loop."""

from hypothesis import given, settings, strategies as st
import numpy as np
from polode_ros.mechanics.spatial import attitude, spatial_dynamics as dyn, spatial_kernel
from polode_ros.models import load_body3d

vec = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)


@settings(max_examples=60, deadline=None)
@given(vec, vec, vec, vec, vec)
def test_w_is_the_gradient_of_the_length_and_s_dot_its_rate(rho, att, x_g, v_g, omega):
    rho, x_g, v_g, omega = (np.asarray(v, float) for v in (rho, x_g, v_g, omega))
    anchor = np.array([3.0, -2.0, -4.0])
    q = attitude.exp_map(att)
    r = attitude.matrix(q)
    w = np.zeros(6)
    s, s_dot, extra = spatial_kernel.link(rho, anchor, r, x_g, v_g, omega, w)
    p = x_g + r @ rho
    assert np.isclose(s, np.linalg.norm(p - anchor), rtol=1e-14)
    # the length along the motion, by a central step of the pose: s_dot and s_ddot's rest
    h = 1e-5

    def length(dt):
        rr = attitude.matrix(attitude.product(q, attitude.exp_map(dt * omega)))
        return np.linalg.norm(x_g + dt * v_g + rr @ rho - anchor)
    assert np.isclose((length(h) - length(-h)) / (2 * h), s_dot, rtol=1e-7, atol=1e-9)
    assert np.isclose(w @ np.concatenate([v_g, omega]), s_dot, rtol=1e-12, atol=1e-14)
    # s_ddot at nu_dot = 0 is the rest: a second difference, whose step balances its
    # truncation (h^2 / 12 s'''') against round-off (eps s / h^2), both under 1e-6 here
    h2 = 1e-3
    s_ddot = (length(h2) - 2 * length(0.0) + length(-h2)) / h2 ** 2
    assert np.isclose(s_ddot, extra, rtol=1e-5, atol=1e-6)


def test_the_compiled_run_equals_step_by_step_rk4():
    m = load_body3d('spatial_hexapod')
    x = dyn.initial_state(m)
    x[7:13] = [0.1, -0.05, 0.02, 0.3, -0.2, 0.1]
    _, xs, _ = dyn.simulate(m, x, 0.2, 1e-3)
    step = dyn.project(m, x)
    for k in range(200):
        step = dyn.step_rk4(m, step, m.u_nominal, k * 1e-3, 1e-3)
    assert np.max(np.abs(step - xs[-1])) < 1e-14
