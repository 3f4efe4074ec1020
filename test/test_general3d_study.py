# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``study general3d``: its files, their columns, and what they must satisfy."""

import csv
import json
import os
import subprocess
import sys

from conftest import ROOT
import numpy as np
from polode_ros.studies import general3d_study


def _table(path):
    with open(path, encoding='utf-8') as stream:
        rows = list(csv.reader(stream))
    return rows[0], np.array(rows[1:], float)


def test_a_case_writes_its_trajectory_axode_and_summary(tmp_path):
    case = {'model': 'spatial_elemental_planar', 'duration': 0.5, 'v_g': [0.05, 0.0, 0.0],
            'omega': [0.0, 0.0, 0.4]}
    res = general3d_study.run_case('elemental_planar', case, 0.001, str(tmp_path))
    head, traj = _table(tmp_path / 'trajectory.csv')
    assert head[:8] == ['t', 'x_G', 'y_G', 'z_G', 'qw', 'qx', 'qy', 'qz']
    assert 's_link' in head and traj.shape[0] == 501
    # the rigid link keeps its length; the attitude stays a unit quaternion
    s_link = traj[:, head.index('s_link')]
    assert np.ptp(s_link) < 1e-10
    assert np.allclose(np.linalg.norm(traj[:, 4:8], axis=1), 1.0, atol=1e-10)
    head_a, axode = _table(tmp_path / 'axode.csv')
    assert head_a[:4] == ['t', 'x_IC', 'y_IC', 'z_IC']
    # a planar motion: the axis stays normal to the plane, without pitch (where the body
    # turns: as omega passes 0 the axis is undefined and 1e-10 of out-of-plane motion,
    # what the 1e6 m links leave, tilts it)
    turning = np.linalg.norm(traj[:, 11:14], axis=1) > 0.05
    assert turning.sum() > 100
    assert np.allclose(np.abs(axode[turning, head_a.index('ez')]), 1.0, atol=1e-6)
    assert np.max(np.abs(axode[turning, head_a.index('pitch_m_rad')])) < 1e-6
    # J about the axis is at least J_G (Huygens-Steiner)
    assert np.all(axode[:, head_a.index('J_axis_kg_m2')] >= 1.0 / 6.0 - 1e-12)
    summary = json.loads((tmp_path / 'summary.json').read_text(encoding='utf-8'))
    assert summary['energy_J']['end'] < summary['energy_J']['start']      # damped
    assert len(res['linear_modes']) == 2                # the square's two in-plane modes
    assert (tmp_path / 'axode.png').exists()


def test_the_command_runs_one_case_and_refuses_an_unknown_one(tmp_path):
    env = dict(os.environ, PYTHONPATH=ROOT, OPENBLAS_NUM_THREADS='1')
    bad = subprocess.run([sys.executable, '-m', 'polode_ros.study', 'general3d', '--case',
                          'nosuch', '--out', str(tmp_path)], capture_output=True, text=True,
                         env=env, timeout=300)
    assert bad.returncode == 2 and 'Traceback' not in bad.stderr
    assert "no case 'nosuch'" in bad.stderr


def test_a_case_with_controllers_runs_each_and_their_commands_stay_in_bounds(tmp_path):
    case = {'model': 'spatial_car_body_8', 'duration': 0.3, 'omega': [0.3, 0.15, 0.0],
            'loads': {'torque': {'amplitude': [1500.0, 2500.0, 0.0], 'frequency_hz': 1.2}},
            'axis_reference': {'point': [0.0, 0.0, 0.9], 'direction': [1.0, 0.6, 0.0],
                               'amplitude': 0.003, 'frequency_hz': 1.2},
            'controllers': {'passive max': {'type': 'passive', 'u': 'max'},
                            'polode LQR': {'type': 'lqr', 'q_weights': {'phi': 1e4,
                                                                        'theta': 1e4}}}}
    res = general3d_study.run_case('car', case, 0.001, str(tmp_path))
    assert set(res['controllers']) == {'passive max', 'polode LQR'}
    head, traj = _table(tmp_path / 'polode_LQR' / 'trajectory.csv')
    u = traj[:, [i for i, h in enumerate(head) if h.startswith('u_')]]
    assert u.shape[1] == 8 and np.all(u >= 200.0 - 1e-9) and np.all(u <= 3.0e4 + 1e-9)
    assert np.ptp(u) > 0.0                               # the LQR varies its commands
    assert (tmp_path / 'summary.json').exists()
    assert (tmp_path / 'passive_max' / 'axode.csv').exists()
    assert 'car: polode LQR' in general3d_study.describe(res)
    err = res['controllers']['polode LQR']['axis_target_error']
    assert err['distance_median_m'] >= 0.0 and 0.0 <= err['tilt_median_deg'] <= 90.0
