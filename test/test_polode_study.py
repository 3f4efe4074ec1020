# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""§3 polode tracking: the band about the target circle, bounds, passivity, the CLI."""

import os
import re

import numpy as np
from polode_ros.control.slqr import SuccessiveLQR
from polode_ros.models import load_model
from polode_ros.studies import polode_study as ps
from polode_ros.studies.study import main as study_main
import pytest

# Measured on 2026-12-12 with config/study_polode.yaml: max | |G - P| - l | over 5 s was
# 0.0344 m with 8 sliders (0.0329-0.0354 m when x0 is moved by +-1e-12: the bang-bang law is
# sensitive; 0.61-0.74 m with 4).  The test fails if it widens by more than 20 %.
BAND_8 = 0.0344


@pytest.fixture(scope='module')
def study():
    return ps.load_study()


@pytest.fixture(scope='module')
def lqr8(study):
    return ps.run_case(8, study[0], study[1], 'lqr')


def _safe(run):
    m = run['metrics']
    assert run['metrics']['failure'] is None
    assert m['non_finite'] == 0 and m['out_of_bounds'] == 0
    mech = run['mech']
    assert np.all(np.isfinite(run['traj'].u))
    assert np.all(run['traj'].u >= mech.u_min) and np.all(run['traj'].u <= mech.u_max)
    # a damper never pushes along its stroke velocity: the power of the force the dynamics
    # gives it (Theta u, whose sign the paper slips in A.17) is never positive
    assert m['max_damper_power_W'] <= 1e-9


def test_eight_sliders_keep_g_in_the_band_of_the_target_circle(lqr8):
    _safe(lqr8)
    assert lqr8['metrics']['band'] <= 1.2 * BAND_8
    # passivity: the pull is conservative and the dampers only dissipate, so the mechanical
    # energy never rises (to the integrator's accuracy) whatever the controller commands
    s = lqr8['s']
    energy = s['kinetic'] + s['spring'] + s['gravity']
    assert np.max(np.diff(energy)) < 1e-5 * energy[0]
    assert lqr8['metrics']['energy_rise_J'] < 1e-5 * energy[0]


def test_passive_emulation_balances_energy(study):
    run = ps.run_case(8, study[0], study[1], 'passive')
    _safe(run)
    s = run['s']
    assert run['metrics']['dissipated_J'] == pytest.approx(s['dissipated'][-1], rel=0.02)
    assert run['metrics']['dissipated_J'] > 0.0


def test_four_sliders_commands_safe_and_worse_on_the_circle(study, lqr8):
    run4 = ps.run_case(4, study[0], study[1], 'lqr')
    _safe(run4)
    assert run4['metrics']['band'] > lqr8['metrics']['band']
    assert run4['metrics']['rms_G'] > lqr8['metrics']['rms_G']


def test_bounded_reference_control_is_admissible_and_no_worse_than_clipped_pinv(study):
    mech = load_model('polode_8d')
    ref = ps.reference_for(mech, study[0], study[1])
    x_r, xdot_r = ref.states(0.7)
    x = x_r + np.array([0.01, -0.02, 0.03, 0.05, -0.04, 0.1])
    errs = {}
    for mode in ('pinv', 'bounded'):
        ctl = SuccessiveLQR(mech, {'phi': 1.0}, reference=ref, reference_control=mode,
                            reference_at='measured')
        ev = ctl.dyn.evaluate(x, np.zeros(0))
        v = ctl._reference_control(ev.theta[0] * ctl.scale, ev.phi[0] + ev.y[0], xdot_r)
        v = np.clip(v, ctl.u_min / ctl.scale, 1.0)
        errs[mode] = np.linalg.norm(ev.phi[0] + ev.theta[0] @ (v * ctl.scale) - xdot_r)
    assert errs['bounded'] <= errs['pinv'] + 1e-12


def test_study_polode_command(tmp_path, capsys):
    out = str(tmp_path / 'polode')
    assert study_main(['polode', '--sliders', '8', '--out', out]) == 0
    printed = capsys.readouterr().out
    assert 'RMS error of G' in printed and '8D lqr' in printed
    for tag in ('trajectory', 'damping', 'state', 'instant_centre', 'inertia'):
        assert os.path.getsize(os.path.join(out, f'8d_lqr_{tag}.png')) > 0


def test_study_polode_rejects_other_slider_counts(capsys):
    with pytest.raises(SystemExit) as exc:
        study_main(['polode', '--sliders', '5'])
    assert exc.value.code == 2
    assert 'invalid choice' in capsys.readouterr().err


def test_every_row_of_the_table_has_the_columns_of_its_head():
    # a label's bars (|G - P|, F|x_G|) are escaped: unescaped, they split the row (the docs
    # include this table)
    runs = [{'name': name, 'metrics': {key: 1 for key, _, _ in ps.ROWS}}
            for name in ('4d_lqr', '4d_passive')]
    lines = ps.table(runs).strip().split('\n')
    cells = [len(re.split(r'(?<!\\)\|', line)) for line in lines]
    assert set(cells) == {cells[0]}, lines
