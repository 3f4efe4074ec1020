# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The controller's model of an actuator lag: its prediction, its compensation, its use."""

import numpy as np
from polode_ros.control.actuator import ActuatorLag
from polode_ros.control.factory import build_controller
from polode_ros.errors import ConfigError
from polode_ros.models import load_model, load_variant
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest

TAU, PERIOD = 0.02, 0.005


def test_the_prediction_is_the_lagged_dampers_own_response():
    """The estimate after a held command equals the lagged_damper element's state."""
    plant = load_variant('half_car_dass', {'type': 'lagged_damper', 'time_constant': TAU},
                         'lag20ms')
    force = SineForce(len(plant.forces), 0, 0.0, 1.0)
    u = np.array([40000.0, 8000.0])
    traj = simulate(plant, 0.1, 0.0001, force, ConstantDamping(u), control_period=PERIOD)
    lag = ActuatorLag(TAU, PERIOD, plant.u_min, plant.u_max, compensate=False)
    lag.reset(plant.u_nominal)
    k = plant.state_labels.index('u_L.c') + 2 * plant.ni
    for step in range(1, 21):            # 20 periods, the command held
        lag.command(u)
        c_plant = traj.x[step * 50, [k, k + 1]]
        # the plant integrates the lag (ROS2, 0.1 ms): the closed form to its accuracy
        assert np.allclose(lag.applied, c_plant, rtol=5e-5), step


def test_compensation_lands_on_the_decision_at_the_periods_end_within_reach():
    lag = ActuatorLag(TAU, PERIOD, [1000.0, 1000.0], [50000.0, 50000.0])
    lag.reset([5000.0, 5000.0])
    u = lag.command([8000.0, 4500.0])
    assert np.allclose(lag.applied, [8000.0, 4500.0])
    d = np.exp(-PERIOD / TAU)
    assert np.allclose(u, (np.array([8000.0, 4500.0]) - 5000.0 * d) / (1 - d))
    # beyond reach in one period: the bound, and the estimate short of the decision
    u = lag.command([50000.0, 1000.0])
    assert np.array_equal(u, [50000.0, 1000.0])
    assert lag.applied[0] < 50000.0 and lag.applied[1] > 1000.0
    # a measured damping replaces the estimate for the next decision only
    lag.measure([20000.0, 2000.0])
    assert np.array_equal(lag.current(), [20000.0, 2000.0])
    lag.measure([np.nan, 2000.0])                 # not finite: ignored
    lag.command([20000.0, 2000.0])
    assert np.allclose(lag.applied, [20000.0, 2000.0])


def test_a_lag_aware_lqr_linearizes_about_the_applied_damping_and_stays_in_bounds():
    mech = load_model('half_car_dass')
    spec = {'type': 'lqr', 'q_weights': {'phi': 1e4, 'phi_dot': 400.0},
            'actuator': {'time_constant': TAU, 'period': PERIOD}}
    ctl = build_controller(mech, spec)
    x = np.concatenate([mech.q0[mech.ind], np.full(mech.ni, 0.05)])
    assert np.array_equal(ctl.u_lin(), ctl.pre_damping)
    cmd = ctl.step(0.0, x, np.array([2000.0]))
    assert np.all(cmd.u >= ctl.u_min) and np.all(cmd.u <= ctl.u_max)
    assert 'wanted' in cmd.info
    assert np.allclose(ctl.u_lin(), ctl.actuator.applied)
    # the lag's estimate, not the command, is what the next step linearizes about
    assert not np.allclose(ctl.u_lin(), cmd.u) or np.allclose(cmd.u, cmd.info['wanted'])
    ctl.reset()
    assert np.array_equal(ctl.actuator.applied, ctl.pre_damping)


@pytest.mark.parametrize('lag, key', [({'time_constant': 0.0, 'period': PERIOD},
                                       'time_constant'),
                                      ({'time_constant': 'fast', 'period': PERIOD},
                                       'time_constant'),
                                      ({'time_constant': TAU}, 'period'),
                                      ({'time_constant': TAU, 'period': PERIOD, 'x': 1},
                                       'actuator')])
def test_a_bad_actuator_spec_is_refused_with_its_key(lag, key):
    with pytest.raises(ConfigError) as err:
        build_controller(load_model('half_car_dass'), {'type': 'passive', 'actuator': lag})
    assert key in err.value.key
