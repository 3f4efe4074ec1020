# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A controller on an actuated plant: state projection, damper rates, the driven loop."""

import numpy as np
from polode_ros.control.actuated import damper_rates, driven_policy, project_state
from polode_ros.control.factory import build_controller
from polode_ros.mechanics.dynamics import Dynamics, report
from polode_ros.models import load_model
from polode_ros.simulation.simulate import simulate
from polode_ros.simulation.track import build_inputs, load_track


def test_the_plant_state_projects_onto_the_ideal_models_layout():
    ideal, mr = load_model('half_car_dass_tires'), load_model('half_car_dass_tires_mr')
    rng = np.random.default_rng(3)
    x = np.concatenate([mr.q0[mr.ind], rng.normal(size=mr.ni), rng.normal(size=len(mr.z0))])
    y = project_state(mr, ideal, x)
    assert y.size == ideal.nx and np.array_equal(y[:2 * ideal.ni], x[:2 * mr.ni])
    back = project_state(ideal, mr, y)              # the MR states the ideal has not: z0
    assert np.array_equal(back[2 * mr.ni:], mr.z0)


def test_damper_rates_are_the_time_derivative_of_the_damper_lengths():
    mech = load_model('half_car_dass_tires_mr')
    dyn = Dynamics(mech)
    x = np.concatenate([mech.q0[mech.ind], [0.01, -0.02, 0.03, 0.2, -0.1], mech.z0])
    ev = dyn.evaluate(x, np.zeros(mech.n_inputs))
    q, qdot = ev.q[0], ev.qdot[0]
    rows = [mech.elements.index(d) for d in mech.dampers]
    h = 1e-7
    zero = np.zeros(len(mech.dampers))

    def lengths(qq):
        return report(mech, qq, qdot, zero, x, np.zeros(mech.n_inputs)).lengths[0, rows]
    numeric = (lengths(q + h * qdot) - lengths(q - h * qdot)) / (2 * h)
    assert np.allclose(damper_rates(mech, q, qdot), numeric, rtol=1e-6, atol=1e-9)


def test_a_controller_drives_mr_dampers_through_the_driver_within_the_current_range():
    path, study = load_track('study_track')
    ideal, mr = load_model('half_car_dass_tires'), load_model('half_car_dass_tires_mr')
    scen = next(s for s in study['scenarios'] if s['name'] == 'bump')
    ctl = build_controller(ideal, dict(study['controllers']['skyhook']), path)
    policy = driven_policy(ctl, mr, 0.005)
    inputs, _ = build_inputs(mr, scen, path)
    traj = simulate(mr, 3.0, 0.0005, inputs, policy, control_period=0.005,
                    stop_on_failure=True)
    assert traj.failure is None and policy.driver is not None
    assert np.all((traj.u >= 0.0) & (traj.u <= 2.0))
    # the driver answered every decision; the skyhook's 1 and 50 kN s/m reach the dampers
    assert len(policy.log) == int(round(3.0 / 0.005))
    expected = np.array([out.expected_damping for _, _, out in policy.log[450:]])
    assert expected.max() > 2.0e4 and np.median(expected) < 5.0e4
    assert driven_policy(ctl, ideal, 0.005).driver is None     # ideal dampers: no driver
