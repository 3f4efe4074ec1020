# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The state estimator: a late start, every refusal counted, timeouts, jumps, resets."""

import numpy as np
from polode_ros.estimation.estimator import StateEstimator
from polode_ros.models import load_model
from polode_ros.simulation import sensors as S
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import Plant
import pytest


def drive(est, duration=1.0, start=0.0, seed=1):
    """Run the DASS under the paper's force; feed ``est`` from ``start`` on, as a node would."""
    mech = est.mech
    plant = Plant(mech, duration, 0.001, SineForce(1, 0, 2000.0, 0.7), 0.005)
    suite = S.SensorSuite(mech, list(est.sensors.values()), seed=seed)
    u, errors = mech.u_nominal, []
    while not plant.done:
        k0, t0 = plant.k, plant.t_ns
        if plant.t >= start:            # the inputs once a period, at their stamps
            est.set_damping(t0, u)
            est.set_force(t0, plant.forces[k0, :1])
        plant.advance(u)
        for k in range(k0 + 1, plant.k + 1):
            suite.sample(plant.t0_ns + k * plant.step_ns, plant.xs[k], u, plant.forces[k])
        for r in sorted(suite.deliver(plant.t_ns), key=lambda r: r.stamp_ns):
            if plant.t >= start:
                est.reading(r.sensor, r.stamp_ns, r.values)
        out = est.estimate(plant.t_ns) if plant.t >= start else None
        if out is not None:
            errors.append(out[0][:mech.nx] - plant.x)
    return np.array(errors)


@pytest.fixture
def dass():
    mech = load_model('half_car_dass')
    return mech, S.load_sensors(mech)


def test_started_on_a_rolling_car_it_finds_the_car(dass):
    # the estimator starts at rest, 3 s into the run: the car rolls 50 mrad at 0.12 rad/s;
    # the iterated update and the gate's warm-up bring it to the car (without both it
    # refused 1500 of 2100 readings and stayed 5 mrad off)
    late = StateEstimator(*dass)
    err_late = drive(late, duration=4.0, start=3.0)
    prompt = StateEstimator(*dass)
    err_prompt = drive(prompt, duration=4.0)
    rms = [np.sqrt(np.mean(e[-100:] ** 2, axis=0)) for e in (err_late, err_prompt)]
    assert np.all(rms[0] < 2 * rms[1])
    assert late.counts['outlier'] < 0.01 * late.counts['readings']
    assert late.counts['resets'] == 0


def _fresh(dass, **kw):
    est = StateEstimator(*dass, t0_ns=0, **kw)
    est.set_damping(0, dass[0].u_nominal)
    est.set_force(0, [0.0])
    return est


def _imu(est):
    x = est.filt.x
    return est.model.measure(x, est.filt.u, est.filt.force, 'imu', est.filt.qd)


@pytest.mark.parametrize('bad', [np.nan, np.inf])
def test_a_non_finite_reading_is_counted_and_the_estimate_stays_finite(dass, bad):
    est = _fresh(dass)
    z = _imu(est)
    z[1] = bad
    assert est.reading('imu', 2_000_000, z) == 'nonfinite'
    assert est.counts['nonfinite'] == 1 and np.isfinite(est.filt.x).all()


def test_a_saturated_reading_is_refused(dass):
    est = _fresh(dass)
    z = _imu(est)
    z[2] = 2.182                      # the gyroscope's range (sensors.yaml)
    assert est.reading('imu', 2_000_000, z) == 'saturated'


def test_a_stuck_sensor_is_refused_after_twenty_identical_readings(dass):
    est = _fresh(dass, warm_up=0)
    z = _imu(est)
    verdicts = [est.reading('imu', 2_000_000 * (k + 1), z) for k in range(25)]
    assert 'stuck' not in verdicts[:19] and verdicts[19:] == ['stuck'] * 6
    assert est.counts['stuck'] == 6


def test_a_reading_older_than_the_horizon_is_out_of_order(dass):
    est = _fresh(dass)
    z = _imu(est)
    assert est.reading('imu', 100_000_000, z + 0.001) == ''
    assert est.reading('imu', 10_000_000, z) == 'out_of_order'
    assert est.counts['out_of_order'] == 1


def test_an_unknown_sensor_is_counted(dass):
    est = _fresh(dass)
    assert est.reading('lidar', 2_000_000, [1.0]) == 'unknown_sensor'


def _both_seen(dass):
    """Return an estimator (sensor timeout 50 ms) with an IMU reading at 2 ms, a strut's at 5."""
    est = _fresh(dass, sensor_timeout=0.05)
    travel = est.model.measure(est.filt.x, est.filt.u, est.filt.force, 'strut_travel',
                               est.filt.qd)
    est.reading('imu', 2_000_000, _imu(est))
    est.reading('strut_travel', 5_000_000, travel)
    return est


def test_a_silent_sensor_stops_the_estimates_after_its_timeout(dass):
    est = _both_seen(dass)
    assert est.estimate(50_000_000) is not None            # 45 ms after the struts
    assert est.estimate(56_000_000) is None                # 51 ms: past the timeout
    assert est.missing(56_000_000) == ['imu', 'strut_travel']   # the IMU's 54 ms ago


def test_a_reading_with_no_data_is_counted_and_not_seen(dass):
    est = _both_seen(dass)
    x = est.filt.x.copy()
    # a failed IMU still reports on its grid; its readings move nothing and keep nothing
    # alive: 51 ms after its last reading with data it is missing, as a silent one is
    assert [est.reading('imu', t, None) for t in (4_000_000, 6_000_000)] == ['no_data'] * 2
    assert est.counts['no_data'] == 2 and np.array_equal(est.filt.x, x)
    assert est.estimate(50_000_000) is not None
    assert est.missing(53_000_000) == ['imu'] and est.estimate(53_000_000) is None


def test_a_jump_of_the_stamps_moves_the_filters_time(dass):
    est = _fresh(dass)
    z = _imu(est)
    est.reading('imu', 2_000_000, z)
    assert est.reading('imu', 5_000_000_000, z + 0.002) == ''
    assert est.counts['time_jumps'] == 1 and est.line.t_ns == 5_000_000_000


def test_readings_refused_twenty_times_in_a_row_start_it_over(dass):
    est = _fresh(dass, warm_up=0)
    z = _imu(est)
    for k in range(20):
        z_bad = z + np.array([30.0 + 0.01 * k, 0.0, 1.5])    # far outside the gate
        assert est.reading('imu', 2_000_000 * (k + 1), z_bad) == 'outlier'
    assert est.counts['resets'] == 1
    np.testing.assert_array_equal(est.filt.P, est.p_prior)


def test_nothing_before_the_first_stamp(dass):
    est = StateEstimator(*dass)
    assert est.estimate(10_000_000) is None


def test_one_sensor_refused_twenty_times_in_a_row_starts_it_over_between_others(dass):
    # the IMU locked out (every reading an outlier) while the struts are taken in between:
    # the count is per sensor, so the other's accepted readings do not hide the lock-out
    est = _fresh(dass, warm_up=0)
    z = _imu(est)
    x = est.filt.x
    strut = est.model.measure(x, est.filt.u, est.filt.force, 'strut_travel', est.filt.qd)
    verdicts = []
    for k in range(20):
        z_bad = z + np.array([30.0 + 0.01 * k, 0.0, 1.5])    # far outside the gate
        verdicts.append(est.reading('imu', 4_000_000 * k + 2_000_000, z_bad))
        if k < 19:
            verdicts.append(est.reading('strut_travel', 4_000_000 * (k + 1),
                                        strut + 1e-4 * (k % 2)))
    assert verdicts[::2] == ['outlier'] * 20 and verdicts[1::2] == [''] * 19
    assert est.counts['resets'] == 1
