# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A 3D body as the controllers see a mechanism; the same successive LQR drives it."""

from hypothesis import given, settings, strategies as st
import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.mechanics.spatial import attitude, spatial_dynamics as dyn
from polode_ros.mechanics.spatial.spatial_mechanism import rate_map, rotation_vector
from polode_ros.mechanics.spatial.spatial_mechanism import SpatialMechanism
from polode_ros.models import load_body3d
import pytest

vec = st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3)


@settings(max_examples=50, deadline=None)
@given(vec, vec)
def test_the_rotation_vector_round_trips_and_its_rate_is_j_r_inverse_omega(v, w):
    v, w = np.asarray(v), np.asarray(w)
    q = attitude.exp_map(v)
    assert np.allclose(rotation_vector(q), v, atol=1e-10)
    h = 1e-6
    plus = rotation_vector(attitude.product(q, attitude.exp_map(h * w)))
    minus = rotation_vector(attitude.product(q, attitude.exp_map(-h * w)))
    assert np.allclose((plus - minus) / (2 * h), rate_map(v) @ w, atol=1e-7)


def test_the_minimal_state_moves_as_the_engines_state():
    m = load_body3d('spatial_car_body_8')
    mech = SpatialMechanism(m)
    d = mech.dynamics()
    xf = dyn.initial_state(m)
    xf[10:13] = [0.3, 0.15, 0.05]
    xf[7:10] = [0.02, -0.01, 0.03]
    u = m.u_nominal
    _, xs, _ = dyn.simulate(m, xf, 0.01, 1e-4, u=u)
    xm = mech.minimal_state(xs[50])
    rate = (mech.minimal_state(xs[51]) - mech.minimal_state(xs[49])) / 2e-4
    assert np.allclose(d.f(xm, u), rate, rtol=1e-5, atol=1e-7)
    ev = d.evaluate(xm)
    assert ev.damper_grad_r.shape == (1, 8, 6) and ev.mass_r.shape == (1, 6, 6)
    assert np.allclose(np.einsum('bjn,bn->bj', ev.damper_grad_r, ev.qdot), ev.ldot)
    assert mech.state_names()[:6] == ['x_G', 'y_G', 'z_G', 'phi', 'theta', 'psi']


def test_a_body_with_rigid_links_is_not_driven():
    with pytest.raises(ValueError, match='rigid links'):
        SpatialMechanism(load_body3d('spatial_elemental_planar'))


def test_the_successive_lqr_drives_the_car_body_and_damps_roll_and_pitch_together():
    m = load_body3d('spatial_car_body_8')
    mech = SpatialMechanism(m)
    ctl = build_controller(mech, {'type': 'lqr', 'q_weights': {
        'phi': 1e4, 'theta': 1e4, 'phi_dot': 400.0, 'theta_dot': 400.0}, 'r_weight': 1.0})
    x0 = dyn.initial_state(m)
    x0[10:13] = [0.3, 0.15, 0.0]            # rolling and pitching together
    held = {'t': -1.0, 'u': m.u_nominal}

    def policy(t, xf):
        if t - held['t'] >= 0.005 - 1e-12:
            held['t'] = t
            held['u'] = ctl.step(t, mech.minimal_state(xf), np.zeros(0)).u
        return held['u']
    _, xs, us = dyn.simulate(m, x0, 2.0, 1e-3, policy=policy)
    _, xp, _ = dyn.simulate(m, x0, 2.0, 1e-3, u=m.u_max)           # passive max
    rms = [np.sqrt(np.mean(np.array([mech.minimal_state(x)[3:5] for x in run]) ** 2, 0))
           for run in (xs, xp)]
    assert np.all(us >= m.u_min) and np.all(us <= m.u_max) and np.all(np.isfinite(us))
    assert np.all(rms[0] < rms[1]), rms        # roll and pitch below passive max
