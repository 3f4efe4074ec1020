# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The successive-linearization LQR: its formula, its guarantees on every command."""

from conftest import rng
import control
import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.control.slqr import HoldReference, SuccessiveLQR
from polode_ros.mechanics.diagnostics import linearize
from polode_ros.mechanics.dynamics import Dynamics
import pytest

Q_DASS = {'phi': 1.0e4, 'phi_dot': 400.0}
Q_MDSS = {'phi': 1.0e4, 'phi_dot': 400.0, 'x_G_dot': 400.0, 'y_G_dot': 400.0}


def test_command_is_the_corrected_formula_with_python_control_gains(dass):
    """Check u = u_r - R^-1 B^T (S x~ + p) (DESIGN §6) with S, K from python-control."""
    ctl = SuccessiveLQR(dass, Q_DASS, r_weight=2.0, riccati='care')
    x = np.array([0.03, 0.2])
    force = np.array([1500.0])
    cmd = ctl.step(0.0, x, force)
    a_mat, b_mat, ypf = linearize(dass, x, ctl.pre_damping, force)
    b_s = b_mat * dass.u_max
    q = np.diag([Q_DASS['phi'], Q_DASS['phi_dot']])
    k, s, _ = control.lqr(a_mat, b_s, q, 2.0 * np.eye(2))
    ev = Dynamics(dass).evaluate(x, force)
    ybar = ev.phi[0] + ev.y[0] + a_mat @ (np.zeros(2) - x)       # u_r = 0: x_r at rest
    ac = a_mat - b_s @ k
    p = np.linalg.solve(ac.T, -s @ ybar)
    demand = -(k @ x + (b_s.T @ p) / 2.0) * dass.u_max
    assert np.allclose(cmd.u, np.clip(demand, dass.u_min, dass.u_max), rtol=1e-7)
    assert cmd.fallback is None


@pytest.mark.parametrize('riccati', ['care', 'care_warm', 'finite'])
def test_random_states_never_give_a_bad_command(dass, mdss, riccati):
    g = rng(12)
    for mech, qw, hold in ((dass, Q_DASS, []), (mdss, Q_MDSS, ['x_G', 'y_G'])):
        ctl = SuccessiveLQR(mech, qw, reference=HoldReference(mech, hold), riccati=riccati,
                            horizon=0.5)
        for k in range(60):
            x = np.concatenate([mech.q0[mech.ind], np.zeros(mech.ni)])
            kind = k % 6
            if kind == 0:
                x[:mech.ni] += g.uniform(-0.04, 0.04, mech.ni)      # at rest: B = 0
            elif kind == 1:
                x += np.concatenate([g.uniform(-0.04, 0.04, mech.ni),
                                     g.uniform(-1, 1, mech.ni)])
            elif kind == 2:
                x[mech.independent.index('phi')] = g.choice([-3.0, 3.0])   # absurd roll
                x[mech.ni:] = g.uniform(-1, 1, mech.ni)
            elif kind == 3:
                x[mech.ni:] = g.choice([-1e6, 1e6], mech.ni)
            elif kind == 4:
                x[g.integers(mech.nx)] = g.choice([np.nan, np.inf, -np.inf])
            else:
                x[mech.ni:] = g.uniform(-1e-7, 1e-7, mech.ni)
            force = np.array([g.uniform(-5e3, 5e3)])
            cmd = ctl.step(float(k) * 0.005, x, force)
            assert np.all(np.isfinite(cmd.u))
            assert np.all(cmd.u >= ctl.u_min) and np.all(cmd.u <= ctl.u_max)
            if kind in (0, 4, 5):
                assert cmd.fallback is not None        # reported, not silent
            if kind == 2:
                assert cmd.fallback is not None


def test_fallback_and_window(dass):
    ctl = build_controller(dass, {'type': 'lqr', 'q_weights': Q_DASS, 'window': [5.0, 15.0],
                                  'fallback': {'u_L': 20000.0, 'u_R': 20000.0}})
    before = ctl.step(1.0, np.array([0.01, 0.3]), np.zeros(1))
    assert not before.active and np.all(before.u == 20000.0)
    at_rest = ctl.step(6.0, np.array([0.01, 0.0]), np.zeros(1))
    assert at_rest.fallback.startswith('no authority') and np.all(at_rest.u == 20000.0)
    assert ctl.fallback_count == 1


def test_held_dampers_stay_held(mdss):
    ctl = build_controller(mdss, {'type': 'lqr', 'q_weights': Q_MDSS,
                                  'reference_hold': ['x_G', 'y_G'],
                                  'bounds': {'u_L1': [1e8, 1e8], 'u_R1': [1e8, 1e8]}})
    x = np.concatenate([mdss.q0[mdss.ind], [0.01, -0.005, 0.2]])
    cmd = ctl.step(0.0, x, np.array([800.0]))
    assert cmd.u[0] == 1e8 and cmd.u[1] == 1e8
    assert np.all((cmd.u[2:] >= 1e3) & (cmd.u[2:] <= 5e4))


def _trajectory_states(n=40):
    """States along a rolling motion, 1 ms apart: what a 1 kHz loop feeds the controller."""
    t = np.arange(n) * 1e-3
    return [(tk, np.array([0.03 * np.sin(4.4 * tk + 0.3), 0.13 * np.cos(4.4 * tk + 0.3)]))
            for tk in t]


def test_step_budget_uses_the_last_good_gain_and_counts_each_miss(dass):
    """A step without room for a solve reuses the last S on the new linearization, counted."""
    force = np.array([1500.0])
    tight = SuccessiveLQR(dass, Q_DASS, riccati='care_warm', step_budget=1e-12)
    free = SuccessiveLQR(dass, Q_DASS, riccati='care_warm')
    paths = []
    for t, x in _trajectory_states():
        cmd = tight.step(t, x, force)
        ref = free.step(t, x, force)
        assert cmd.fallback is None and np.all(np.isfinite(cmd.u))
        assert np.all((tight.u_min <= cmd.u) & (cmd.u <= tight.u_max))
        paths.append(cmd.info['riccati_path'])
        # the last good gain's command is close to the solved one 1 ms later
        assert np.allclose(cmd.u, ref.u, rtol=0.05, atol=0.01 * dass.u_max.max())
    # the first step has no last gain: it solves; then three misses and one full solve
    assert paths[0] != 'last_gain'
    assert paths[1:5] == ['last_gain'] * 3 + [paths[4]] and paths[4] != 'last_gain'
    assert tight.deadline_misses == paths.count('last_gain') > 0
    assert free.deadline_misses == 0


def test_a_generous_budget_changes_no_command(dass):
    """Within its budget the step is the warm solve: the same commands as without one."""
    force = np.array([1500.0])
    roomy = SuccessiveLQR(dass, Q_DASS, riccati='care_warm', step_budget=1.0)
    free = SuccessiveLQR(dass, Q_DASS, riccati='care_warm')
    for t, x in _trajectory_states(20):
        a, b = roomy.step(t, x, force), free.step(t, x, force)
        assert np.allclose(a.u, b.u, rtol=1e-9, atol=1e-6)
    assert roomy.deadline_misses == 0
