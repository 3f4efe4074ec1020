# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""What state_estimator reports of its estimate: each sensor's figures, the status."""

import numpy as np
from polode_ros.estimation.estimator import StateEstimator
from polode_ros.loops.estimator_loop import estimator_status, sensor_values
from polode_ros.models import load_model
from polode_ros.simulation import sensors as S
from test_estimator import drive


def test_each_sensor_reports_its_nis_its_age_and_its_last_innovation():
    mech = load_model('half_car_dass')
    sensors = S.load_sensors(mech)
    est = StateEstimator(mech, sensors, 'ekf', 0.001, t0_ns=0)
    assert all(v == 'never' for k, v in sensor_values(est).items() if 'since_seen' in k)
    drive(est, duration=0.2)
    got = sensor_values(est)
    for s in sensors:
        # as text to three decimals
        assert abs(float(got[f'nis_per_channel.{s.name}'])
                   - est.nis_per_channel()[s.name]) <= 5e-4
        age = float(got[f'since_seen_s.{s.name}'])
        # the newest taken reading is at most one sample period and its latency old
        assert 0 <= age <= 1 / s.rate + s.latency + 1e-9
        y = np.array(got[f'innovation.{s.name}'].split(','), float)
        np.testing.assert_allclose(y, est.last_innovation[s.name], rtol=1e-3)   # 4 digits


def test_the_status_says_no_estimate_for_a_silent_sensor_before_anything_else():
    assert estimator_status([], 0) == ('WARN', 'no estimate yet')
    assert estimator_status([], 5) == ('OK', 'estimating')
    assert estimator_status(['imu'], 5) == (
        'ERROR', 'no estimate: imu silent past sensor_timeout')
