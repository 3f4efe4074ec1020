# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The sensors: h(x) against independent constructions, and each noise term's statistics."""

import math

import numpy as np
from polode_ros.errors import ConfigError
from polode_ros.models import load_model
from polode_ros.simulation import sensors as S
import pytest


def _noiseless(sensors):
    """Return the same sensors with every noise term at 0 (latency and rate kept)."""
    import dataclasses
    return [dataclasses.replace(s, channels=tuple(S.Channel(c.name) for c in s.channels),
                                dropout=0.0) for s in sensors]


@pytest.fixture(scope='module')
def tires():
    return load_model('half_car_dass_tires')


def test_at_rest_the_accelerometers_read_g_up_and_the_struts_their_length(tires):
    model = S.MeasurementModel(tires, S.load_sensors(tires, 'sensors_unsprung'))
    x = tires.dynamics().initial_state()
    out = model.exact(x, tires.u_nominal, np.zeros(tires.n_inputs))
    g = -tires.spec.gravity[1]
    for name in ('imu', 'wheel_L', 'wheel_R'):
        assert out[name][:2] == pytest.approx([0.0, g], abs=1e-9)   # at rest: -g, up
    assert out['imu'][2] == 0.0
    lens = tires.lengths(tires.q0[None], tires.damper_a, tires.damper_b)[0]
    assert out['strut_travel'] == pytest.approx(lens, abs=1e-12)


def _rigid_body_acceleration(mech, x, xdot, point):
    """a_P = a_G + phi_ddot J R r - phi_dot^2 R r: the closed form, all body coordinates free."""
    k = mech.point_index[point]
    ni = mech.ni
    pos = {c: i for i, c in enumerate(mech.independent)}
    owner = (mech.p_tx[k], mech.p_ty[k], mech.p_th[k])
    ax, ay, ph = (pos[mech.coordinates[j]] for j in owner)
    th, w, alpha = x[ph], x[ni + ph], xdot[ni + ph]
    rx, ry = mech.p_r[k]
    rr = np.array([math.cos(th) * rx - math.sin(th) * ry, math.sin(th) * rx + math.cos(th) * ry])
    return (np.array([xdot[ni + ax], xdot[ni + ay]]) + alpha * np.array([-rr[1], rr[0]])
            - w * w * rr)


def test_the_imu_on_a_free_body_is_the_rigid_body_closed_form():
    mech = load_model('half_car_mdss')          # x_G, y_G, phi independent
    sensors = S.parse_sensors(mech, {'sensors': {'imu': {'point': 'B_L'}}})
    model = S.MeasurementModel(mech, sensors)
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = mech.state_at(mech.q0[mech.ind] + rng.normal(0, 0.01, mech.ni),
                          rng.normal(0, 0.3, mech.ni))
        force = rng.normal(0, 2000.0, mech.n_inputs)
        q, qdot, xdot = model.kinematics(x, mech.u_nominal, force)
        a = _rigid_body_acceleration(mech, x, xdot, 'B_L')
        th = q[mech.p_th[mech.point_index['B_L']]]
        f = a - np.asarray(mech.spec.gravity)
        want = [math.cos(th) * f[0] + math.sin(th) * f[1],
                -math.sin(th) * f[0] + math.cos(th) * f[1], x[mech.ni + 2]]
        got = model.exact(x, mech.u_nominal, force)['imu']
        assert got == pytest.approx(want, rel=1e-10, abs=1e-9)


def test_with_every_noise_term_at_zero_a_reading_is_h_of_the_true_state(tires):
    sensors = _noiseless(S.load_sensors(tires, 'sensors_unsprung'))
    suite = S.SensorSuite(tires, sensors, seed=1)
    model = S.MeasurementModel(tires, sensors)
    rng = np.random.default_rng(5)
    for k in range(10):
        x = tires.dynamics().initial_state() + np.concatenate(
            [rng.normal(0, 0.005, tires.ni), rng.normal(0, 0.1, tires.ni), np.zeros(tires.nz)])
        force = rng.normal(0, 500.0, tires.n_inputs) * 0
        t_ns = k * 10_000_000           # 10 ms: on every sensor's grid
        taken = {r.sensor: r.values for r in suite.sample(t_ns, x, tires.u_nominal, force)}
        exact = model.exact(x, tires.u_nominal, force)
        assert set(taken) == set(exact)
        for name, values in taken.items():
            np.testing.assert_array_equal(values, exact[name])


def test_each_sensor_samples_on_its_grid_and_is_delivered_after_its_latency(tires):
    sensors = _noiseless(S.load_sensors(tires))
    suite = S.SensorSuite(tires, sensors)
    x, force = tires.dynamics().initial_state(), np.zeros(tires.n_inputs)
    stamps = {'imu': [], 'strut_travel': []}
    delivered = []
    for k in range(21):                 # 20 ms at the integrator's 1 ms
        t_ns = k * 1_000_000
        for r in suite.sample(t_ns, x, tires.u_nominal, force):
            stamps[r.sensor].append(r.stamp_ns)
        delivered += suite.deliver(t_ns)
    assert stamps['imu'] == list(range(0, 20_000_001, 2_000_000))     # 500 Hz
    assert stamps['strut_travel'] == list(range(0, 20_000_001, 5_000_000))   # 200 Hz
    assert all(r.due_ns - r.stamp_ns == {'imu': 2_000_000, 'strut_travel': 1_000_000}[r.sensor]
               for r in delivered)
    assert [r.due_ns for r in delivered] == sorted(r.due_ns for r in delivered)


def _one_channel(**terms):
    mech = load_model('half_car_dass')
    spec = {'sensors': {'imu': {'rate': 1000.0, 'accelerometer': terms}}}
    return mech, S.SensorSuite(mech, S.parse_sensors(mech, spec), seed=11)


def _samples(mech, suite, n):
    x, force = mech.dynamics().initial_state(), np.zeros(mech.n_inputs)
    return np.array([suite.sample(k * 1_000_000, x, mech.u_nominal, force)[0].values
                     for k in range(n)])


def test_white_noise_has_the_density_times_the_root_of_the_rate():
    mech, suite = _one_channel(noise_density=1e-2)
    got = _samples(mech, suite, 4000)[:, 0]
    sigma = 1e-2 * math.sqrt(1000.0)
    # the sample std of N normal draws is within 4/sqrt(2N) of sigma but in 6e-5 of seeds
    assert np.std(got) == pytest.approx(sigma, rel=4 / math.sqrt(2 * got.size))
    assert abs(np.mean(got)) < 4 * sigma / math.sqrt(got.size)


def test_the_bias_walk_grows_as_the_root_of_time_and_a_constant_stays():
    mech = load_model('half_car_dass')
    spec = {'sensors': {'imu': {'rate': 1000.0,
                                'accelerometer': {'bias': 0.2, 'bias_walk': 0.05}}}}
    x, force = mech.dynamics().initial_state(), np.zeros(mech.n_inputs)
    ends = []
    for seed in range(100):
        suite = S.SensorSuite(mech, S.parse_sensors(mech, spec), seed=seed)
        for k in range(401):
            r = suite.sample(k * 1_000_000, x, mech.u_nominal, force)
        ends.append(r[0].values[0])       # the exact ax at rest is 0
    ends = np.array(ends)
    # after 0.4 s the walk's std is 0.05 sqrt(0.4 s); the sample std of 100 normal draws is
    # within 4/sqrt(200) of it but in 6e-5 of seed sets, the mean within 4 of its errors
    walk = 0.05 * math.sqrt(0.4)
    assert np.std(ends) == pytest.approx(walk, rel=4 / math.sqrt(200))
    assert np.mean(ends) == pytest.approx(0.2, abs=4 * walk / math.sqrt(100))


def test_quantization_and_saturation():
    mech, suite = _one_channel(bias=50.0, noise_density=0.01, quantum=0.25, limit=49.0)
    got = _samples(mech, suite, 200)
    ay = got[:, 1]            # 59.81 +- 0.3 (sigma) saturates at 49, as ax's 50 +- 0.3
    assert np.all(ay == 49.0)
    ax = got[:, 0]
    assert np.all(ax == 49.0)
    mech, suite = _one_channel(noise_density=0.05, quantum=0.25)
    got = _samples(mech, suite, 200)[:, :2]
    np.testing.assert_array_equal(got, np.round(got / 0.25) * 0.25)


def test_saturated_readings_are_flagged():
    mech, suite = _one_channel(limit=5.0)
    x, force = mech.dynamics().initial_state(), np.zeros(mech.n_inputs)
    r = suite.sample(0, x, mech.u_nominal, force)[0]
    assert list(r.saturated) == [False, True, False] and r.values[1] == 5.0


def test_dropouts_are_a_seeded_share_and_leave_the_noise_of_the_rest_as_it_was():
    mech = load_model('half_car_dass')
    x, force = mech.dynamics().initial_state(), np.zeros(mech.n_inputs)

    def run(dropout, seed=4):
        spec = {'sensors': {'imu': {'rate': 1000.0, 'dropout': dropout,
                                    'accelerometer': {'noise_density': 1e-2}}}}
        suite = S.SensorSuite(mech, S.parse_sensors(mech, spec), seed=seed)
        got = {}
        for k in range(2000):
            for r in suite.sample(k * 1_000_000, x, mech.u_nominal, force):
                got[r.stamp_ns] = r.values[0]
        return got, suite
    full, _ = run(0.0)
    lossy, suite = run(0.1)
    share = 1 - len(lossy) / len(full)
    # binomial: 2000 draws at 0.1, 4 standard deviations
    assert share == pytest.approx(0.1, abs=4 * math.sqrt(0.1 * 0.9 / 2000))
    assert suite.dropped['imu'] == len(full) - len(lossy)
    assert all(full[t] == v for t, v in lossy.items())
    assert run(0.1)[0] == lossy                   # seeded: the same run twice


def test_a_failed_sensor_reports_on_its_grid_with_no_data_and_the_rest_as_it_was():
    mech = load_model('half_car_dass')
    x, force = mech.dynamics().initial_state(), np.zeros(mech.n_inputs)

    def run(fails_at):
        spec = {'sensors': {'imu': {'rate': 1000.0, 'fails_at': fails_at,
                                    'accelerometer': {'noise_density': 1e-2}},
                            'strut_travel': {'rate': 500.0}}}
        suite = S.SensorSuite(mech, S.parse_sensors(mech, spec), seed=5, t0_ns=7_000_000)
        return [r for k in range(7, 207) for r in
                suite.sample(k * 1_000_000, x, mech.u_nominal, force)]
    healthy, failed = run(math.inf), run(0.1)
    assert [(r.sensor, r.stamp_ns) for r in healthy] == [(r.sensor, r.stamp_ns) for r in failed]
    for h, f in zip(healthy, failed):
        # from 0.1 s after the first sample on, the IMU's readings carry no data; before
        # it, and the struts' throughout, they are the healthy run's
        if f.sensor == 'imu' and f.stamp_ns - 7_000_000 >= 100_000_000:
            assert f.values is None and f.saturated is None
        else:
            assert np.array_equal(h.values, f.values)
    assert sum(r.values is None for r in failed) == 100


def test_a_sensor_added_leaves_the_others_noise():
    mech = load_model('half_car_dass')
    base = S.load_sensors(mech)
    x, force = mech.dynamics().initial_state(), np.zeros(mech.n_inputs)
    one = S.SensorSuite(mech, base[:1], seed=2).sample(0, x, mech.u_nominal, force)
    two = S.SensorSuite(mech, base, seed=2).sample(0, x, mech.u_nominal, force)
    np.testing.assert_array_equal(one[0].values, two[0].values)


def test_the_variance_is_white_noise_and_quantization():
    mech = load_model('half_car_dass')
    suite = S.SensorSuite(mech, S.load_sensors(mech))
    v = suite.variances('imu')
    assert v[0] == pytest.approx(1.177e-3 ** 2 * 500.0 + 4.79e-3 ** 2 / 12)


@pytest.mark.parametrize('spec, key', [
    ({'sensors': {'imu': {'point': 'nowhere'}}}, 'sensors.imu.point'),
    ({'sensors': {'imu': {'rate': 0.0}}}, 'sensors.imu.rate'),
    ({'sensors': {'imu': {'rate': 'fast'}}}, 'sensors.imu.rate'),
    ({'sensors': {'imu': {'dropout': 1.0}}}, 'sensors.imu.dropout'),
    ({'sensors': {'imu': {'fails_at': -1.0}}}, 'sensors.imu.fails_at'),
    ({'sensors': {'imu': {'kind': 'lidar'}}}, 'sensors.imu.kind'),
    ({'sensors': {'imu': {'colour': 'red'}}}, 'sensors.imu.colour'),
    ({'sensors': {'imu': {'accelerometer': {'noise_density': -1.0}}}},
     'sensors.imu.accelerometer.noise_density'),
    ({'sensors': {'imu': {'accelerometer': {'gain': 2.0}}}}, 'sensors.imu.accelerometer.gain'),
    ({'sensors': {'s': {'kind': 'strut_travel', 'dampers': ['u_X']}}}, 'sensors.s.dampers'),
    ({'sensors': []}, 'sensors'),
])
def test_a_bad_sensors_file_names_its_key(spec, key):
    mech = load_model('half_car_dass')
    with pytest.raises(ConfigError) as err:
        S.parse_sensors(mech, spec, 'file.yaml')
    assert err.value.key == key and '\n' not in str(err.value)
