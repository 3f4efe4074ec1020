# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Test-track figures: lift-off, tire load ratio, total variation, point accelerations."""

import numpy as np
from polode_ros.simulation import metrics
import pytest


def test_lift_off_counts_events_and_time():
    t = np.arange(0.0, 1.0, 0.01)
    fz = np.full((t.size, 2), 1000.0)
    fz[20:25, 0] = 0.0          # 5 samples off, once
    fz[50:52, 0] = 0.0          # and again, 2 samples
    events, seconds = metrics.lift_off(fz, t)
    assert list(events) == [2, 0]
    assert seconds[0] == pytest.approx(0.07) and seconds[1] == 0.0


def test_dynamic_load_ratio_and_total_variation():
    fz = np.array([[900.0], [1100.0], [900.0], [1100.0]])
    assert metrics.dynamic_load_ratio(fz, [1000.0])[0] == pytest.approx(0.1)
    u = np.array([[1.0, 5.0], [3.0, 5.0], [2.0, 5.0]])
    assert list(metrics.total_variation(u)) == [3.0, 0.0]


def test_the_share_at_a_bound_counts_either_end_within_a_band_of_the_range():
    u = np.array([[1000.0, 0.0], [50000.0, 1.0], [20000.0, 2.0], [50000.0 - 0.01, 2.0]])
    share = metrics.at_bound_share(u, [1000.0, 0.0], [50000.0, 2.0])
    # the first damper: 1000, 50000 and 0.01 N s/m below 50000 (within 1e-6 of the 49 kN s/m
    # range) are at a bound, 20000 is not; the second: 0, 2, 2 are, 1 A is not
    assert list(share) == [0.75, 0.75]
    assert list(metrics.at_bound_share(np.full((3, 1), 5.0), [5.0], [5.0])) == [1.0]


def test_point_acceleration_of_a_spinning_body():
    # a point at radius r on a body spinning at a constant rate: centripetal w^2 r
    from polode_ros.models import load_model
    mech = load_model('half_car_dass_tires')
    t = np.arange(0.0, 0.2, 1e-4)
    w = 0.5
    q = np.tile(mech.q0, (t.size, 1))
    qdot = np.zeros_like(q)
    k = mech.coordinates.index('phi')
    q[:, k] = w * t
    qdot[:, k] = w
    acc = metrics.point_acceleration(mech, {'q': q, 'qdot': qdot}, t, 'seat')
    pos, _ = mech.point_positions(q)
    r = pos[:, mech.point_index['seat']] - pos[:, mech.point_index['G']]
    inner = slice(5, -5)
    assert np.allclose(acc[inner], -w * w * r[inner], rtol=1e-4, atol=1e-9)
