# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The MPC: its QP is the finite-horizon discrete LQR; its solver; its commands' guarantees."""

from conftest import rng
import numpy as np
from polode_ros.control import mpc
from polode_ros.control.factory import build_controller
from polode_ros.errors import ConfigError
from polode_ros.models import load_model
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import simulate
import pytest
import scipy.linalg


def _problem(seed, nx=4, nu=2):
    g = rng(seed)
    a = g.standard_normal((nx, nx)) - 2.0 * np.eye(nx)
    b = g.standard_normal((nx, nu))
    c = g.standard_normal(nx)
    e0 = g.standard_normal(nx)
    q = np.diag(g.uniform(0.5, 2.0, nx))
    r = np.diag(g.uniform(0.5, 2.0, nu))
    return a, b, c, e0, q, r


def _dynamic_programming(ad, bd, cd, q, r, n, e0, terminal=None):
    """
    Return the finite-horizon discrete LQR's plan for the affine system (backward recursion).

    Cost sum_k=1..N e_k^T q e_k + sum_k=0..N-1 v_k^T r v_k (e_N weighed by ``terminal``
    (P, s) as e^T P e + 2 s^T e when given); value V_k(e) = e^T P e + 2 s^T e.
    """
    p, s = (q.copy(), np.zeros(len(e0))) if terminal is None else terminal
    gains = []
    for k in range(n - 1, -1, -1):
        m = r + bd.T @ p @ bd
        gain = np.linalg.solve(m, bd.T @ p @ ad)
        offset = np.linalg.solve(m, bd.T @ (p @ cd + s))
        gains.append((gain, offset))
        closed = ad - bd @ gain
        # with the optimal gain, K^T R K + Acl^T P Acl = A^T P Acl and the linear term's
        # K^T R o + Acl^T (P d + s) = A^T (P d + s), d = c - B o
        s_next = ad.T @ (p @ (cd - bd @ offset) + s)
        p_next = ad.T @ p @ closed
        stage = q if k >= 1 else np.zeros_like(q)
        p, s = stage + p_next, s_next
    plan, e = [], e0.copy()
    for gain, offset in reversed(gains):
        v = -gain @ e - offset
        plan.append(v)
        e = ad @ e + bd @ v + cd
    return np.concatenate(plan)


@pytest.mark.parametrize('seed', range(3))
def test_the_condensed_qp_without_bounds_or_delta_u_is_the_finite_horizon_discrete_lqr(seed):
    a, b, c, e0, q, r = _problem(seed)
    h, n = 0.01, 12
    ad, bd, cd = mpc.discretize(a, b, c, h)
    # the zero-order hold: A_d = expm(A h), and the held input's and the drift's integrals
    assert np.allclose(ad, scipy.linalg.expm(a * h), rtol=1e-13, atol=1e-15)
    integral = np.linalg.solve(a, (ad - np.eye(len(a))))        # int_0^h expm(A s) ds
    assert np.allclose(bd, integral @ b, rtol=1e-10, atol=1e-14)
    assert np.allclose(cd, integral @ c, rtol=1e-10, atol=1e-14)
    hess, grad = mpc.condensed(ad, bd, cd, q, r, np.zeros_like(r), n, e0, np.zeros(2))
    plan = np.linalg.solve(hess, -grad)
    # two constructions of one optimum: linear algebra only, to rounding
    assert np.allclose(plan, _dynamic_programming(ad, bd, cd, q, r, n, e0), rtol=1e-9,
                       atol=1e-12)


def test_the_cost_to_go_is_the_limit_of_the_recursion_and_the_terminal_plan_the_lqrs():
    a, b, c, e0, q, r = _problem(4)
    ad, bd, cd = mpc.discretize(a, b, c, 0.01)
    p, s = mpc.cost_to_go(ad, bd, cd, q, r)
    # the recursion of the value's quadratic and linear parts, run to its fixed point
    pk, sk = np.zeros_like(q), np.zeros(len(e0))
    for _ in range(20000):
        m = r + bd.T @ pk @ bd
        gain = np.linalg.solve(m, bd.T @ pk @ ad)
        offset = np.linalg.solve(m, bd.T @ (pk @ cd + sk))
        pk, sk = q + ad.T @ pk @ (ad - bd @ gain), ad.T @ (pk @ (cd - bd @ offset) + sk)
    assert np.allclose(p, pk, rtol=1e-8) and np.allclose(s, sk, rtol=1e-8)
    hess, grad = mpc.condensed(ad, bd, cd, q, r, np.zeros_like(r), 8, e0, np.zeros(2), p, s)
    assert np.allclose(np.linalg.solve(hess, -grad),
                       _dynamic_programming(ad, bd, cd, q, r, 8, e0, (p, s)), rtol=1e-9,
                       atol=1e-12)


def _controller(**kw):
    mech = load_model('half_car_dass')
    return build_controller(mech, {'type': 'mpc', 'q_weights': {'phi': 1.0e4, 'phi_dot': 400.0},
                                   'horizon_steps': 6, **kw})


def test_osqp_returns_the_box_minimizer():
    ctl = _controller()
    n = ctl.horizon_steps * ctl.ctrl.size
    g = rng(7)
    root = g.standard_normal((n, n))
    hess = root @ root.T + n * np.eye(n)
    inside = g.uniform(0.3, 0.8, n)             # the unconstrained minimizer, inside the box
    plan, _ = ctl._solve(hess, -hess @ inside)
    # OSQP stops at residuals of mpc.EPS (absolute and relative, on O(1) values): the
    # minimizer's error is that over H's smallest eigenvalue (>= n here), so 1e-5 holds
    assert np.allclose(plan, inside, atol=1e-5)
    # with a diagonal H the box-constrained minimizer is the clipped unconstrained one
    ctl.solver = None
    target = g.uniform(-1.0, 2.0, n)
    diag = np.diag(g.uniform(1.0, 3.0, n))
    plan, _ = ctl._solve(diag, -diag @ target)
    assert np.allclose(plan, np.clip(target, np.tile(ctl.v_lo, ctl.horizon_steps), 1.0),
                       atol=1e-5)


def _run(ctl, duration=1.0):
    mech = ctl.mech
    log = []
    traj = simulate(mech, duration, 1e-3, SineForce(mech.n_inputs, 0, 2000.0, 1.2),
                    ctl.policy(log), control_period=0.005)
    return traj, log


def test_commands_are_finite_within_bounds_and_the_roll_is_damped():
    ctl = _controller(r_delta=0.1)
    traj, log = _run(ctl)
    u = np.array([cmd.u for _, cmd in log])
    assert np.all(np.isfinite(u))
    assert np.all((u >= ctl.u_min) & (u <= ctl.u_max))
    assert ctl.fallback_count <= 2             # the first states: the dampers at rest (B = 0)
    passive = build_controller(ctl.mech, {'type': 'passive', 'u': 'nominal'})
    ref, _ = _run(passive)
    phi = ctl.mech.independent.index('phi')
    # the MPC weighs the roll: it rolls less than the nominal damping on the paper's force
    assert np.sqrt(np.mean(traj.x[:, phi] ** 2)) < np.sqrt(np.mean(ref.x[:, phi] ** 2))


def test_a_solver_failure_is_the_fallback_counted(monkeypatch):
    monkeypatch.setattr(mpc, 'MAX_ITER', 1)     # OSQP stops unsolved at its first iteration
    ctl = _controller()
    _, log = _run(ctl, duration=0.2)
    reasons = [cmd.fallback for _, cmd in log if cmd.fallback]
    assert any('OSQP' in r for r in reasons)
    assert ctl.solver_failures > 0
    u = np.array([cmd.u for _, cmd in log])
    assert np.all(np.isfinite(u)) and np.all((u >= ctl.u_min) & (u <= ctl.u_max))


@pytest.mark.parametrize('key, value', [('horizon_steps', 0), ('horizon_steps', 2.5),
                                        ('period', -1.0), ('r_weight', 0.0),
                                        ('r_delta', -1.0)])
def test_bad_settings_are_refused_naming_the_key(key, value):
    with pytest.raises(ConfigError, match=key):
        _controller(**{key: value})


def test_the_solved_status_is_osqps():
    import osqp
    assert mpc.SOLVED == osqp.SolverStatus.OSQP_SOLVED
