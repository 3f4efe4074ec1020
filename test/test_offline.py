# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The offline chain: a filter on the plant's sensors, with the inputs as a node hears them."""

from harness.estimation_runs import chain
import numpy as np
from polode_ros.estimation.augmented import AugmentedModel
from polode_ros.estimation.ekf import ExtendedKalmanFilter
from polode_ros.estimation.offline import follow
from polode_ros.models import load_model
from polode_ros.simulation import sensors as S
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import Plant


def _held_run(held):
    mech = load_model('half_car_dass')
    sens = S.load_sensors(mech)
    model = AugmentedModel(mech, sens, 0.001)
    plant = Plant(mech, 1.0, 0.001, SineForce(1, 0, 2000.0, 0.7), 0.005)
    x0, p0 = model.prior(plant.x, sigma_x=1e-3)
    return follow(plant, S.SensorSuite(mech, sens, seed=3), ExtendedKalmanFilter(model, x0, p0),
                  held_inputs=held)


def test_inputs_heard_once_a_period_cost_nothing_and_stay_consistent():
    exact, held = _held_run(False), _held_run(True)
    _, truth, xe, se, *_ = exact.arrays()
    _, _, xh, sh, *_ = held.arrays()
    half = len(truth) // 2
    rms = [np.sqrt(np.mean((x - truth)[half:] ** 2, axis=0)) for x in (xe, xh)]
    # the force heard once a period along the slope of its last two values: the 0.7 Hz
    # sine's curvature over 5 ms is 1e-4 of its amplitude, so the estimate is as good as
    # with the plant's own table (this seeded run: 0.99 of its errors; held with no slope,
    # 1.8 times), and it stays inside four of its deviations
    assert np.all(rms[1] < 1.1 * rms[0])
    assert np.all(np.abs(xh - truth)[half:] < 4 * sh[half:])


def test_a_policy_acts_on_the_estimate():
    seen = []

    def policy(t, x):
        seen.append(x.copy())
        return np.full(2, 5000.0)
    mech = load_model('half_car_dass')
    sens = S.load_sensors(mech)
    model = AugmentedModel(mech, sens, 0.001)
    plant = Plant(mech, 0.1, 0.001, SineForce(1, 0, 2000.0, 0.7), 0.005)
    x0, p0 = model.prior(plant.x, sigma_x=1e-3)
    run = follow(plant, S.SensorSuite(mech, sens), ExtendedKalmanFilter(model, x0, p0),
                 policy)
    _, _, estimate, _, _, damping = run.arrays()
    np.testing.assert_array_equal(np.array(seen), estimate)
    assert np.all(damping[1:] == 5000.0) and np.all(damping[0] == mech.u_nominal)


def test_the_run_records_every_period():
    *_, run = chain('half_car_dass', duration=0.2)
    times, truth, estimate, sigma, nees, damping = run.arrays()
    assert times.size == 40 and truth.shape == estimate.shape == sigma.shape == (40, 2)
    assert np.isfinite(nees).all() and (nees >= 0).all()


def test_the_lockstep_chain_is_consistent_in_roll_at_the_papers_force():
    """The node's path: the force once a period, the damping applied from the same stamp."""
    from polode_ros.estimation.estimator import prior_sigma, StateEstimator
    from polode_ros.estimation.offline import lockstep_chain
    mech = load_model('half_car_dass')
    sens = S.load_sensors(mech)
    plant = Plant(mech, 3.0, 0.001, SineForce(1, 0, 2000.0, 0.7099), 0.005)
    est = StateEstimator(mech, sens, 'ekf', 0.001, 1e-4, hold=0.005,
                         sigma_x=prior_sigma(mech, 1e-4, 1e-3))
    run = lockstep_chain(plant, S.SensorSuite(mech, sens, seed=1), est,
                         lambda t, x, f: mech.u_nominal)
    times, truth, estimate, sigma, *_ = run.arrays()
    late = times > 0.2
    z = (estimate[late, 0] - truth[late, 0]) / sigma[late, 0]
    # a consistent filter's z has RMS 1 (here a little less: its white accelerations are
    # more than this plant's none); correlated over the 0.71 Hz roll mode, a 3 s run has
    # few independent samples (seeds 1-3: 0.84-0.97).  The damping entry that zeroed the
    # force's rate held the force flat over each period: 1.82 on this run
    assert 0.5 < np.sqrt(np.mean(z ** 2)) < 1.3


def test_a_failed_sensor_brings_the_fallback_within_the_timeout_and_two_periods():
    """The chain's fail-safe: a sensor missing past sensor_timeout, the fallback from then."""
    from polode_ros.estimation.estimator import prior_sigma, StateEstimator
    from polode_ros.estimation.offline import lockstep_chain
    mech = load_model('half_car_dass')
    sens = S.load_sensors(mech)
    failed = [S.Sensor(**{**vars(s), 'fails_at': 0.3}) if s.kind == 'imu' else s for s in sens]
    plant = Plant(mech, 0.6, 0.001, SineForce(1, 0, 2000.0, 0.7099), 0.005)
    est = StateEstimator(mech, sens, 'ekf', 0.001, 1e-4, sensor_timeout=0.1, hold=0.005,
                         sigma_x=prior_sigma(mech, 1e-4, 1e-3))
    soft = np.full(len(mech.dampers), 123.0)
    run = lockstep_chain(plant, S.SensorSuite(mech, failed, seed=1), est,
                         lambda t, x, f: mech.u_nominal, fallback=soft)
    times, _, estimate, sigma, _, damping = run.arrays()
    gone = np.isnan(estimate[:, 0])
    first = times[gone][0]
    imu = next(s for s in sens if s.kind == 'imu')
    last_data = 0.3 - 1 / imu.rate      # the IMU's last reading with data, at 498 Hz steps
    # the estimate is there until the IMU's last reading is sensor_timeout old, then never
    # again; from the first period after that the plant gets the fallback
    assert not gone[times < first].any() and gone[times >= first].all()
    assert last_data + 0.1 < first <= last_data + 0.1 + 2 * 0.005
    assert np.isnan(sigma[gone]).all()
    np.testing.assert_array_equal(damping[gone], np.broadcast_to(soft, damping[gone].shape))
    assert np.array_equal(damping[~gone], np.broadcast_to(mech.u_nominal,
                                                          damping[~gone].shape))
    assert est.counts['no_data'] > 0
