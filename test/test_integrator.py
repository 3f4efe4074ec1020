# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ROS2 integrator: accuracy against a stiff reference, order, stability up to 1e8 N s/m."""

import os

from conftest import CONFIG
import numpy as np
from polode_ros.mechanics.diagnostics import roll_frequency
from polode_ros.mechanics.dynamics import Dynamics
from polode_ros.mechanics.mechanism import Mechanism, resolve_preloads
from polode_ros.mechanics.spec import parse_mechanism
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
from scipy.integrate import solve_ivp
import yaml


def _radau(mech, u, force, t_eval):
    dyn = Dynamics(mech)
    sol = solve_ivp(lambda t, x: dyn.f(x, u, force(t)), (0.0, t_eval[-1]),
                    dyn.initial_state(), method='Radau', rtol=1e-10, atol=1e-12,
                    t_eval=t_eval, jac=lambda t, x: dyn.jacobian(x, u, force(t))[0])
    assert sol.status == 0
    return sol.y.T


def test_free_scenario_matches_radau_within_one_percent(free_run):
    sc, traj, _, _ = free_run
    ref = _radau(sc.mech, sc.damping, sc.force, traj.t)
    k = sc.mech.independent.index('phi')
    amp = np.max(np.abs(ref[:, k]))
    err = np.max(np.abs(traj.x[:, k] - ref[:, k]))
    assert err < 0.01 * amp
    assert err < 1e-3 * amp     # in fact far better at the default 1 ms step


def test_second_order_convergence(dass):
    f, _ = roll_frequency(dass)
    force = SineForce(1, 0, 2000.0, f)
    t = np.arange(0, 751) * 0.004
    ref = _radau(dass, dass.u_nominal, force, t)
    errs = []
    for h, every in ((0.004, 1), (0.002, 2)):
        traj = simulate(dass, 3.0, h, force, ConstantDamping(dass.u_nominal),
                        record_every=every)
        errs.append(np.max(np.abs(traj.x[:, 0] - ref[:, 0])))
    assert 3.0 < errs[0] / errs[1] < 5.0


def _dass_with_dampers_at_q_n():
    """Build the DASS with its dampers at Q-N: the MDSS once its LTDs are rigid."""
    with open(os.path.join(CONFIG, 'half_car_dass.yaml'), encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    data['points']['Q_L'] = {'body': 'vehicle', 'at': [-0.75, 0.8]}
    data['points']['Q_R'] = {'body': 'vehicle', 'at': [0.75, 0.8]}
    data['dampers'][0]['between'] = ['Q_L', 'N_L']
    data['dampers'][1]['between'] = ['Q_R', 'N_R']
    return resolve_preloads(Mechanism(parse_mechanism(data, os.path.join(CONFIG, 'x.yaml'))))


def test_locked_lower_dampers_act_as_rigid_links(mdss):
    """1e8 N s/m makes the LTDs rigid: the MDSS then moves as a DASS does (§4.1.2)."""
    ref_mech = _dass_with_dampers_at_q_n()
    f, _ = roll_frequency(ref_mech)
    force = SineForce(1, 0, 2000.0, f)
    a = simulate(ref_mech, 6.0, 0.001, force, ConstantDamping(ref_mech.u_nominal),
                 record_every=10)
    u = np.array([1e8, 1e8, 3593.0, 3593.0])
    b = simulate(mdss, 6.0, 0.001, force, ConstantDamping(u), record_every=10)
    k = mdss.independent.index('phi')
    amp = np.max(np.abs(a.x[:, 0]))
    assert np.all(np.isfinite(b.x))
    assert np.max(np.abs(b.x[:, k] - a.x[:, 0])) < 2e-3 * amp
    # and the body's centre follows the DASS kinematics
    qa = series(a)['q']
    assert np.max(np.abs(b.x[:, :2] - qa[:, :2])) < 2e-3 * np.max(np.abs(qa[:, 0]))


def test_stable_over_the_whole_damping_range(mdss):
    force = SineForce(1, 0, 200.0, 0.7)
    for value in (0.0, 1.0, 1e3, 5e4, 1e6, 1e8):
        u = np.array([1e8, 1e8, value, value])
        traj = simulate(mdss, 2.0, 0.001, force, ConstantDamping(u), record_every=50)
        assert np.all(np.isfinite(traj.x))
        assert np.max(np.abs(traj.x[:, 2])) < 0.05
    # all four locked: the body cannot move (within the dampers' creep)
    traj = simulate(mdss, 2.0, 0.001, SineForce(1, 0, 2000.0, 0.7),
                    ConstantDamping(np.full(4, 1e8)), record_every=50)
    assert np.max(np.abs(traj.x[:, :3] - traj.x[0, :3])) < 1e-4
