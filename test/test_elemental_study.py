# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""§2.2 elemental example: eq. 5 and eq. 7, the migration of the instant centre, the CLI."""

import os

from conftest import CONFIG
import numpy as np
from polode_ros.mechanics.mechanism import load_mechanism
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import ConstantForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
from polode_ros.studies import elemental_study as es
from polode_ros.studies.study import main as study_main
import pytest


@pytest.fixture(scope='module')
def square():
    return load_mechanism(os.path.join(CONFIG, 'elemental_square.yaml'))


def test_locked_cases_match_eq5_and_eq7(square):
    w1, w2, half = es.closed_form(square)
    assert half == pytest.approx(0.5)
    assert w1 == pytest.approx(np.sqrt(150.0)) and w2 == pytest.approx(np.sqrt(300.0))
    rows = {r['case']: r for r in es.locked_cases(square)}
    for case, ic, j33 in (('c1 locked', (-0.5, -0.5), 2.0 / 3.0 + 0.5),
                          ('c2 locked', (0.0, 0.0), 1.0 / 6.0)):
        r = rows[case]
        assert abs(r['omega_error']) < 0.005                 # the 0.5 %
        assert abs(r['omega_error']) < 1e-6                  # what the engine achieves
        assert np.allclose(r['ic_mode'], ic, atol=1e-6)
        assert np.allclose(r['ic_kinematic'], ic, atol=1e-9)
    # J_b^1 = J_G + 2 m l^2 (eq. 3) about IC_1; J_G about IC_2 = G (eq. 6)
    assert rows['c1 locked']['j33_kinematic'] == pytest.approx(2.0 / 3.0 * 0.25 + 2 * 0.25)
    assert rows['c2 locked']['j33_kinematic'] == pytest.approx(2.0 / 3.0 * 0.25)


def test_free_vibration_with_c1_locked_rotates_about_ic1_at_eq5(square):
    """Time domain, independent of the linearization: period and eq. 1 on the trajectory."""
    w1, _, _ = es.closed_form(square)
    # start rotating about C at 0.1 rad/s: v_G = omega z x (G - C)
    x0 = np.array([0.0, 0.0, -0.5 * 0.1, 0.1])
    traj = simulate(square, 3.0, 2e-4, ConstantForce(np.zeros(0)),
                    ConstantDamping([es.LOCKED, es.SMALL]), x0=x0)
    phi = traj.x[:, 1]
    up = np.flatnonzero((phi[:-1] < 0) & (phi[1:] >= 0))
    frac = -phi[up] / (phi[up + 1] - phi[up])
    crossings = traj.t[up] + frac * (traj.t[1] - traj.t[0])
    period = np.mean(np.diff(crossings))
    assert 2 * np.pi / period == pytest.approx(w1, rel=5e-3)
    assert 2 * np.pi / period == pytest.approx(w1, rel=1e-4)
    s = series(traj)
    ok = s['ic_valid'] & (np.abs(s['qdot'][:, 2]) > 0.05)
    assert ok.sum() > 1000
    assert np.max(np.hypot(*(s['ic'][ok] - [-0.5, -0.5]).T)) < 1e-3


def test_sweep_migrates_along_the_link_line_between_ic1_and_ic2(square):
    trade = es.trade_sweep(square, n=41)
    ok = np.isfinite(trade['omega'])
    # a body held by one rigid link turns about a point of the link's line (x = y here)
    assert np.allclose(trade['ic'][ok, 0], trade['ic'][ok, 1], atol=1e-6)
    w1, w2, _ = es.closed_form(square)
    assert trade['omega'][0] == pytest.approx(w1, rel=1e-3)
    assert trade['omega'][-1] == pytest.approx(w2, rel=1e-3)
    assert np.allclose(trade['ic'][0], [-0.5, -0.5], atol=1e-3)
    assert np.allclose(trade['ic'][-1], [0.0, 0.0], atol=1e-3)
    x = trade['ic'][ok, 0]
    assert x.min() < -0.45 and x.max() > -0.05          # it travels the whole way
    between = (x > -0.4) & (x < -0.1)
    assert between.any()                                   # through intermediate points


def test_study_elemental_command(tmp_path, capsys):
    out = str(tmp_path / 'elemental')
    assert study_main(['elemental', '--out', out]) == 0
    printed = capsys.readouterr().out
    assert 'eq. 5' in printed and 'eq. 7' in printed
    for name in ('table.md', 'elemental.json', 'elemental_trade.png', 'elemental_ic_path.png',
                 'elemental_frequency_map.png'):
        assert os.path.getsize(os.path.join(out, name)) > 0
