# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A damper behind a first-order lag: an internal state in x, the step, the linearization."""

import os

from conftest import CONFIG
import numpy as np
from polode_ros.control.slqr import SuccessiveLQR
from polode_ros.mechanics.dynamics import Dynamics
from polode_ros.mechanics.mechanism import Mechanism, resolve_preloads
from polode_ros.mechanics.spec import parse_mechanism
from polode_ros.simulation.excitation import ConstantForce, SineForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest
from test_dynamics import power_balance
import yaml

TAU = 0.01


def lagged_dass(tau=TAU):
    """Return the DASS with both dampers behind a lag of ``tau`` s."""
    with open(os.path.join(CONFIG, 'half_car_dass.yaml'), encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    for d in data['dampers']:
        d['type'] = 'lagged_damper'
        d['time_constant'] = tau
    return resolve_preloads(Mechanism(parse_mechanism(
        data, os.path.join(CONFIG, 'half_car_dass.yaml'))))


@pytest.fixture(scope='module')
def lagged():
    return lagged_dass()


def test_the_state_carries_the_applied_coefficients(lagged):
    assert lagged.nz == 2 and lagged.nx == 2 * lagged.ni + 2
    assert lagged.state_labels == ['u_L.c', 'u_R.c']
    x0 = Dynamics(lagged).initial_state()
    assert np.array_equal(x0[2 * lagged.ni:], lagged.u_nominal)


def test_a_step_command_is_followed_as_the_closed_form(lagged):
    """At rest the coefficient obeys tau c' = u - c: c(t) = u + (c0 - u) exp(-t / tau)."""
    u = np.array([50000.0, 20000.0])
    errs = []
    for h in (1e-3, 5e-4):
        traj = simulate(lagged, 0.1, h, ConstantForce([0.0]), ConstantDamping(u))
        c = traj.x[:, 2 * lagged.ni:]
        exact = u + (lagged.u_nominal - u) * np.exp(-traj.t[:, None] / TAU)
        errs.append(np.max(np.abs(c - exact)) / np.max(np.abs(u - lagged.u_nominal)))
        assert np.max(np.abs(traj.x[:, :2 * lagged.ni])) < 1e-9    # equilibrium: no motion
    assert errs[0] < 5e-3 and 3.0 < errs[0] / errs[1] < 5.0     # second order


def test_second_order_with_a_lag_as_stiff_as_the_step(lagged):
    """With tau = 2 h the lag's block in W keeps the step stable and second order."""
    mech = lagged_dass(tau=0.004)
    force = SineForce(1, 0, 2000.0, 0.7)
    u = np.array([40000.0, 2000.0])
    ref = simulate(mech, 1.0, 2.5e-4, force, ConstantDamping(u), record_every=8)
    errs = []
    for h, every in ((0.002, 1), (0.001, 2)):
        traj = simulate(mech, 1.0, h, force, ConstantDamping(u), record_every=every)
        errs.append(np.max(np.abs(traj.x[:, 0] - ref.x[:, 0])))     # both every 2 ms
    assert 3.0 < errs[0] / errs[1] < 5.0


def test_a_tiny_lag_is_the_ideal_damper(dass):
    force = SineForce(1, 0, 2000.0, 0.7)
    u = dass.u_nominal
    ideal = simulate(dass, 2.0, 1e-3, force, ConstantDamping(u), record_every=10)
    fast = simulate(lagged_dass(1e-6), 2.0, 1e-3, force, ConstantDamping(u), record_every=10)
    amp = np.max(np.abs(ideal.x[:, 0]))
    assert np.max(np.abs(fast.x[:, 0] - ideal.x[:, 0])) < 1e-4 * amp


def test_linearization_covers_the_internal_states(lagged):
    dyn = Dynamics(lagged)
    x = dyn.initial_state()
    x[:2] = [0.02, 0.3]
    x[2:] = [4000.0, 30000.0]
    u = np.array([1000.0, 50000.0])
    a_mat, ev = dyn.jacobian(x, u, np.zeros(1))
    fd = np.empty_like(a_mat)
    for j in range(lagged.nx):
        e = np.zeros(lagged.nx)
        e[j] = 1e-6 * max(1.0, abs(x[j]))
        fd[:, j] = (dyn.f(x + e, u, np.zeros(1)) - dyn.f(x - e, u, np.zeros(1))) / (2 * e[j])
    assert np.allclose(a_mat, fd, rtol=1e-6, atol=1e-9)
    assert np.allclose(np.diag(a_mat)[2:], -1.0 / TAU)
    # B: the command reaches the motion only through the lag
    assert np.allclose(ev.theta[0][2:], np.eye(2) / TAU)
    assert np.all(ev.theta[0][:2] == 0.0)


def test_power_balance_with_internal_states(lagged):
    x = Dynamics(lagged).initial_state()
    x[:2] = [0.03, -0.4]
    x[2:] = [2000.0, 45000.0]
    rate, balance, rep = power_balance(lagged, x, np.array([3000.0, 1000.0]), np.array([500.0]))
    assert rep.dissipation[0].sum() > 0.0
    assert abs(rate - balance) < 1e-6 * (abs(rep.external[0]) + rep.dissipation[0].sum())


def test_the_paper_controller_runs_on_it(lagged):
    ctl = SuccessiveLQR(lagged, {'phi': 1e4, 'phi_dot': 400.0}, window=[-1e9, 1e9])
    force = SineForce(1, 0, 2000.0, 0.7)
    log = []
    traj = simulate(lagged, 3.0, 1e-3, force, ctl.policy(log), control_period=0.005)
    assert sum(1 for _, c in log if c.fallback) < 0.02 * len(log)     # it commands
    assert traj.failure is None
    assert np.all((traj.u >= lagged.u_min) & (traj.u <= lagged.u_max))
    assert np.ptp(traj.u) > 0.0                            # it does command, not fall back
