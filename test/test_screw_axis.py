# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The screw axis (eq. 1 in 3D) and the equivalent inertia tensor (eq. 2, full tensor)."""

from hypothesis import given, settings, strategies as st
import numpy as np
from polode_ros.mechanics.spatial import attitude
from polode_ros.mechanics.spatial.screw_axis import screw_axis

vec = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)


def _state(x_g, q, v_g, omega_world):
    r = attitude.matrix(q)
    return np.concatenate([x_g, q, v_g, r.T @ omega_world])


@settings(max_examples=50, deadline=None)
@given(vec, vec, vec, st.floats(0.3, 3.0), st.floats(-0.5, 0.5))
def test_a_screw_motion_about_a_known_axis_is_found_with_its_pitch(point, axis, att, rate,
                                                                   pitch):
    e = np.asarray(axis) + np.array([0.0, 0.0, 2.0])
    e /= np.linalg.norm(e)
    x_g = np.array([0.3, -0.2, 1.0])
    a = np.asarray(point)                    # a point of the axis
    omega = rate * e
    # every body point moves as omega x (r - a) + pitch * omega
    v_g = np.cross(omega, x_g - a) + pitch * omega
    s = screw_axis(_state(x_g, attitude.exp_map(att), v_g, omega), 2.0, np.eye(3))
    d = x_g - a
    nearest = a + (d @ e) * e                # the axis point nearest G
    assert np.allclose(s['x_ic'], nearest, atol=1e-12)
    assert np.isclose(s['pitch'], pitch, atol=1e-12)
    assert np.allclose(s['direction'], e, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(0.1, 2.0), min_size=6, max_size=6), vec, vec, vec)
def test_the_equivalent_inertia_tensor_is_the_sum_over_point_masses(masses, att, w, v):
    # a body of six point masses, G at their centre: its tensor about x_IC by direct sum
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(6, 3))
    m = np.asarray(masses)
    pts -= (m[:, None] * pts).sum(0) / m.sum()
    j_body = sum(mi * ((p @ p) * np.eye(3) - np.outer(p, p)) for mi, p in zip(m, pts))
    q = attitude.exp_map(att)
    r = attitude.matrix(q)
    x_g = np.array([0.1, 0.2, 0.8])
    omega = np.asarray(w) + np.array([0.5, 0.0, 0.0])
    s = screw_axis(_state(x_g, q, np.asarray(v), omega), m.sum(), j_body)
    world = x_g + pts @ r.T
    direct = sum(mi * (((p - s['x_ic']) @ (p - s['x_ic'])) * np.eye(3)
                       - np.outer(p - s['x_ic'], p - s['x_ic'])) for mi, p in zip(m, world))
    assert np.allclose(s['j_eq'], direct, rtol=1e-10, atol=1e-12)
    e = s['direction']
    dist2 = [np.sum((p - s['x_ic']) ** 2) - ((p - s['x_ic']) @ e) ** 2 for p in world]
    assert np.isclose(s['j_axis'], float(m @ dist2), rtol=1e-10)


def test_a_body_at_rest_has_no_axis():
    s = screw_axis(np.concatenate([np.zeros(3), [1.0, 0, 0, 0], np.zeros(6)]), 1.0,
                   np.eye(3))
    assert np.all(np.isnan(s['x_ic'])) and np.isnan(s['j_axis'])
