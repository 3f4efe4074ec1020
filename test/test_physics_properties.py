# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Physics over random mechanisms (hypothesis): the balance laws hold whatever the model.

Two families: a free body on random springs and dampers to ground (three degrees of
freedom, no links), and the DASS linkage with every point moved and every mass
changed at random (five coordinates, four rigid links, one degree of freedom).
"""

import os

from conftest import CONFIG
from hypothesis import assume, given, HealthCheck, settings, strategies as st
import numpy as np
from polode_ros.errors import ConfigError, ConstraintError
from polode_ros.mechanics.dynamics import damper_powers, Dynamics, evaluate
from polode_ros.mechanics.mechanism import Mechanism, resolve_preloads
from polode_ros.mechanics.spec import parse_mechanism
from polode_ros.simulation.analysis import series, summary_figures
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest
import yaml

SETTINGS = settings(max_examples=12, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
RUNS = settings(SETTINGS, max_examples=8)      # the examples that simulate
with open(os.path.join(CONFIG, 'half_car_dass.yaml'), encoding='utf-8') as _stream:
    DASS = yaml.safe_load(_stream)


def build(data):
    """Compile model data as if read from a file in config/."""
    return resolve_preloads(Mechanism(parse_mechanism(data, os.path.join(CONFIG, 'r.yaml'))))


@st.composite
def free_body_data(draw, extra=()):
    """Return a free body on 3-5 random springs and 2 dampers to ground (model data)."""
    f = st.floats
    points = {'G': {'body': 'b', 'at': [0.0, 0.8]}}
    n_springs = draw(st.integers(3, 5))
    springs, dampers = [], []
    for k in range(n_springs + 2 + len(extra)):
        angle = 2 * np.pi * k / (n_springs + 2 + len(extra)) + draw(f(-0.3, 0.3))
        on = [0.3 * np.cos(angle) + draw(f(-0.05, 0.05)), 0.8 + 0.2 * np.sin(angle)]
        off = [1.0 * np.cos(angle), 0.8 + 0.8 * np.sin(angle)]
        points[f'B{k}'] = {'body': 'b', 'at': on}
        points[f'E{k}'] = {'body': 'ground', 'at': off}
        between = [f'B{k}', f'E{k}']
        if k < n_springs:
            springs.append({'name': f's{k}', 'between': between,
                            'stiffness': draw(f(1e3, 1e5)), 'preload': draw(f(-500.0, 500.0))})
        elif k < n_springs + 2:
            dampers.append({'name': f'd{k}', 'between': between, 'nominal': 1000.0,
                            'bounds': [0.0, 1e5]})
        else:           # a further element of the caller's (section, entry) at these points
            section, entry = extra[k - n_springs - 2]
            points.setdefault('_sections', {})
            points['_sections'].setdefault(section, []).append(
                dict(draw(entry), name=f'x{k}', between=between))
    sections = points.pop('_sections', {})
    return dict({'name': 'random_free', 'bodies': {'b': {
        'joint': 'free', 'coordinates': ['x_G', 'y_G', 'phi'], 'mass': draw(f(200.0, 1500.0)),
        'inertia': draw(f(20.0, 800.0)), 'centre_of_mass': [0.0, 0.8]}},
        'points': points, 'springs': springs, 'dampers': dampers,
        'forces': [{'name': 'F', 'point': 'G', 'direction': [1.0, draw(f(-1.0, 1.0))]}],
        'independent': ['x_G', 'y_G', 'phi'],
        # its working range: a run that leaves it (the body sagging onto an anchor,
        # where a spring's direction is undefined) stops and is refused
        'limits': {'x_G': [-0.25, 0.25], 'y_G': [0.55, 1.05], 'phi': [-0.5, 0.5]}},
        **sections)


def free_bodies():
    """Return the strategy of compiled free bodies (:func:`free_body_data`)."""
    return free_body_data().map(build)


@st.composite
def dass_variants(draw, independent='phi'):
    """Return the DASS, its points moved by up to 2 cm and its masses scaled 0.7-1.3."""
    data = yaml.safe_load(yaml.safe_dump(DASS))
    for name, p in data['points'].items():
        if name != 'G':
            p['at'] = [p['at'][0] + draw(st.floats(-0.02, 0.02)),
                       p['at'][1] + draw(st.floats(-0.02, 0.02))]
    for b in data['bodies'].values():
        b['mass'] *= draw(st.floats(0.7, 1.3))
        b['inertia'] *= draw(st.floats(0.7, 1.3))
    for s in data['springs']:
        s['preload'] = draw(st.floats(3000.0, 6000.0))
    data['independent'] = [independent]
    data.pop('bump_stops', None)
    return data


def energy_figures(mech, h, u, amp):
    """
    Return a 0.4 s run's figures from a roll rate of 0.3 (None where it left its range).

    ``balance_error`` is max |change of energy - (work of F - dissipation)| relative to
    the larger of the work, the dissipation and the kinetic energy's swing (a run without
    force or damping has neither of the first two).
    """
    dyn = Dynamics(mech)
    x0 = dyn.initial_state()
    x0[mech.ni:2 * mech.ni] = 0.3
    traj = simulate(mech, 0.4, h, SineForce(1, 0, amp, 2.0), ConstantDamping(u), x0=x0,
                    stop_on_failure=True)
    if traj.failure is not None:
        return None
    s = series(traj)
    fig = summary_figures(traj, s)
    energy = s['kinetic'] + s['spring'] + s['gravity']
    scale = max(np.max(np.abs(s['work_ext'])), np.max(s['dissipated']), np.ptp(s['kinetic']))
    fig['balance_error'] = float(np.max(np.abs(energy - energy[0] - s['work_ext']
                                               + s['dissipated'])) / scale)
    return fig


def converges(mech, u, amp, min_ratio=3.0):
    """
    Assert the energy balance of a run closes to second order in the step.

    The balance error is the integrator's plus the trapezoid rule's on the powers, both
    O(h^2): halving the step must divide it by about 4 (by more than ``min_ratio``).
    Returns False where the run left its range (refused, with a reason), True otherwise.
    """
    coarse = energy_figures(mech, 1e-3, np.asarray(u, float), amp)
    fine = energy_figures(mech, 5e-4, np.asarray(u, float), amp)
    if coarse is None or fine is None:
        return False
    e1, e2 = coarse['balance_error'], fine['balance_error']
    assert e1 < 2e-2, e1
    assert e2 < 1e-10 or e1 / e2 > min_ratio, (e1, e2)
    return True


@RUNS
@given(mech=free_bodies(), u=st.lists(st.floats(0.0, 1e4), min_size=2, max_size=2),
       amp=st.floats(0.0, 2000.0))
def test_energy_balance_of_random_free_bodies_to_the_integrator_order(mech, u, amp):
    """
    Change of kinetic + stored + gravity energy = work of F - dissipation, O(h^2).

    Car-sized bodies and dampers up to 10 kN s/m: the power is sampled every step, so the
    check needs a damping time m / c above the step (stiffer dampers: the MDSS tests).
    """
    assume(converges(mech, u, amp))


@RUNS
@given(data=dass_variants(), u=st.lists(st.floats(500.0, 1e5), min_size=2, max_size=2))
def test_random_linkages_keep_their_links_closed_and_their_energy_balance(data, u):
    try:
        mech = build(data)
    except ConfigError:
        assume(False)                           # a geometry at a singular configuration
    assume(converges(mech, u, 1500.0))
    fig = energy_figures(mech, 1e-3, np.array(u), 1500.0)
    assert fig['max_link_error_m'] < 1e-9


@SETTINGS
@given(data=dass_variants(), phi=st.floats(-0.05, 0.05), rate=st.floats(-0.5, 0.5),
       u=st.lists(st.floats(500.0, 1e5), min_size=2, max_size=2), f=st.floats(-3e3, 3e3))
def test_reduced_dynamics_do_not_depend_on_the_independent_coordinate(data, phi, rate, u, f):
    """With phi or the left wheel's chi independent, the full accelerations are equal."""
    other = dict(data, independent=['chi'])
    try:
        a, b = build(data), build(other)
        x_a = a.state_at([phi], [rate])
        ev = evaluate(a, x_a[None], [f], a.q0[a.dep])
    except (ConfigError, ConstraintError):
        assume(False)
    q, qdot = ev.q[0], ev.qdot[0]
    k = b.coordinates.index('chi')
    x_b = b.state_at([q[k]], [qdot[k]])
    u = np.array(u)

    def full_acceleration(mech, x):
        dyn = Dynamics(mech)
        xdot = dyn.f(x, u, np.array([f]))
        eps = 1e-7
        plus = evaluate(mech, (x + eps * xdot)[None], [f], mech.q0[mech.dep]).qdot[0]
        minus = evaluate(mech, (x - eps * xdot)[None], [f], mech.q0[mech.dep]).qdot[0]
        return evaluate(mech, x[None], [f], mech.q0[mech.dep]).q[0], (plus - minus) / (2 * eps)

    q_a, acc_a = full_acceleration(a, x_a)
    q_b, acc_b = full_acceleration(b, x_b)
    assert np.allclose(q_a, q_b, atol=1e-10)
    assert np.allclose(acc_a, acc_b, rtol=1e-5, atol=1e-5 * np.max(np.abs(acc_a)) + 1e-8)


@SETTINGS
@given(mech=free_bodies(), data=st.data())
def test_every_damper_force_does_negative_work(mech, data):
    """u_j q_dot_i^T M_r Theta_j <= 0: the dynamics' damper force opposes its stroke."""
    x = mech.state_at(mech.q0[mech.ind] + np.array(data.draw(st.lists(
        st.floats(-0.02, 0.02), min_size=3, max_size=3))),
        np.array(data.draw(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3))))
    u = np.array(data.draw(st.lists(st.floats(0.0, 1e5), min_size=2, max_size=2)))
    power = damper_powers(mech, x, u, [0.0], mech.q0[mech.dep])
    assert np.all(power <= 1e-9 * (1.0 + np.abs(power).max()))


@pytest.mark.parametrize('model', ['half_car_dass', 'half_car_mdss'])
def test_damper_power_is_minus_c_ldot_squared_on_the_shipped_models(model, dass, mdss):
    """The dynamics' damper force (Theta) and the damper's law (-c l_dot^2) agree."""
    mech = {'half_car_dass': dass, 'half_car_mdss': mdss}[model]
    g = np.random.default_rng(5)
    x = mech.state_at(mech.q0[mech.ind] + g.uniform(-0.01, 0.01, mech.ni),
                      g.uniform(-0.3, 0.3, mech.ni))
    u = g.uniform(1e3, 5e4, len(mech.dampers))
    power = damper_powers(mech, x, u, [0.0], mech.q0[mech.dep])[0]
    ldot = evaluate(mech, x[None], [0.0], mech.q0[mech.dep]).ldot[0]
    assert np.allclose(power, -u * ldot ** 2, rtol=1e-10, atol=1e-9)
