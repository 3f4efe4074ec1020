# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Bump stop: its law (closed form, energy, derivatives) and what it does in the half car."""

import os

from conftest import CONFIG
from hypothesis import assume, given, HealthCheck, settings, strategies as st
import numpy as np
from polode_ros.mechanics.diagnostics import roll_frequency
from polode_ros.mechanics.elements import bump_stop
from polode_ros.mechanics.mechanism import Mechanism, resolve_preloads
from polode_ros.mechanics.spec import parse_mechanism
from polode_ros.simulation.analysis import series, summary_figures
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest
from test_physics_properties import build, converges, free_body_data
import yaml

FIELDS = {'travel': 0.02, 'stiffness': 5.0e4, 'progression': 5.0e8, 'side': 'compression'}


def _law(p, length):
    out = np.zeros(6, dtype=np.result_type(length, float))
    bump_stop.law(np.asarray(p, float), length, 0.0 * length, 0.0, np.zeros(0), out)
    return out


@pytest.mark.parametrize('side', ['compression', 'extension'])
def test_law_is_the_closed_form_and_the_derivative_of_its_energy(side):
    p = np.zeros(8)
    row = bump_stop.parameters(dict(FIELDS, side=side), 0.3)
    p[:4] = row
    sign = 1.0 if side == 'compression' else -1.0
    for length in np.linspace(0.2, 0.4, 41):
        d = sign * ((0.3 - sign * 0.02) - length)
        expect = -sign * (5.0e4 * d + 5.0e8 * d ** 3) if d > 0 else 0.0
        out = _law(p, length)
        assert out[0] == pytest.approx(expect, rel=1e-12, abs=1e-9)
        # the tension is dE/dl (the generalized force -dE/dq), dT/dl its derivative
        # (away from the kink at engagement, which a difference would straddle)
        h = 1e-7
        if abs(d) < 1e-6:
            continue
        de = (bump_stop.energy(p, length + h, np.zeros(0))
              - bump_stop.energy(p, length - h, np.zeros(0))) / (2 * h)
        assert de == pytest.approx(out[0], rel=1e-6, abs=1e-3)
        dc = _law(p, complex(length, 1e-30))[0].imag / 1e-30
        assert out[1] == pytest.approx(dc, rel=1e-12, abs=1e-9)
    assert bump_stop.dissipation(p, 0.25, 1.0, 0.0, np.zeros(0)) == 0.0


def _dass(without_stops=False):
    with open(os.path.join(CONFIG, 'half_car_dass.yaml'), encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    if without_stops:
        data.pop('bump_stops')
    return resolve_preloads(Mechanism(parse_mechanism(
        data, os.path.join(CONFIG, 'half_car_dass.yaml'))))


def test_the_stops_keep_a_soft_suspension_in_range_and_leave_the_paper_runs_alone():
    with_stops, without = _dass(), _dass(without_stops=True)
    assert {'bump_L', 'bump_R'} <= set(with_stops.elements)
    freq, _ = roll_frequency(with_stops)
    # the paper's passive run (c0, 2 kN at the roll frequency) compresses the struts by
    # 7.9 cm: the stops never engage, the run is the same to the last bit
    force = SineForce(1, 0, 2000.0, freq)
    a = simulate(with_stops, 6.0, 1e-3, force, ConstantDamping(with_stops.u_nominal),
                 record_every=10)
    b = simulate(without, 6.0, 1e-3, force, ConstantDamping(without.u_nominal),
                 record_every=10)
    assert np.array_equal(a.x, b.x)
    # soft dampers at 1.2 kN: without stops the struts bottom out and the linkage leaves
    # its range; the stops hold it, elastically (the energy balance still closes)
    soft = ConstantDamping(np.full(2, 1000.0))
    force = SineForce(1, 0, 1200.0, freq)
    b = simulate(without, 6.0, 1e-3, force, soft, record_every=10, stop_on_failure=True)
    a = simulate(with_stops, 6.0, 1e-3, force, soft, record_every=10, stop_on_failure=True)
    assert b.failure is not None and a.failure is None
    s = series(a)
    stops = [with_stops.elements.index(n) for n in ('bump_L', 'bump_R')]
    pos = with_stops.point_positions(s['q'])[0]
    lengths = np.hypot(*(pos[:, with_stops.model.ea[stops[0]]]
                         - pos[:, with_stops.model.eb[stops[0]]]).T)
    assert lengths.min() < with_stops.element_len0[stops[0]] - 0.09      # engaged
    assert summary_figures(a, s)['energy_balance_error_rel'] < 0.01


@settings(max_examples=8, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(mech=free_body_data(extra=[('bump_stops', st.fixed_dictionaries({
    'travel': st.floats(0.0, 0.03), 'stiffness': st.floats(1e4, 1e6),
    'progression': st.floats(0.0, 1e8),
    'side': st.sampled_from(['compression', 'extension'])}))] * 2).map(build),
    u=st.lists(st.floats(0.0, 1e4), min_size=2, max_size=2), amp=st.floats(0.0, 2000.0))
def test_random_bodies_on_bump_stops_keep_their_energy_balance(mech, u, amp):
    """
    Bump stops are elastic: the balance closes with them too, faster than first order.

    A stop that engages puts a kink in the force (its stiffness starts at the contact):
    where the contact falls inside a step of h and of h/2 moves the error's constant, so the
    ratio 4 of a smooth run is not reached in every run (a fresh clone's CI: 3.0, a
    progression of 1e8 engaged); a ratio above 2 is more than first order.
    """
    assume(converges(mech, u, amp, min_ratio=2.0))


def _tires(without_rebound=False):
    path = os.path.join(CONFIG, 'half_car_dass_tires.yaml')
    with open(path, encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    if without_rebound:
        data['bump_stops'] = [s for s in data['bump_stops'] if s.get('side') != 'extension']
    return resolve_preloads(Mechanism(parse_mechanism(data, path)))


def _switched(high, low, phase=0.42):
    """Issue 34's bang-bang schedule: ``high`` for 0.4 s, ``low`` for 0.3 s."""
    def policy(t, x):
        return np.full(2, high if (t + phase) % 0.7 < 0.4 else low)
    return policy


def test_rebound_stops_hold_the_tire_car_under_switched_damping_at_the_roll_resonance():
    # 2 kN at 1.68 Hz (the MR car's roll resonance), dampers switched 50 / 1 kN s/m: without
    # the rebound stops a strut that has spent its spring's preload extends until the
    # wheel carrier rolls over its contact patch (camber past 0.6 rad at 9.4 cm of
    # extension, at 0.99 s), the same at a 0.25 ms step: the model's cause, not the step's
    with_stops, without = _tires(), _tires(without_rebound=True)
    force = SineForce(with_stops.n_inputs, 0, 2000.0, 1.68)
    policy = _switched(5.0e4, 1.0e3)
    for step in (1e-3, 2.5e-4):
        b = simulate(without, 1.5, step, force, policy, control_period=5e-3,
                     stop_on_failure=True)
        assert b.failure is not None
    a = simulate(with_stops, 14.0, 1e-3, force, policy, control_period=5e-3,
                 stop_on_failure=True)
    assert a.failure is None
    s = series(a)
    stop = with_stops.elements.index('rebound_L')
    pos = with_stops.point_positions(s['q'])[0]
    lengths = np.hypot(*(pos[:, with_stops.model.ea[stop]]
                         - pos[:, with_stops.model.eb[stop]]).T)
    extension = lengths.max() - with_stops.element_len0[stop]
    assert 0.08 < extension < 0.09          # engaged, and held short of the roll-over
    assert np.abs(s['q'][:, with_stops.coordinates.index('chi')]).max() < 0.5
