# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The study tool as a user runs it: analyze, run, and one-line errors."""

import json
import os
import subprocess
import sys

from conftest import ROOT
import yaml


def _study(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=ROOT)
    return subprocess.run([sys.executable, '-m', 'polode_ros.study', *args], cwd=cwd or ROOT,
                          env=env, capture_output=True, text=True, timeout=300)


def test_analyze_json_reports_dof_centre_and_roll_frequency():
    res = _study('analyze', 'half_car_mdss', '--lock', 'u_L2', 'u_R2', '--json')
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert data['dof'] == 1 and data['locked'] == ['u_L2', 'u_R2']
    x, y = data['kinematic_instant_centre']
    assert abs(x) < 1e-9 and y > 0.718        # RC_2 lies above the body's centre
    plain = _study('analyze', 'half_car_dass')
    assert 'damped roll frequency' in plain.stdout


def test_run_writes_csv_plots_and_summary(tmp_path):
    scenario = tmp_path / 'short.yaml'
    scenario.write_text(yaml.safe_dump({
        'name': 'short', 'model': 'half_car_dass', 'duration': 1.0, 'step': 0.002,
        'excitation': {'force': 'F', 'amplitude': 2000.0, 'frequency': 'roll'}}))
    out = tmp_path / 'out'
    res = _study('run', str(scenario), '--out', str(out))
    assert res.returncode == 0, res.stderr
    for name in ('timeseries.csv', 'roll_angle.png', 'roll_rate.png', 'instant_centre.png',
                 'J33_eq.png', 'summary.json'):
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['energy_balance_error_rel'] < 0.005
    lines = (out / 'timeseries.csv').read_text().splitlines()
    assert len(lines) == 1 + 501
    assert lines[0].startswith('t,x_G,y_G,phi,chi,psi')


def test_bad_input_gives_one_line_not_a_traceback(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('model: half_car_dass\nduration: -3\n')
    for args in (('run', str(bad)), ('analyze', 'no_such_model'),
                 ('analyze', 'half_car_dass', '--lock', 'u_X')):
        res = _study(*args)
        assert res.returncode == 2
        assert 'Traceback' not in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1
        assert res.stderr.startswith('study: error: ')


def test_road_arguments_out_of_bounds_are_refused_with_one_line(tmp_path):
    # before: --length inf and 1e12 ended in a traceback (OverflowError, a 36 TiB
    # allocation), 1e8 ran unbounded, and a negative or NaN coherence, a negative track
    # width, exited 0 (a right track of NaN)
    base = ('road', '--class', 'C', '--dx', '0.1', '--out', str(tmp_path / 'r.csv'))
    for extra, says in ((('--length', 'inf'), 'finite length'),
                        (('--length', '1e12'), 'samples, more than'),
                        (('--length', '1e8'), 'samples, more than'),
                        (('--length', '100', '--coherence', '-1'), 'coherence'),
                        (('--length', '100', '--coherence', 'nan'), 'coherence'),
                        (('--length', '100', '--track-width', '-2'), 'track width')):
        res = _study(*base, *extra)
        assert res.returncode == 2, (extra, res.stderr)
        assert len(res.stderr.strip().splitlines()) == 1 and says in res.stderr, res.stderr
    res = _study(*base, '--length', '100', '--coherence', '0.5')
    assert res.returncode == 0 and '1000 points' in res.stdout


def test_a_copied_model_file_finds_the_model_it_takes_its_preloads_from(tmp_path):
    # half_car_dass takes its spring preloads {from: half_car_mdss.yaml}: a copy alone in
    # another folder looked for it beside itself and failed
    copy = tmp_path / 'my_car.yaml'
    copy.write_text(open(os.path.join(ROOT, 'config', 'half_car_dass.yaml'),
                         encoding='utf-8').read(), encoding='utf-8')
    res = _study('analyze', str(copy), '--json', cwd=str(tmp_path))
    assert res.returncode == 0, res.stderr
    ref = _study('analyze', 'half_car_dass', '--json')
    assert json.loads(res.stdout) == json.loads(ref.stdout)
    gone = tmp_path / 'lost.yaml'
    gone.write_text(copy.read_text().replace('half_car_mdss.yaml', 'nowhere.yaml'))
    res = _study('analyze', str(gone), cwd=str(tmp_path))
    assert res.returncode == 2 and 'no nowhere.yaml beside this file' in res.stderr
