# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The Plant and simulate(): blocks, range limits, zero-order hold, bad periods."""

import numpy as np
from polode_ros.errors import ConstraintError
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import ConstantDamping, Plant, simulate, steps_per_period
import pytest


def test_a_run_in_blocks_equals_one_run(dass):
    """A realtime plant continues in blocks: the same numbers as one long plant."""
    force = SineForce(1, 0, 2000.0, 0.71)
    one = Plant(dass, 2.0, 0.001, force, 0.005)
    first = Plant(dass, 1.0, 0.001, force, 0.005)
    while not one.done:
        one.advance(dass.u_nominal)
    while not first.done:
        first.advance(dass.u_nominal)
    second = first.continued(1.0)
    assert second.t_ns == first.t_ns == 1_000_000_000
    while not second.done:
        second.advance(dass.u_nominal)
    assert np.max(np.abs(second.x - one.x)) < 1e-12
    assert second.t == one.t == 2.0


def test_leaving_the_range_stops_the_run_and_says_when(mdss):
    """The MDSS with every damper at c0 sways over: the run ends with a dated failure."""
    force = SineForce(1, 0, 2000.0, 0.71)
    with pytest.raises(ConstraintError, match='left its range at t = '):
        simulate(mdss, 5.0, 0.001, force, ConstantDamping(mdss.u_nominal))
    traj = simulate(mdss, 5.0, 0.001, force, ConstantDamping(mdss.u_nominal),
                    stop_on_failure=True)
    assert traj.failure is not None and traj.t[-1] < 5.0
    k = mdss.coordinates.index('chi')
    q = mdss.solve_dependent(traj.x[-1:, :mdss.ni], traj.qd_guess[-1:])
    assert abs(q[0, k]) <= 0.6 + 1e-9           # the kept samples are inside the range


def test_policy_is_held_between_control_instants(dass):
    calls = []

    def policy(t, x):
        calls.append(t)
        return dass.u_nominal * (1.0 + len(calls) % 2)
    traj = simulate(dass, 0.1, 0.001, SineForce(1, 0, 100.0, 1.0), policy,
                    control_period=0.01)
    assert len(calls) == 10
    assert np.allclose(np.diff(calls), 0.01)
    assert np.all(traj.u[:10] == traj.u[0]) and np.any(traj.u[10] != traj.u[0])


def test_control_period_must_be_a_multiple_of_the_step():
    assert steps_per_period(0.005, 0.001) == 5
    with pytest.raises(ValueError, match='whole multiple'):
        steps_per_period(0.0055, 0.001)


def test_a_force_law_with_fewer_inputs_than_the_model_is_refused():
    from polode_ros.errors import ConfigError
    from polode_ros.models import load_model
    mech = load_model('half_car_dass_tires')        # F, a_y and the road under each wheel
    with pytest.raises(ConfigError, match=f'gives 1 inputs a step, .* takes {mech.n_inputs}'):
        Plant(mech, 0.1, 0.001, SineForce(1, 0, 2000.0, 0.7), 0.005)
    Plant(mech, 0.1, 0.001, SineForce(mech.n_inputs, 0, 2000.0, 0.7), 0.005)
