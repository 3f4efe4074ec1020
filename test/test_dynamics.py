# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Reduced dynamics (A.1): equilibrium, Jacobians, the power balance, energy laws."""

from conftest import rng
import numpy as np
from polode_ros.mechanics.dynamics import Dynamics, evaluate, report
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import ConstantForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest


def _random_state(mech, g):
    x = np.concatenate([mech.q0[mech.ind] + g.uniform(-0.03, 0.03, mech.ni),
                        g.uniform(-0.5, 0.5, mech.ni)])
    return x


def test_given_geometry_is_static_equilibrium(dass, mdss):
    for mech in (dass, mdss):
        dyn = Dynamics(mech)
        x0 = dyn.initial_state()
        xdot = dyn.f(x0, mech.u_nominal, np.zeros(1))
        assert np.max(np.abs(xdot)) < 1e-10


def test_theta_vanishes_at_rest_and_is_linear_in_stroke_velocity(mdss):
    dyn = Dynamics(mdss)
    x = dyn.initial_state()
    x[:mdss.ni] += 0.01
    ev = dyn.evaluate(x, np.zeros(1))
    assert np.max(np.abs(ev.theta)) == 0.0
    x[mdss.ni:] = [0.1, -0.05, 0.2]
    t1 = dyn.evaluate(x, np.zeros(1)).theta[0]
    x[mdss.ni:] *= 2.0
    t2 = dyn.evaluate(x, np.zeros(1)).theta[0]
    assert np.allclose(t2, 2.0 * t1, rtol=1e-12, atol=1e-15)


def power_balance(mech, x, u, force, eps=1e-6):
    """
    Return (d/dt of kinetic + stored + gravity energy, external power - dissipation).

    The left side differentiates the energies along the flow x_dot = f(x) that the kernel
    computes, by central differences of the energies at x -+ eps f(x): the energy method,
    independent of the reduced Newton-Euler form that produced f.
    """
    dyn = Dynamics(mech)
    xdot = dyn.f(x, u, force)

    def energy(xs):
        ev = evaluate(mech, xs[None], force, mech.q0[mech.dep])
        rep = report(mech, ev.q, ev.qdot, u, xs, force)
        return rep.kinetic[0] + rep.energy[0].sum() + rep.gravity[0]

    rate = (energy(x + eps * xdot) - energy(x - eps * xdot)) / (2 * eps)
    ev = evaluate(mech, x[None], force, mech.q0[mech.dep])
    rep = report(mech, ev.q, ev.qdot, u, x, force)
    return rate, rep.external[0] - rep.dissipation[0].sum(), rep


def test_power_balance_at_random_states(dass, mdss):
    """dE/dt = P_external - P_dissipated at every state: an energy-method check of (A.1)."""
    g = rng(3)
    for mech in (dass, mdss):
        for _ in range(10):
            x = _random_state(mech, g)
            u = g.uniform(1000.0, 50000.0, len(mech.dampers))
            force = g.uniform(-2000, 2000, 1)
            rate, balance, rep = power_balance(mech, x, u, force)
            scale = np.abs(rep.external[0]) + rep.dissipation[0].sum() + 1.0
            assert abs(rate - balance) < 1e-6 * scale, (mech.name, rate, balance)


def test_jacobian_matches_finite_differences(dass, mdss):
    g = rng(4)
    for mech in (dass, mdss):
        dyn = Dynamics(mech)
        for _ in range(5):
            x = _random_state(mech, g)
            u = g.uniform(1000.0, 50000.0, len(mech.dampers))
            force = g.uniform(-2000, 2000, 1)
            a_mat, _ = dyn.jacobian(x, u, force)
            fd = np.empty_like(a_mat)
            for j in range(mech.nx):
                e = np.zeros(mech.nx)
                e[j] = 1e-6
                fd[:, j] = (dyn.f(x + e, u, force) - dyn.f(x - e, u, force)) / 2e-6
            scale = np.max(np.abs(a_mat))
            assert np.max(np.abs(a_mat - fd)) < 1e-6 * scale


def test_energy_conserved_without_damping_to_second_order(dass):
    """Without damping and force the energy drift falls as h^2 and is tiny at 1 ms."""
    x0 = Dynamics(dass).initial_state()
    x0[0] = 0.04
    drifts = []
    for h in (0.002, 0.001):
        traj = simulate(dass, 3.0, h, ConstantForce([0.0]), ConstantDamping([0.0, 0.0]),
                        x0=x0)
        s = series(traj)
        e = s['kinetic'] + s['spring'] + s['gravity']
        swing = np.max(s['kinetic'])
        drifts.append(np.max(np.abs(e - e[0])) / swing)
    assert drifts[1] < 1e-4
    assert 3.0 < drifts[0] / drifts[1] < 5.0      # second order: ratio ~4


def test_energy_balance_of_the_free_run(free_run):
    """Change of mechanical energy = work of F - energy the dampers dissipate."""
    _, _, s, fig = free_run
    assert fig['energy_balance_error_rel'] < 0.005
    assert fig['dissipated_J'] > 0.0


def test_constraints_hold_along_the_run(free_run):
    _, traj, s, fig = free_run
    assert traj.t[-1] == pytest.approx(15.0)
    assert fig['max_link_error_m'] < 1e-9
