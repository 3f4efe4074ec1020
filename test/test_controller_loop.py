# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The controller's bookkeeping without ROS: period, gaps, step times, status, diagnostics."""

from types import SimpleNamespace

import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.loops.controller_loop import (command_values, controller_status,
                                              motion_values, StatePeriod, StepTimes, warm_up)
from polode_ros.mechanics import diagnostics as diag
from polode_ros.models import load_model
from polode_ros.params.settings import CONTROLLER, controller_spec, resolve
import pytest

PERIOD = 5_000_000


def _counts():
    return {'state_gaps': 0, 'states_missed': 0}


def test_the_period_is_the_shortest_interval_first_then_a_low_percentile():
    counts = _counts()
    period = StatePeriod(counts)
    period.add(None, 0, 0.5)
    assert period.period_ns is None
    # a late tick then an early one: 7 ms and 3 ms, then the grid again
    stamps = [0, 7_000_000, 10_000_000] + [10_000_000 + k * PERIOD for k in range(1, 40)]
    for a, b in zip(stamps, stamps[1:]):
        period.add(a, b, 0.5)
    assert period.n_intervals == len(stamps) - 1
    assert period.period_ns == PERIOD          # the 20th percentile of the window
    # the first intervals take the shortest (3 ms): the 5 ms ones until the 8th look like
    # gaps of one state (the price of seeing a lost state at once); from the 8th on, none
    assert counts['state_gaps'] == counts['states_missed'] <= 7 - 2


def test_missing_states_are_counted_less_those_superseded_and_at_most_the_timeout():
    counts = _counts()
    period = StatePeriod(counts)
    for k in range(8):
        period.add(k * PERIOD, (k + 1) * PERIOD, 0.5)
    last = 8 * PERIOD
    period.add(last, last + 4 * PERIOD, 0.5)         # three missing
    assert counts == {'state_gaps': 1, 'states_missed': 3}
    period.skipped = 2                               # two of the next gap's came, superseded
    period.add(last + 4 * PERIOD, last + 8 * PERIOD, 0.5)
    assert counts == {'state_gaps': 2, 'states_missed': 4}
    period.add(last + 8 * PERIOD, last + 1008 * PERIOD, 0.05)    # a silence: 10 at most
    assert counts == {'state_gaps': 3, 'states_missed': 14}
    period.reset()
    assert period.period_ns is None and period.n_intervals == 0


def test_a_step_is_late_past_its_deadline_in_periods():
    times = StepTimes()
    assert not times.step(4000.0, None, 0.9)             # no period yet: never late
    assert not times.step(4000.0, PERIOD, 0.9)           # 4 ms of a 4.5 ms deadline
    assert times.step(4600.0, PERIOD, 0.9)
    times.solve_us.extend([100.0, 200.0, 300.0])
    got = times.values()
    assert got['solve_time_us_median'] == '200.0' and got['step_time_us_max'] == '4600.0'


def test_the_status_says_the_worst_of_what_happened():
    quiet = {'states_other_publisher': 0, 'rejected_time': 0, 'states_oversize': 0}
    ok = SimpleNamespace(fallback='')
    assert controller_status(quiet, 1, ok, False, False) == ('OK', 'controlling')
    assert controller_status(quiet, 1, None, False, False) == ('WARN', 'no state yet')
    level, text = controller_status(dict(quiet, rejected_time=2), 1,
                                    SimpleNamespace(fallback='links cannot close'), False,
                                    False)
    assert level == 'WARN' and text == 'fallback: links cannot close; 2 states rejected'
    assert controller_status(quiet, 1, ok, True, False) == ('ERROR',
                                                            'state stale: fallback damping')
    assert controller_status(quiet, 1, ok, True, True)[1].startswith('state source has no')


def test_the_motion_figures_are_the_papers_closed_forms():
    mech = load_model('half_car_dass')
    q, qdot = mech.q0.copy(), np.zeros(mech.n)
    qdot[mech.coordinates.index('phi')] = 0.1            # a pure roll rate about G
    qdot[mech.coordinates.index('x_G')] = 0.02
    got = motion_values(mech, q, qdot)
    x_g, v_g, angle, omega = diag.body_motion(mech, q, qdot)
    # eq. 1: the dynamic instant centre is where the body's velocity vanishes
    point = np.array([float(got['roll_centre_x_m']), float(got['roll_centre_y_m'])])
    v_point = v_g[:2] + omega * np.array([-(point[1] - x_g[1]), point[0] - x_g[0]])
    assert got['roll_centre_valid'] and np.allclose(v_point, 0, atol=1e-5)
    # eq. 2's J33_eq: the parallel-axis theorem about that point
    body, _ = mech.bodies[mech.diagnostics_body]
    d2 = float(np.sum((point - x_g[:2]) ** 2))
    j33 = diag.body_inertia_tensor(body)[2, 2] + body.mass * d2
    assert float(got['J33_eq_kg_m2']) == pytest.approx(j33, rel=1e-5)


def test_the_last_decision_and_the_warm_up_leave_the_controller_as_new():
    mech = load_model('half_car_dass')
    values = resolve(CONTROLLER, {'model': 'half_car_dass'})
    ctl = build_controller(mech, controller_spec(mech, values), 'test')
    warm_up(ctl)
    assert ctl.commands == 0 and ctl.fallback_count == 0
    x = np.concatenate([mech.q0[mech.ind], np.full(mech.ni, 0.05)])
    cmd = ctl.step(6.0, x, np.zeros(len(mech.forces)))
    got = command_values(mech, cmd)
    assert got['active'] is True and got['fallback'] == 'none'
    assert set(got['saturated'].split(',')) - {''} <= set(mech.dampers)
