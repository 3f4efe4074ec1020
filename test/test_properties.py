# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Property-based tests (hypothesis): no input makes a bad command or an unclosed mechanism."""

import os

from conftest import CONFIG
from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.control.slqr import SuccessiveLQR
from polode_ros.errors import ConstraintError
from polode_ros.mechanics.dynamics import Dynamics
from polode_ros.mechanics.mechanism import load_mechanism
from polode_ros.simulation.excitation import ConstantForce
from polode_ros.simulation.integrator import Ros2Integrator
import pytest

MODELS = {name: load_mechanism(os.path.join(CONFIG, f'{name}.yaml'))
          for name in ('half_car_dass', 'half_car_mdss')}
ANY_FLOAT = st.one_of(st.floats(-10, 10), st.floats(allow_nan=True, allow_infinity=True),
                      st.sampled_from([0.0, 1e-300, 1e6, -1e6, 3.0]))
SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def _controllers(mech):
    common = {'window': [-1e9, 1e9]}
    return [
        SuccessiveLQR(mech, {'phi': 1e4, 'phi_dot': 400.0}, riccati='care_warm', **common),
        SuccessiveLQR(mech, {'phi': 1e4, 'phi_dot': 400.0}, riccati='finite', horizon=0.5,
                      **common),
        build_controller(mech, {'type': 'skyhook', **common}),
        build_controller(mech, {'type': 'clipped_lqr', 'q_weights': {'phi': 1e4},
                                **common}),
    ]


CONTROLLERS = {name: _controllers(mech) for name, mech in MODELS.items()}


@pytest.mark.parametrize('model', sorted(MODELS))
@SETTINGS
@given(data=st.data())
def test_any_state_gives_a_finite_command_inside_the_bounds(model, data):
    mech = MODELS[model]
    nx = 2 * mech.ni
    x = np.array(data.draw(st.lists(ANY_FLOAT, min_size=nx, max_size=nx)))
    force = np.array(data.draw(st.lists(ANY_FLOAT, min_size=1, max_size=1)))
    t = data.draw(st.floats(-1e3, 1e3))
    for ctl in CONTROLLERS[model]:
        cmd = ctl.step(t, x, force)
        assert cmd.u.shape == (len(mech.dampers),)
        assert np.all(np.isfinite(cmd.u))
        assert np.all(cmd.u >= ctl.u_min) and np.all(cmd.u <= ctl.u_max)


@SETTINGS
@given(bounds=st.lists(st.tuples(st.floats(0.0, 1e5), st.floats(0.0, 1e5)), min_size=2,
                       max_size=2),
       x=st.lists(st.floats(-0.3, 0.3), min_size=2, max_size=2))
def test_any_bounds_are_respected(bounds, x):
    mech = MODELS['half_car_dass']
    lo = np.array([min(b) for b in bounds])
    hi = np.array([max(b) for b in bounds]) + 1.0
    ctl = SuccessiveLQR(mech, {'phi': 1e4, 'phi_dot': 400.0}, u_min=lo, u_max=hi,
                        window=[-1e9, 1e9])
    cmd = ctl.step(0.0, np.array(x), np.array([1000.0]))
    assert np.all(np.isfinite(cmd.u)) and np.all(cmd.u >= lo) and np.all(cmd.u <= hi)


@pytest.mark.parametrize('model', sorted(MODELS))
@SETTINGS
@given(data=st.data())
def test_a_step_keeps_the_links_closed_or_is_refused(model, data):
    mech = MODELS[model]
    dyn = Dynamics(mech)
    x0 = dyn.initial_state()
    dx = np.array(data.draw(st.lists(st.floats(-0.4, 0.4), min_size=x0.size,
                                     max_size=x0.size)))
    u = np.array(data.draw(st.lists(st.floats(1.0, 1e8), min_size=len(mech.dampers),
                                    max_size=len(mech.dampers))))
    f = data.draw(st.floats(-5e3, 5e3))
    integ = Ros2Integrator(dyn, 1e-3, ConstantForce([f]))
    try:
        x1 = integ.step(x0 + dx, 0.0, u)
    except ConstraintError:
        return                                         # refused, with a reason: allowed
    assert np.all(np.isfinite(x1))
    ev = dyn.evaluate(x1, np.array([f]))
    assert np.max(np.abs(mech.length_residual(ev.q))) < 1e-8
