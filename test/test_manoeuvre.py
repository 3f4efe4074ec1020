# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Steering manoeuvres: the frame acceleration against tilted gravity, the profiles."""

import os

import numpy as np
from polode_ros.mechanics.dynamics import Dynamics
from polode_ros.mechanics.mechanism import load_mechanism
from polode_ros.models import resolve_config
from polode_ros.simulation import manoeuvre as mv
import pytest
import yaml


def _dass_variant(tmp_path, name, edit):
    with open(resolve_config('half_car_dass'), encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    mdss = os.path.abspath(resolve_config('half_car_mdss'))
    for s in data['springs']:
        s['preload'] = {'from': mdss}
    edit(data)
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(data), encoding='utf-8')
    return load_mechanism(str(path))


def test_frame_acceleration_is_gravity_tilted(tmp_path):
    # d'Alembert: the frame accelerating by a along x is gravity (-a, -g) on every body;
    # two constructions (load rows at each centre of mass, the gravity term) must agree
    a = 3.7

    def add_frame(d):
        d['forces'].append({'name': 'a_y', 'frame_acceleration': [1.0, 0.0]})

    def tilt(d):
        d['gravity'] = [-a, -9.81]

    frame = _dass_variant(tmp_path, 'frame', add_frame)
    tilted = _dass_variant(tmp_path, 'tilted', tilt)
    assert frame.forces == ['F', 'a_y'] and frame.model.nf == 2
    assert frame.model.fp.size == 1 + len(frame.spec.bodies)
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = frame.state_at(frame.q0[frame.ind] + rng.uniform(-0.05, 0.05, frame.ni),
                           rng.uniform(-0.5, 0.5, frame.ni))
        e1 = Dynamics(frame).evaluate(x, [150.0, a])
        e2 = Dynamics(tilted).evaluate(x, [150.0])
        assert np.allclose(e1.phi + e1.y, e2.phi + e2.y, rtol=1e-12, atol=1e-9)
        assert np.allclose(e1.theta, e2.theta, rtol=1e-12, atol=1e-12)


def test_frame_acceleration_takes_no_point(tmp_path):
    from polode_ros.errors import ConfigError

    def bad(d):
        d['forces'].append({'name': 'a_y', 'frame_acceleration': [1.0, 0.0], 'point': 'G'})

    with pytest.raises(ConfigError, match='no point or direction'):
        _dass_variant(tmp_path, 'bad', bad)


def test_step_steer_ramps_to_its_level():
    p = mv.step_steer(a_ss=4.0, start=1.0, rise=0.15)
    assert p.magnitude(0.99) == 0.0 and p.magnitude(1.15) == pytest.approx(4.0)
    assert p.magnitude(5.0) == pytest.approx(4.0)
    assert np.max(p.slopes) == pytest.approx(4.0 * np.pi / (2 * 0.15), rel=1e-3)


def test_sine_sweep_frequency_rises_linearly_at_constant_amplitude():
    p = mv.sine_sweep(amplitude=2.0, f0=0.1, f1=3.0, duration=30.0)
    assert np.max(np.abs(p.values)) == pytest.approx(2.0, rel=1e-4)
    # upward zero crossings: the instantaneous frequency between two is f0 + (f1-f0) t/T
    up = p.times[1:][(p.values[:-1] < 0) & (p.values[1:] >= 0)]
    mid = 0.5 * (up[1:] + up[:-1])
    assert np.allclose(1.0 / np.diff(up), 0.1 + 2.9 * mid / 30.0, rtol=0.02)


def test_lane_change_path_stays_in_its_lanes():
    w = 1.8
    x, y, d = mv.lane_change_path(w)
    assert x[-1] == pytest.approx(61.0) and d == pytest.approx(0.5 * (2.23 + 2.8) + 1.0)
    lane1, lane3 = x <= 12.0, (x >= 25.5) & (x <= 36.5)
    lane5 = x >= 49.0
    assert np.all(np.abs(y[lane1]) <= 0.5 * (1.1 * w + 0.25 - w) + 1e-9)
    assert np.all(np.abs(y[lane3] - d) <= 0.5 * (w + 1.0 - w) + 1e-9)
    assert np.all(np.abs(y[lane5]) <= 0.5 * (3.0 - w) + 1e-9)


@pytest.mark.parametrize('speed', [60.0, 80.0])
def test_double_lane_change_is_grip_limited(speed):
    p = mv.double_lane_change(speed, mu=0.9)
    peak = np.max(np.abs(p.values))
    assert 0.3 * 9.81 < peak < 0.9 * 9.81
    # the heading returns: the lateral speed change over the manoeuvre is small against
    # what the peak held for the whole run would give
    dv = np.sum(p.values) * (p.times[1] - p.times[0])
    assert abs(dv) < 0.05 * peak * p.duration


def test_profile_drives_one_force():
    p = mv.step_steer(n_forces=2, index=1)
    f, r = p.sample(np.array([0.0, 1.075, 3.0]))
    assert np.all(f[:, 0] == 0.0) and f[2, 1] == pytest.approx(4.0)
    assert r[1, 1] == pytest.approx(p.rate(1.075)[1])
    with pytest.raises(ValueError, match='unknown manoeuvre'):
        mv.manoeuvre('slalom')
