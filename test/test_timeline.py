# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The timeline: readings at their stamps, a late one rewound in, inputs held, a copy out."""

import dataclasses

from harness.estimation_runs import chain
import numpy as np
from polode_ros.estimation.augmented import AugmentedModel
from polode_ros.estimation.ekf import ExtendedKalmanFilter
from polode_ros.estimation.timeline import Timeline
from polode_ros.models import load_model
from polode_ros.simulation import sensors as S


def _latencies(imu, struts):
    def sensors(mech):
        return [dataclasses.replace(s, latency=imu if s.kind == 'imu' else struts)
                for s in S.load_sensors(mech)]
    return sensors


def _finish(suite, run):
    """Take the readings still on their way at the end; return the filter's estimate."""
    for r in sorted(suite.deliver(2 ** 62), key=lambda r: r.stamp_ns):
        run.timeline.take(r.stamp_ns, r.sensor, r.values)
    return run.timeline.filt.x


def test_a_late_sensor_is_rewound_in_and_the_filter_ends_where_it_would_on_time():
    # the struts 7 ms late: the IMU's readings of the 7 ms after each are taken first, so
    # each strut reading rewinds the filter; in the end it has taken the same readings in
    # the same order (by stamp) as with no latency, so it is where that filter is
    _, late_suite, _, late = chain('half_car_dass', duration=1.0,
                                   sensors=_latencies(0.0, 0.007))
    _, prompt_suite, _, prompt = chain('half_car_dass', duration=1.0,
                                       sensors=_latencies(0.0, 0.0))
    assert late.timeline.rewinds >= 190 and late.timeline.out_of_order == 0
    assert prompt.timeline.rewinds == 0
    np.testing.assert_allclose(_finish(late_suite, late), _finish(prompt_suite, prompt),
                               rtol=1e-12, atol=1e-15)


def test_zero_noise_with_late_sensors_stays_exact():
    mech, _, _, run = chain('half_car_dass', duration=1.0, noisy=False, gate=1.0,
                            sensors=lambda m: [dataclasses.replace(s, latency=l) for s, l in
                                               zip(S.load_sensors(m), (0.002, 0.009))])
    _, truth, estimate, *_ = run.arrays()
    assert run.timeline.rewinds > 0
    assert np.abs(estimate - truth).max() < 1e-9


def _line():
    mech = load_model('half_car_dass')
    sens = S.load_sensors(mech)
    model = AugmentedModel(mech, sens, 0.001)
    x0, p0 = model.prior(mech.dynamics().initial_state(), sigma_x=1e-3)
    return mech, Timeline(ExtendedKalmanFilter(model, x0, p0), 1_000_000,
                          horizon_ns=20_000_000)


def test_a_reading_older_than_the_horizon_is_refused_and_counted():
    mech, line = _line()
    z = line.filt.model.measure(line.filt.x, mech.u_nominal, [0.0], 'strut_travel')
    assert line.take(30_000_000, 'strut_travel', z).accepted
    verdict = line.take(5_000_000, 'strut_travel', z)
    assert not verdict.accepted and verdict.reason == 'stamp out of order'
    assert line.out_of_order == 1 and line.t_ns == 30_000_000


def test_the_estimate_is_a_copy_and_the_filter_stays():
    mech, line = _line()
    line.set_input(0, force=[1500.0])
    x0 = line.filt.x.copy()
    x, p, ok = line.estimate(10_000_000)
    assert ok and not np.array_equal(x, x0)
    np.testing.assert_array_equal(line.filt.x, x0)
    assert line.t_ns == 0


def test_inputs_are_held_from_their_stamps():
    mech, line = _line()
    line.set_input(0, force=[0.0])
    line.set_input(4_000_000, u=mech.u_nominal * 2, force=[1000.0])
    calls = []
    predict = line.filt.predict

    def spy(u, forces, rates):
        calls.append((u.copy(), forces.copy()))
        return predict(u, forces, rates)
    line.filt.predict = spy
    line.estimate(6_000_000)
    assert len(calls) == 2                   # one per damping held
    assert calls[0][1].ravel().tolist() == [0.0, 0.0, 0.0, 0.0, 1000.0]
    assert calls[1][1].ravel().tolist() == [1000.0, 1000.0, 1000.0]
    assert np.array_equal(calls[1][0], mech.u_nominal * 2)


def test_a_damping_at_the_forces_stamp_keeps_them_on_their_rate():
    # lockstep: the force of period k and the damping applied from it share the stamp; the
    # damping once replaced the entry with the rate at 0, holding the forces flat over the
    # period (the roll's error doubled, 1.8 times its sigma at the paper's force)
    mech, line = _line()
    line.set_input(0, force=[100.0], rate=[2000.0])           # 2 N a millisecond
    line.set_input(0, u=mech.u_nominal * 2)
    line.set_input(2_000_000, u=mech.u_nominal * 3)           # a later damping: still on
    calls = []
    predict = line.filt.predict

    def spy(u, forces, rates):
        calls.append((forces.ravel().tolist(), np.asarray(rates).ravel().tolist()))
        return predict(u, forces, rates)
    line.filt.predict = spy
    line.estimate(4_000_000)
    assert [c[0] for c in calls] == [[100.0, 102.0, 104.0], [104.0, 106.0, 108.0]]
    assert all(r == 2000.0 for c in calls for r in c[1])


def test_a_damping_heard_after_the_readings_it_acted_on_takes_them_again():
    # a node hears the applied damping on its own topic; where the readings after its
    # stamp were taken first, they are taken again under it, so the filter ends where it
    # would have with the damping heard in time; a late force changes the table only
    mech, line = _line()
    z0 = line.filt.model.measure(line.filt.x, mech.u_nominal, [0.0], 'strut_travel')
    readings = [(k * 1_000_000, z0 + 1e-3 * k) for k in range(1, 6)]  # a car rolling

    def run(order):
        mech, line = _line()
        line.set_input(0, force=[500.0])
        for event in order:
            if event == 'damping':
                line.set_input(2_000_000, u=mech.u_nominal * 3)
            elif event == 'force':
                line.set_input(1_000_000, force=[500.0])   # the same force: no re-take
            else:
                stamp, z = readings[event]
                line.take(stamp, 'strut_travel', z)
        return line
    on_time = run(['damping', 0, 1, 2, 3, 4])
    late = run([0, 1, 2, 3, 4, 'damping', 'force'])
    assert late.input_rewinds == 1 and on_time.input_rewinds == 0
    np.testing.assert_allclose(late.filt.x, on_time.filt.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(late.filt.P, on_time.filt.P, rtol=1e-9, atol=1e-15)
    # and it matters: the damping never heard leaves the filter elsewhere
    unheard = run([0, 1, 2, 3, 4])
    assert np.abs(unheard.filt.x - on_time.filt.x).max() > 1e-6
