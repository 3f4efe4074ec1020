# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The jump check of a state against the last one."""

from hypothesis import given, settings, strategies as st
import numpy as np
from polode_ros.inputs.plausibility import A_MAX, jump


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(-2.0, 2.0), st.floats(-0.9, 0.9).map(lambda a: a * A_MAX),
       st.floats(1e-4, 0.05))
def test_a_motion_of_bounded_acceleration_is_never_a_jump(q0, v0, a, dt):
    # q(t) = q0 + v0 t + a t^2 / 2, |a| < A_MAX: the checked state follows from the first
    q1, v1 = q0 + v0 * dt + 0.5 * a * dt * dt, v0 + a * dt
    assert jump([q0], [v0], [q1], [v1], dt) is None


def test_a_displacement_beyond_the_velocities_is_a_jump():
    q0, qd = np.array([0.0, 0.5, 0.0]), np.array([0.1, 0.0, 0.2])
    assert jump(q0, qd, q0 + qd * 0.005, qd, 0.005) is None
    moved = q0 + np.array([0.0, 0.1, 0.0])
    assert jump(q0, qd, moved, qd, 0.005) == 1
