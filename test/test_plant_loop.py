# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""plant_sim's run without ROS: blocks, stamps, the damping applied, divergences, status."""

import numpy as np
from polode_ros.loops import plant_loop
from polode_ros.loops.plant_loop import plant_status, PlantLoop
from polode_ros.models import load_model
from polode_ros.params.settings import PLANT, plant_settings, resolve
from polode_ros.simulation.simulate import Plant
import pytest


def _loop(model='half_car_dass', **given):
    mech = load_model(model)
    values = resolve(PLANT, dict({'model': model}, **given))
    counts = {'divergences': 0, 'clock_resyncs': 0}
    return PlantLoop(mech, values, plant_settings(mech, values), counts, 0), values


def test_a_finite_lockstep_run_is_the_offline_plant():
    loop, v = _loop(timing_mode='lockstep', duration=0.5)
    ref = Plant(loop.mech, 0.5, v['step'], loop.force_law, v['control_period'])
    u = loop.cfg['passive']
    while not loop.finished:
        assert loop.advance(loop.applied_damping(u)) and ref.advance(u)
        assert loop.plant.t_ns == ref.t_ns
        np.testing.assert_array_equal(loop.plant.x, ref.x)
    assert loop.plant.t_ns == int(0.5e9)


def test_realtime_blocks_chain_into_the_one_long_run(monkeypatch):
    # blocks of 0.05 s chained over 0.3 s: each continues the last exactly (same steps, same
    # starting state and dependent coordinates), so the states are those of one plant
    monkeypatch.setattr(plant_loop, 'REALTIME_BLOCK', 0.05)
    loop, v = _loop()
    assert loop.end_ns is None
    ref = Plant(loop.mech, 0.3, v['step'], loop.force_law, v['control_period'])
    u = loop.cfg['passive']
    blocks, plant = 1, loop.plant
    for _ in range(int(round(0.3 / v['control_period']))):
        assert loop.advance(u) and ref.advance(u)
        blocks, plant = blocks + (loop.plant is not plant), loop.plant
        np.testing.assert_allclose(loop.plant.x, ref.x, rtol=0, atol=1e-12)
    assert blocks == 7 and loop.plant.t_ns == ref.t_ns      # 6 blocks done, the 7th begun


def test_realtime_stamps_keep_the_period_grid_and_resync_past_the_lag():
    loop, v = _loop()
    period = loop.period_ns
    t0 = 1_000_000_000_000
    assert loop.stamp_ns(t0) == t0
    loop.advance(loop.cfg['passive'])
    # the clock a little late or early: the stamp stays on the grid
    assert loop.stamp_ns(t0 + period + 3_000_000) == t0 + period
    assert loop.counts['clock_resyncs'] == 0
    loop.advance(loop.cfg['passive'])
    late = t0 + 2 * period + int(plant_loop.RESYNC * 1e9) + 1
    assert loop.stamp_ns(late) == late and loop.counts['clock_resyncs'] == 1


def test_lockstep_stamps_are_simulated_time():
    loop, _ = _loop(timing_mode='lockstep', duration=1.0)
    loop.advance(loop.cfg['passive'])
    assert loop.stamp_ns(123) == loop.plant.t_ns == loop.period_ns


def test_the_hold_damping_is_applied_until_hold_until():
    loop, v = _loop(hold_damping=[0.0, 50000.0], hold_until=0.01)
    u = np.array([2000.0, 3000.0])
    np.testing.assert_array_equal(loop.applied_damping(u), [2000.0, 50000.0])
    while loop.plant.t < 0.01:
        loop.advance(u)
    np.testing.assert_array_equal(loop.applied_damping(u), u)


@pytest.mark.parametrize('action', ['reset', 'hold'])
def test_a_divergence_starts_the_next_period_as_on_divergence_says(action):
    loop, v = _loop(on_divergence=action)
    for _ in range(3):
        loop.advance(loop.cfg['passive'])
    t_last = loop.plant.t_ns
    position = list(loop.full_state()[0])
    loop.plant.failure = 'a wheel tilted past its range'
    failure, did = loop.diverged(t_last, position)
    assert (failure, did) == ('a wheel tilted past its range', action)
    assert loop.counts['divergences'] == 1 and loop.first_divergence_s == pytest.approx(
        3 * v['control_period'])
    assert loop.plant.t_ns == t_last + loop.period_ns          # stamps keep increasing
    assert loop.held == (action == 'hold')
    if action == 'reset':                                       # from rest again
        np.testing.assert_array_equal(loop.plant.x[:loop.mech.ni],
                                      loop.mech.q0[loop.mech.ind])
    else:
        np.testing.assert_allclose(loop.full_state()[0], position, atol=1e-12)


def test_an_ideal_damper_applies_its_command_and_an_mr_one_its_t_over_l_dot():
    loop, _ = _loop()
    u = np.array([2000.0, 3000.0])
    force, applied = loop.damper_forces(u)
    assert force is None and applied is u
    mr, _ = _loop('half_car_dass_tires_mr', actuator='mr', step=0.00025)
    mr.full_state()
    force, applied = mr.damper_forces(mr.cfg['passive'])
    assert force.shape == applied.shape == (len(mr.mech.dampers),)
    assert np.all(np.isfinite(applied)) and np.all(applied >= 0)


def test_sensors_are_sampled_at_the_steps_and_delivered_after_their_latency():
    loop, v = _loop('half_car_dass_tires', sensors='sensors')
    stamps = []
    for _ in range(20):
        loop.advance(loop.cfg['passive'])
        got = loop.readings()
        assert all(r.stamp_ns <= loop.plant.t_ns for r in got)
        stamps += [(r.sensor, r.stamp_ns) for r in got]
    imu = [t for s, t in stamps if s == 'imu']
    assert imu == sorted(imu) and len(imu) >= 0.1 * 500 - 2     # 0.1 s of a 500 Hz IMU


def test_the_status_says_the_worst_of_what_happened():
    quiet = {'commands_other_publisher': 0, 'timeouts': 0, 'commands_rejected': 0,
             'commands_foreign': 0, 'commands_oversize': 0}
    assert plant_status(quiet, 1, False, False, None) == ('OK', 'running')
    level, text = plant_status(dict(quiet, timeouts=2, commands_rejected=3), 1, False, False,
                               None)
    assert level == 'WARN' and text == 'command timeouts; 3 commands refused'
    assert plant_status(quiet, 2, False, False, None)[1].startswith('2 command publishers')
    assert plant_status(quiet, 1, True, False, None)[0] == 'ERROR'
    assert plant_status(quiet, 1, True, True, 'left its range; hold') == (
        'ERROR', 'left its range; hold')
