# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Sensor readings on the wire: sensor_msgs/Imu and JointState, and back, exactly."""

import numpy as np
from polode_ros.models import load_model
from polode_ros.nodes import sensor_messages
from polode_ros.simulation.sensors import load_sensors, SensorSuite
import pytest


@pytest.fixture(scope='module')
def suite_readings():
    mech = load_model('half_car_dass')
    sensors = load_sensors(mech, 'sensors')
    suite = SensorSuite(mech, sensors, seed=3)
    x = mech.dynamics().initial_state()
    x[mech.ni:2 * mech.ni] = 0.3                     # a rolling car: every channel moves
    force = np.zeros(mech.n_inputs)
    for j in range(1, 11):
        suite.sample(j * 1_000_000, x, mech.u_nominal, force)
    return suite, suite.deliver(10 ** 10)


def test_every_reading_comes_back_exactly_with_its_stamp(suite_readings):
    suite, readings = suite_readings
    assert {r.sensor for r in readings} == {s.name for s in suite.sensors}
    by_name = {s.name: s for s in suite.sensors}
    for r in readings:
        sensor = by_name[r.sensor]
        msg = sensor_messages.to_message(sensor, r.stamp_ns, r.values,
                                         suite.variances(sensor.name))
        assert msg.header.frame_id == sensor.name
        stamp, values = sensor_messages.from_message(sensor, msg)
        assert stamp == r.stamp_ns
        assert np.array_equal(values, np.asarray(r.values, float))


def test_the_imu_has_no_orientation_and_its_covariances_from_the_noise_model(suite_readings):
    suite, readings = suite_readings
    imu = next(s for s in suite.sensors if s.kind == 'imu')
    r = next(r for r in readings if r.sensor == imu.name)
    var = suite.variances(imu.name)
    msg = sensor_messages.to_message(imu, r.stamp_ns, r.values, var)
    assert msg.orientation_covariance[0] == -1.0
    # noise density squared times the rate, plus a quantum's uniform variance q^2 / 12
    ch = imu.channels
    assert msg.linear_acceleration_covariance[0] == pytest.approx(
        ch[0].noise_density ** 2 * imu.rate + ch[0].quantum ** 2 / 12.0, rel=1e-12)
    assert msg.linear_acceleration_covariance[4] == var[1]
    assert msg.angular_velocity_covariance[8] == var[2]
    assert sensor_messages.topic_key(imu) == 'imu'


def test_strut_travel_is_named_after_the_dampers_in_any_order(suite_readings):
    suite, readings = suite_readings
    strut = next(s for s in suite.sensors if s.kind == 'strut_travel')
    r = next(r for r in readings if r.sensor == strut.name)
    msg = sensor_messages.to_message(strut, r.stamp_ns, r.values, suite.variances(strut.name))
    assert list(msg.name) == list(strut.dampers)
    msg.name, msg.position = msg.name[::-1], msg.position[::-1]
    _, values = sensor_messages.from_message(strut, msg)
    assert np.array_equal(values, np.asarray(r.values, float))
    msg.name = ['u_X'] * len(msg.name)
    with pytest.raises(ValueError, match='strut travel names'):
        sensor_messages.from_message(strut, msg)


def test_a_reading_with_no_data_goes_out_by_the_messages_conventions_and_back(suite_readings):
    suite, _ = suite_readings
    for sensor in suite.sensors:
        msg = sensor_messages.to_message(sensor, 5_000_000, None, suite.variances(sensor.name))
        if sensor.kind == 'strut_travel':      # its names, no positions
            assert list(msg.name) == list(sensor.dampers) and not len(msg.position)
        else:                                  # sensor_msgs/Imu: element 0 at -1, no data
            assert msg.linear_acceleration_covariance[0] == -1.0
            assert msg.angular_velocity_covariance[0] == -1.0
        assert sensor_messages.from_message(sensor, msg) == (5_000_000, None)
