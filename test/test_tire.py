# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Tires: the law, static loads against the weight, energy with a road, lift-off."""

from conftest import energy_residual
import numpy as np
from polode_ros.mechanics.dynamics import report
from polode_ros.mechanics.elements import tire
from polode_ros.models import load_model
from polode_ros.simulation import road
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import Combined, SineForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest

K, C, L_FREE = 2.0e5, 150.0, 1.02


def _law(length, ldot):
    out = np.zeros(6, dtype=np.result_type(length, ldot))
    tire.law(np.array([K, C, L_FREE]), length, ldot, 0.0, np.zeros(0), out)
    return out


def test_law_is_unilateral_spring_damper():
    # in contact: F_z = k delta - c l_dot pushes up (T = -F_z)
    out = _law(1.0, -0.1)
    assert out[0] == pytest.approx(-(K * 0.02 + C * 0.1))
    assert out[1] == K and out[2] == C
    # lifted off (delta < 0), or pulled apart fast enough that the force would pull: zero
    assert _law(1.03, 0.0)[0] == 0.0 and _law(1.03, 0.0)[1] == 0.0
    assert _law(1.0, 30.0)[0] == 0.0
    # dT/dl by complex step, and T = dE/dl in contact
    h = 1e-30
    assert _law(1.0 + 1j * h, -0.1)[0].imag / h == pytest.approx(K)
    p = np.array([K, C, L_FREE])
    de = tire.energy(p, 1.0 + 1j * h, np.zeros(0)).imag / h
    assert -de == pytest.approx(-_law(1.0, 0.0)[0])
    # power balance of the clipped law: -T l_dot_in = dE/dt + D, in every regime
    for length, ldot in ((1.0, -0.1), (1.0, 0.2), (1.0, 30.0), (1.03, -0.2)):
        de_dt = tire.energy(p, length + 1j * h * ldot, np.zeros(0)).imag / h
        power_in = _law(length, ldot)[0] * ldot      # -T (-l_dot): work done on the tire
        assert power_in == pytest.approx(de_dt + tire.dissipation(p, length, ldot, 0.0,
                                                                  np.zeros(0)), abs=1e-9)
        assert tire.dissipation(p, length, ldot, 0.0, np.zeros(0)) >= 0.0


def test_static_tire_forces_sum_to_the_weight():
    from polode_ros.studies.study import analyze
    res = analyze('half_car_dass_tires')
    forces = res['tire_forces']
    assert set(forces) == {'tire_z_L', 'tire_z_R'}
    weight = res['weight_N']
    mech = load_model('half_car_dass_tires')
    assert weight == pytest.approx(9.81 * sum(b.mass for b in mech.spec.bodies))
    assert sum(forces.values()) == pytest.approx(weight, rel=1e-9)
    assert forces['tire_z_L'] == pytest.approx(forces['tire_z_R'], rel=1e-9)
    assert res['dof'] == 5


def _road_run(mech, step, duration=2.0):
    x, left, right = road.profile('C', 100.0, 0.01, seed=1)
    ease = road.fade_in(x, 5.0)
    inputs = Combined(SineForce(mech.n_inputs, 0, 500.0, 1.0),
                      road.RoadInput(mech, x, {'left': left * ease, 'right': right * ease},
                                     50 / 3.6))
    return energy_residual(simulate(mech, duration, step, inputs,
                                    ConstantDamping(mech.u_nominal)))


def test_energy_balance_with_tires_and_a_road():
    # kinetic + stored + gravity change = work of the force and of the road - dissipation,
    # to the integrator's (second) order: the residual falls about 4x with the step
    mech = load_model('half_car_dass_tires')
    coarse, lost = _road_run(mech, 1e-3)
    fine, _ = _road_run(mech, 5e-4)
    assert lost > 100.0                       # the road does work: a real check
    assert coarse < 0.02 * lost
    assert fine < coarse / 3.0


def test_lift_off_is_counted_on_a_pothole_at_speed():
    mech = load_model('half_car_dass_tires')
    xs = np.linspace(0.0, 60.0, 12001)
    hole = road.bump(xs, 20.0, 0.4, -0.08)          # 8 cm deep, 40 cm long, left only
    traj = simulate(mech, 1.4, 1e-3, road.RoadInput(mech, xs, {'left': hole}, 80 / 3.6),
                    ConstantDamping(mech.u_nominal))
    assert traj.failure is None
    s = series(traj)
    rep = report(mech, s['q'], s['qdot'], traj.u, traj.x, traj.force)
    fz = -rep.tension[:, [mech.elements.index(t) for t in mech.tires]]
    assert np.all(fz >= 0.0)                        # a tire never pulls
    from polode_ros.simulation.metrics import lift_off
    events, seconds = lift_off(fz, traj.t)
    assert events[0] >= 1 and seconds[0] > 0.003     # the left wheel leaves the road
    assert events[1] == 0 and seconds[1] == 0.0      # the right one stays on it
