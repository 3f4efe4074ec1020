# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The EKF: exact without noise, consistent with it (NEES, NIS against chi-square bounds)."""

import math

from harness.estimation_runs import chain
import numpy as np
from polode_ros.estimation.augmented import road_model
import pytest
from scipy.stats import chi2


def test_without_noise_and_from_the_true_state_the_estimate_is_the_state():
    mech, _, _, run = chain('half_car_dass', noisy=False, duration=2.0, gate=1.0)
    _, truth, estimate, *_ = run.arrays()
    # the same integrator steps as the plant; the readings h(x) of the same state, the
    # links closed to 1e-14 m on both sides: what is left is rounding (2e-12 seen)
    assert np.abs(estimate - truth).max() < 1e-9


def _nis_bounds(run, p=0.998):
    """Two-sided chi-square bounds of the time-averaged NIS per channel of a consistent filter."""
    nis = run.nis()
    dof = nis[:, 1].sum()
    lo, hi = chi2.ppf([(1 - p) / 2, (1 + p) / 2], dof) / dof
    return nis[:, 0].sum() / dof, lo, hi


def test_on_the_dass_the_nis_is_in_its_chi_square_bounds():
    # a consistent filter's innovations are white: their NIS summed over the run is
    # chi-square with the channels' count; the seed is fixed, so the test is deterministic
    *_, run = chain('half_car_dass', duration=3.0, accel_q=1e-8)
    got, lo, hi = _nis_bounds(run)
    assert lo < got < hi, (got, lo, hi)


@pytest.mark.parametrize('hold', [0.0, 0.005])
def test_on_a_seeded_road_nees_and_nis_are_consistent(hold):
    """Linearized at every use, and with A and H held over a 5 ms control period."""
    beta, q = road_model('C', 60 / 3.6)
    mech, _, filt, run = chain('half_car_dass_tires', duration=1.0, road=(beta, q),
                               sensors='sensors_unsprung', accel_q=1e-8, hold=hold)
    if hold:
        # per 5 ms: A once in the pass and once more in the period's estimate (a prediction
        # past the last reading, undone), H once for each of the 4 sensors; 200 periods,
        # and the few updates whose linear prediction missed
        assert filt.linearized <= 6 * 200 + 50
    got, lo, hi = _nis_bounds(run)
    assert lo < got < hi, (got, lo, hi)
    _, truth, estimate, sigma, nees, _ = run.arrays()
    half = nees[len(nees) // 2:]
    # NEES is correlated in time (the slow modes: the body's height over the road), so its
    # average over one run has no chi-square bound; it must not exceed the state count
    # (an overconfident filter's NEES grows without bound) nor fall below a tenth of it
    assert 0.1 * mech.nx < np.mean(half) < 1.5 * mech.nx
    assert np.isfinite(estimate).all()


def test_the_bias_random_walk_is_tracked():
    """A gyroscope whose bias walks about 0.2 deg/s in 3 s: the filter follows the walk."""
    from polode_ros.simulation import sensors as S

    def sensors(mech):
        spec = S.read_sensors()[1]
        spec['sensors']['imu']['gyroscope'] = dict(spec['sensors']['imu']['gyroscope'],
                                                   bias_walk=2e-3)
        return S.parse_sensors(mech, spec)
    _, suite, filt, run = chain('half_car_dass', duration=3.0, sensors=sensors)
    k = filt.model.bias_index['imu.wz']
    true, drawn = suite.bias[0][2], suite.bias0[0][2]
    sigma = math.sqrt(filt.P[k, k])
    # consistent (in 3 sigma), and following the walk: the error a quarter of its travel
    assert abs(filt.x[k] - true) < 3 * sigma
    assert abs(filt.x[k] - true) < 0.25 * abs(true - drawn)


def test_a_replay_from_a_snapshot_holds_what_the_first_pass_held():
    mech, suite, filt, _ = chain('half_car_dass_tires', duration=0.005, sensors='sensors',
                                 hold=0.005, noisy=False, gate=1.0)
    u, force = mech.u_nominal, np.zeros(len(mech.forces))
    steps = [np.vstack([force] * 3), np.vstack([force] * 2)]
    z = filt.model.measure(filt.x, u, force, 'imu', filt.qd) + [0.05, -0.02, 0.001]

    def go():
        for forces in steps:
            filt.predict(u, forces, np.zeros((forces.shape[0] - 1, len(force))))
            filt.update('imu', z)
        return filt.x.copy(), filt.P.copy()
    snap = filt.snapshot()
    first = go()
    filt.restore(snap)
    again = go()
    np.testing.assert_array_equal(first[0], again[0])
    np.testing.assert_array_equal(first[1], again[1])


def test_relinearized_once_a_period_the_readings_linearize_nothing():
    # scheduled (state_estimator on the plant's tick): relinearize() takes A and each H;
    # the readings of the period after it take them as held (exact readings of a filter
    # started at the truth: innovations of rounding, so no iteration linearizes either)
    from harness.estimation_runs import noiseless
    from polode_ros.estimation.estimator import StateEstimator
    from polode_ros.models import load_model
    from polode_ros.simulation.sensors import load_sensors, SensorSuite
    mech = load_model('half_car_dass')
    sensors = load_sensors(mech, 'sensors')
    x = mech.dynamics().initial_state()
    est = StateEstimator(mech, sensors, 'ekf', 0.001, hold=0.005, scheduled=True, t0_ns=0,
                         x0=x, sigma_x=np.full(x.size, 1e-6), warm_up=0)
    suite = SensorSuite(mech, noiseless(sensors), seed=0)
    for k in range(11):
        suite.sample(k * 1_000_000, x, mech.u_nominal, np.zeros(mech.n_inputs))
    est.set_damping(0, mech.u_nominal)
    est.set_force(0, np.zeros(len(mech.forces)))
    readings = [(r.stamp_ns, r.sensor, r.values) for r in suite.deliver(10_000_000)]
    assert est.readings([r for r in readings if r[0] < 5_000_000]) == [''] * 4
    est.relinearize()
    before = est.filt.linearized
    later = [r for r in readings if 5_000_000 <= r[0]]
    assert est.readings(later) == [''] * len(later) and len(later) >= 3
    assert est.filt.linearized == before
