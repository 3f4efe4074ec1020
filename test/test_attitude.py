# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Attitude on SO(3): quaternions, rotation matrices, Euler angles for output."""

from hypothesis import given, settings, strategies as st
import numpy as np
from polode_ros.mechanics.spatial import attitude

angles = st.floats(-3.0, 3.0)


@settings(max_examples=60, deadline=None)
@given(angles, st.floats(-1.4, 1.4), angles)
def test_euler_round_trip_and_the_matrix_is_a_rotation(phi, theta, psi):
    q = attitude.from_euler(phi, theta, psi)
    r = attitude.matrix(q)
    assert np.allclose(r @ r.T, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(r), 1.0)
    rx = np.array([[1, 0, 0], [0, np.cos(phi), -np.sin(phi)], [0, np.sin(phi), np.cos(phi)]])
    ry = np.array([[np.cos(theta), 0, np.sin(theta)], [0, 1, 0],
                   [-np.sin(theta), 0, np.cos(theta)]])
    rz = np.array([[np.cos(psi), -np.sin(psi), 0], [np.sin(psi), np.cos(psi), 0], [0, 0, 1]])
    assert np.allclose(r, rz @ ry @ rx, atol=1e-12)
    assert np.allclose(attitude.euler(q), (phi, theta, psi), atol=1e-9)


@settings(deadline=None)      # the first example loads (or compiles) the kernels
@given(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3),
       st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3))
def test_the_product_composes_rotations_and_the_rate_is_the_derivative(a, w):
    qa, qw = attitude.exp_map(a), attitude.exp_map(w)
    assert np.allclose(attitude.matrix(attitude.product(qa, qw)),
                       attitude.matrix(qa) @ attitude.matrix(qw), atol=1e-12)
    # d/dt R = R [omega]x for omega in body axes: the quaternion rate, by a central step
    h = 1e-6
    omega = np.asarray(w)
    plus = attitude.product(qa, attitude.exp_map(h * omega))
    minus = attitude.product(qa, attitude.exp_map(-h * omega))
    assert np.allclose((plus - minus) / (2 * h), attitude.rate(qa, omega), atol=1e-8)
