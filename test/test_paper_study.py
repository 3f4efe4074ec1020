# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The §4.2 comparison as `study paper` runs it: closed loops, passivity, the report."""

import json

import numpy as np
from polode_ros.mechanics.dynamics import damper_powers
from polode_ros.mechanics.stability import potential as potential_energy
from polode_ros.studies.paper_study import run_study
import pytest


@pytest.fixture(scope='session')
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp('paper')
    import polode_ros.studies.paper_study as ps
    captured = []
    original = ps.run_case

    def capture(*args, **kwargs):
        res = original(*args, **kwargs)
        captured.append(res)
        return res
    ps.run_case = capture
    try:
        summary = run_study(str(out))
    finally:
        ps.run_case = original
    return out, summary, {r['name']: r for r in captured}


def test_report_files(study):
    out, summary, _ = study
    for name in ('table.md', 'summary.json', 'roll_angle.png', 'roll_rate.png',
                 'wheel_chi.png', 'wheel_psi.png', 'rc_dass.png', 'rc_mdss_2d.png',
                 'rc_mdss_4d.png', 'J33_eq.png', 'damping_DASS.png', 'damping_MDSS_2D.png',
                 'damping_MDSS_4D.png'):
        assert (out / name).stat().st_size > 0, name
    data = json.loads((out / 'summary.json').read_text())
    assert set(data['cases']) >= {'free', 'DASS', 'MDSS_2D', 'MDSS_4D'}
    assert 'q_weights' in data['cost']
    text = (out / 'table.md').read_text()
    assert '## Who wins' in text and 'q_weights' in text


def test_controlled_roll_is_below_free(study):
    _, summary, _ = study
    cases = summary['cases']
    free = cases['free']['roll_rms_rad']
    for name in ('DASS', 'MDSS_2D'):
        assert cases[name]['completed']
        assert cases[name]['roll_rms_rad'] < free


def test_every_command_in_bounds_and_every_damper_passive(study):
    _, _, runs = study
    for name, r in runs.items():
        traj = r['traj']
        assert np.all(np.isfinite(traj.u)) and np.all(traj.u >= 0.0), name
        for _, cmd in r['log']:
            assert np.all(np.isfinite(cmd.u))
        # every damper's force, as the dynamics applies it (Theta u), does negative work
        every = max(1, traj.t.size // 400)
        power = damper_powers(traj.mech, traj.x[::every], traj.u[::every],
                              traj.force[::every], traj.qd_guess[::every])
        assert np.max(power) <= 1e-9, name


def test_control_laws_alternate_between_the_bounds(study):
    _, summary, _ = study
    assert summary['cases']['DASS']['fraction_at_bound'] > 0.5


def test_mdss_4d_leaves_its_range_because_its_sway_is_statically_unstable(study, mdss):
    """
    Independent reason for the MDSS_4D outcome: the potential energy has a saddle.

    With no rigid upper arm, the preloaded springs and the wheels (hinged at their contact
    points) make one motion of the MDSS statically unstable; dampers in [1, 50] kN s/m can
    only slow it, so the body leaves the linkage's range whatever the damping law.
    """
    _, summary, _ = study
    assert not summary['cases']['MDSS_4D']['completed']
    assert not summary['cases']['MDSS_4D passive u_max']['completed']
    q0 = mdss.q0[mdss.ind]

    def potential(qi):
        return potential_energy(mdss, qi)
    h = 1e-4
    hess = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            ei, ej = np.eye(3)[i] * h, np.eye(3)[j] * h
            hess[i, j] = (potential(q0 + ei + ej) - potential(q0 + ei - ej)
                          - potential(q0 - ei + ej) + potential(q0 - ei - ej)) / (4 * h * h)
    assert np.linalg.eigvalsh(0.5 * (hess + hess.T))[0] < -1e4
