# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The pure input guards: source binding, the jump check, windowed rates."""

from hypothesis import given, settings, strategies as st
import numpy as np
from polode_ros.inputs.binding import OTHERS_KEPT, SourceBinding
from polode_ros.inputs.plausibility import A_MAX, jump
from polode_ros.inputs.rate import WindowedRate


def test_the_first_valid_message_binds_and_others_are_dropped():
    b = SourceBinding(timeout_s=0.5)
    assert b.admits(b'rogue', 0.0) and b.admits(b'plant', 0.0)   # nothing bound yet
    b.accept(b'plant', 0.0)
    assert b.bound == b'plant' and b.binds == 1
    assert not b.admits(b'rogue', 0.1) and b.dropped == 1
    assert b.admits(b'plant', 0.2)
    b.accept(b'plant', 0.2)
    assert b.others_active(0.3) == 1 and b.others_active(1.0) == 0


def test_silence_or_a_request_releases_the_binding():
    b = SourceBinding(timeout_s=0.5)
    b.accept(b'plant', 0.0)
    assert not b.admits(b'other', 0.4)
    assert b.admits(b'other', 0.6)           # the plant silent for longer than 0.5 s
    assert b.bound is None and b.releases == 1 and b.release_reason == 'silent'
    b.accept(b'other', 0.6)
    assert b.bound == b'other' and b.binds == 2 and b.release_reason == ''
    b.release()
    assert b.bound is None and b.release_reason == 'requested' and b.releases == 2


def test_unknown_identities_are_always_admitted_and_never_bind():
    b = SourceBinding(timeout_s=0.5)
    b.accept(None, 0.0)
    assert b.bound is None and b.admits(None, 0.1)


def test_memory_of_other_sources_is_bounded():
    b = SourceBinding(timeout_s=10.0)
    b.accept(b'plant', 0.0)
    for k in range(10 * OTHERS_KEPT):
        b.admits(bytes([k % 256, k // 256]), 0.001 * k)
    assert len(b.others) == OTHERS_KEPT and b.dropped == 10 * OTHERS_KEPT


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


def test_the_rate_is_that_of_the_window_not_of_the_run():
    r = WindowedRate(window_s=2.0)
    for k in range(2000):                     # 200 Hz for 10 s
        r.add(k * 0.005)
    assert abs(r.rate(10.0) - 200.0) < 1.0
    for k in range(100):                      # then 50 Hz for 2 s
        r.add(10.0 + k * 0.02)
    assert abs(r.rate(12.0) - 50.0) < 2.0
    assert abs(r.longest_gap(12.0) - 0.02) < 1e-9
    assert r.rate(20.0) == 0.0 and abs(r.longest_gap(20.0) - 8.02) < 1e-9
