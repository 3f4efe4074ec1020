# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""study estimator: the controllers on the truth and on the estimates, and its figures."""

import math

import numpy as np
from polode_ros.simulation import sensors as S
from polode_ros.simulation.track import load_track
from polode_ros.studies import estimator_study as es
import pytest


def test_a_sensor_variant_changes_only_what_it_names():
    _, spec = S.read_sensors('sensors')
    noisy = es.varied_sensors(spec, 'noise', 2.0)
    imu, strut = noisy['sensors']['imu'], noisy['sensors']['strut_travel']
    assert imu['accelerometer']['noise_density'] == 2 * spec['sensors']['imu'][
        'accelerometer']['noise_density']
    assert strut['travel']['noise_density'] == 2 * spec['sensors']['strut_travel'][
        'travel']['noise_density']
    assert imu['accelerometer']['bias_sigma'] == spec['sensors']['imu']['accelerometer'][
        'bias_sigma']
    late = es.varied_sensors(spec, 'latency', 0.005)
    assert math.isclose(late['sensors']['imu']['latency'],
                        spec['sensors']['imu']['latency'] + 0.005)
    fast = es.varied_sensors(spec, 'rate', 1000.0)
    assert fast['sensors']['imu']['rate'] == 1000.0
    assert fast['sensors']['strut_travel']['rate'] == spec['sensors']['strut_travel']['rate']
    assert es.varied_sensors(spec) == spec and spec['sensors']['imu']['rate'] == 500.0


def test_the_gain_kept_is_the_share_of_the_truths_gain_and_none_without_one():
    def row(ctl, mode, roll, scen='s'):
        return {'scenario': scen, 'controller': ctl, 'mode': mode, 'variant': '',
                'roll_rms_rad': roll}
    rows = [row('passive max', 'truth', 10.0), row('LQR', 'truth', 6.0), row('LQR', 'ekf', 7.0),
            row('passive max', 'truth', 5.0, 't'), row('LQR', 'truth', 6.0, 't'),
            row('LQR', 'ekf', 5.5, 't')]
    kept = es.gain_kept(rows)
    assert kept[('s', 'LQR', 'ekf')] == pytest.approx(0.75)
    assert math.isnan(kept[('t', 'LQR', 'ekf')])     # it lost to passive max on the truth


def test_the_chi_square_band_of_a_mean_narrows_with_the_samples():
    lo, hi = es.chi2_band(10)
    lo2, hi2 = es.chi2_band(10000)
    assert lo < lo2 < 1.0 < hi2 < hi
    assert es.chi2_band(10000) == pytest.approx((0.9723, 1.0281), abs=2e-4)


@pytest.fixture(scope='module')
def short_runs():
    path, study = load_track('study_track')
    source, spec = S.read_sensors('sensors')
    road = next(s for s in study['scenarios'] if s['name'] == 'road C 50')
    settings = {'model': study['model'], 'path': path, 'controllers': study['controllers'],
                'step': 0.001, 'control_period': 0.005, 'settle': 0.5, 'quick': False,
                'sensors': spec, 'sensors_source': source, 'seed': 1}
    scenario = dict(road, duration=1.5)
    return {(c, m): es.run_case({'scenario': scenario, 'controller': c, 'mode': m,
                                 'keep': m == 'ekf'}, settings)
            for c in ('passive max', 'polode LQR') for m in ('truth', 'ekf')}


@pytest.mark.study
def test_a_state_blind_controller_drives_the_same_car_on_the_estimate(short_runs):
    # passive max ignores the state: the lockstep chain's plant is then the track study's
    # own run, step for step (two constructions of one run)
    truth, ekf = short_runs[('passive max', 'truth')], short_runs[('passive max', 'ekf')]
    assert ekf['roll_rms_rad'] == pytest.approx(truth['roll_rms_rad'], rel=1e-12)
    assert ekf['seat_vertical_acc_wk_rms_m_s2'] == pytest.approx(
        truth['seat_vertical_acc_wk_rms_m_s2'], rel=1e-12)


@pytest.mark.study
def test_the_lqr_on_the_estimate_stays_close_to_the_lqr_on_the_truth(short_runs):
    truth, ekf = short_runs[('polode LQR', 'truth')], short_runs[('polode LQR', 'ekf')]
    assert ekf['failure'] is None and np.isfinite(ekf['nees_mean'])
    series = ekf['series']
    assert len(series['t']) == len(series['truth']) == len(series['sigma']) > 250
    t = np.array(series['t'])
    err = np.abs(np.array(series['estimate']) - np.array(series['truth']))[t >= 0.5]
    inside = np.mean(err <= 3 * np.array(series['sigma'])[t >= 0.5], axis=0)
    # roll and roll rate inside the filter's own 3 sigma (a consistent Gaussian error:
    # 99.7 %; this seeded run is deterministic, the bound leaves room for the start-up)
    assert np.all(inside >= 0.9), inside
    # both ran the whole scenario; how far their roll differs is the study's finding, not
    # a bound (this 1.5 s run: 7.2 mrad on the estimate, 9.4 on the truth)
    assert truth['completed'] and ekf['completed']
