# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The screw-axis target: its own axis is the target line, its rates its derivatives."""

import numpy as np
from polode_ros.mechanics.spatial import attitude
from polode_ros.mechanics.spatial.axis_reference import AxisReference
from polode_ros.mechanics.spatial.screw_axis import screw_axis
from polode_ros.mechanics.spatial.spatial_mechanism import rate_map


def test_the_targets_screw_axis_is_the_target_line_and_xdot_r_its_derivative():
    ref = AxisReference([0.0, 0.0, 0.55], [0.3, -0.2, 1.4], [1.0, 0.6, 0.0], 0.05, 1.2, 12)
    e = ref.direction
    for t in np.linspace(0.01, 1.0, 9):
        x_r, xdot_r = ref(t, np.zeros(12))
        full = np.concatenate([x_r[0:3], attitude.exp_map(x_r[3:6]), x_r[6:12]])
        axis = screw_axis(full, 1400.0, np.diag([500.0, 2200.0, 2500.0]))
        d = axis['x_ic'] - ref.point
        assert np.linalg.norm(d - (d @ e) * e) < 1e-12          # on the target line
        assert abs(abs(axis['direction'] @ e) - 1.0) < 1e-12 and abs(axis['pitch']) < 1e-12
        h = 1e-6
        num = (ref(t + h, np.zeros(12))[0] - ref(t - h, np.zeros(12))[0]) / (2 * h)
        assert np.allclose(num, xdot_r, atol=1e-7)
        # the rotation vector's rate is J_r^-1 omega, here omega itself (omega along it)
        assert np.allclose(rate_map(x_r[3:6]) @ x_r[9:12], xdot_r[3:6], atol=1e-12)
