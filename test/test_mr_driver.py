# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""MR driver: the inverse model's round trip, current bounds under bad commands, the lag."""

import numpy as np
from polode_ros.control.mr_driver import _force, MRDriver
from polode_ros.errors import PolodeError
from polode_ros.mechanics.dynamics import Dynamics, report
from polode_ros.models import load_model
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import simulate
import pytest


@pytest.fixture(scope='module')
def mech():
    return load_model('half_car_dass_tires_mr')


@pytest.mark.parametrize('seed', range(8))
def test_the_force_of_the_computed_current_is_the_wanted_one_within_reach(mech, seed):
    rng = np.random.default_rng(seed)
    drv = MRDriver(mech)
    for j in range(2):
        drv.states[j] = np.array([rng.normal(0.0, 0.004), rng.normal(0.0, 0.01), 0.0])
        ldot = rng.choice([-1.0, 1.0]) * rng.uniform(0.02, 0.4)
        f0 = _force(drv.p[j], ldot, drv.states[j], 0.0)[0]
        f1 = _force(drv.p[j], ldot, drv.states[j], 2.0)[0]
        for share in (0.1, 0.5, 0.9):                    # inside the reach
            want = f0 + share * (f1 - f0)
            i = drv.target_current(j, want, ldot)
            assert 0.0 < i < 2.0
            got = _force(drv.p[j], ldot, drv.states[j], i)[0]
            assert got == pytest.approx(want, rel=1e-9)
        for want, end in ((f1 + np.sign(f1 - f0) * 500.0, 2.0),     # beyond the reach
                          (f0 - np.sign(f1 - f0) * 500.0, 0.0)):
            assert drv.target_current(j, want, ldot) == end


@pytest.mark.parametrize('command, safe', [
    ([float('nan'), 1000.0], True), ([-5.0, 1000.0], True), ([1000.0], True),
    ([1e12, 1e12], False), ([0.0, 0.0], False), ([float('inf'), 1.0], True)])
def test_bad_commands_give_currents_in_bounds(mech, command, safe):
    for mode, level in (('zero', 0.0), ('fixed', 0.7)):
        drv = MRDriver(mech, fail_safe=mode, fail_safe_current=level)
        out = drv.step(command, [0.1, -0.1], 0.005)
        assert np.all(np.isfinite(out.current)) and np.all(np.isfinite(out.expected_damping))
        assert np.all(out.current >= 0.0) and np.all(out.current <= mech.u_max)
        assert out.fail_safe == safe and drv.counts['fail_safe'] == int(safe)
        if safe:
            assert np.all(out.current == level)


@pytest.mark.parametrize('damping', [1e12, 2.5e20, 1e21, 1e300, np.finfo(float).max])
def test_a_huge_finite_command_asks_for_the_hardest_current_without_overflow(mech, damping):
    import warnings
    drv = MRDriver(mech, compensate_lag=False)
    with warnings.catch_warnings(), np.errstate(all='raise'):
        warnings.simplefilter('error')
        # at 0.3 m/s the force wanted is beyond any current's: the end on its side, i_max
        # (from 2.5e20 N s/m on the two ends' misses rounded to one number, and 0 A came)
        out = drv.step([damping, damping], [0.3, -0.3], 0.005)
    np.testing.assert_array_equal(out.current, mech.u_max)
    assert not out.fail_safe and drv.counts['saturated'] >= 1


def test_lag_compensation_lands_on_the_target_at_the_periods_end(mech):
    for compensate in (True, False):
        drv = MRDriver(mech, compensate_lag=compensate)
        out = drv.step([8000.0, 8000.0], [0.1, 0.1], 0.005)
        landed = drv.applied_current()
        assert np.all(out.target > 0.1) and not np.any(out.saturated)
        if compensate:
            assert np.all(out.current > out.target)            # a kick above the target
            assert np.allclose(landed, out.target, rtol=1e-12)
        else:
            assert np.all(out.current == out.target)
            assert np.all(landed < 0.5 * out.target)           # 5 ms of a 10 ms lag
    # a target the coil cannot reach in one period: the kick is clipped, and counted
    drv = MRDriver(mech)
    out = drv.step([40000.0, 40000.0], [0.1, 0.1], 0.005)
    assert np.all(out.current == mech.u_max) and np.all(out.saturated)
    assert drv.counts['saturated'] == 1


def test_the_plant_realizes_the_damping_the_driver_expects(mech):
    # the driver in the loop of the MR plant: a constant 20 kN s/m wanted, the elongation
    # rates from the plant's state, the currents applied through the coil lag
    drv = MRDriver(mech)
    rows = [mech.elements.index(d) for d in mech.dampers]
    wanted = np.array([20000.0, 20000.0])
    log = []

    dyn = Dynamics(mech)

    def policy(t, x):
        ev = dyn.evaluate(x, np.zeros(mech.n_inputs))      # the measured strut rates
        rep = report(mech, ev.q, ev.qdot, np.zeros((1, 2)), x[None],
                     np.zeros((1, mech.n_inputs)))
        out = drv.step(wanted, rep.rates[0, rows], 0.005)
        log.append((t, out.expected_damping.copy()))
        return out.current
    traj = simulate(mech, 3.0, 1e-3, SineForce(mech.n_inputs, 0, 2000.0, 1.2), policy,
                    control_period=0.005)
    assert traj.failure is None
    s = series(traj)
    rep = report(mech, s['q'], s['qdot'], traj.u, traj.x, traj.force)
    t = traj.t
    ldot, force = rep.rates[:, rows], rep.tension[:, rows]
    moving = (t > 1.0) & np.all(np.abs(ldot) > 0.03, axis=1)
    realized = (np.sum(force[moving] * ldot[moving], axis=0)
                / np.sum(ldot[moving] ** 2, axis=0))
    assert np.all(np.abs(realized / wanted - 1.0) < 0.1), realized
    assert np.all(traj.u >= 0.0) and np.all(traj.u <= mech.u_max)


def test_a_model_without_mr_dampers_is_refused():
    with pytest.raises(PolodeError, match='mr_damper'):
        MRDriver(load_model('half_car_dass'))
