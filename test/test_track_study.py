# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The track study: its files, the table relative to the reference, the CLI."""

import json
import os

from polode_ros.models import resolve_config
from polode_ros.studies import track_study
import pytest
import yaml

SMALL = {
    'model': os.path.abspath(resolve_config('half_car_dass_tires')),
    'step': 0.001, 'control_period': 0.005, 'settle': 1.0, 'reference': 'passive max',
    'controllers': {'passive max': {'type': 'passive', 'u': 'max'},
                    'passive min': {'type': 'passive', 'u': 'min'},
                    'ADD': {'type': 'add'}},
    'scenarios': [
        {'name': 'bump', 'event': {'kind': 'bump', 'track': 'left', 'height': 0.05,
                                   'length': 0.5, 'at': 15.0}, 'speed_kmh': 40.0,
         'duration': 2.5},
        {'name': 'steer', 'manoeuvre': {'kind': 'step_steer', 'a_ss': 0.5, 'start': 1.2,
                                        'duration': 2.5}}],
}


def test_small_track_writes_its_files(tmp_path):
    study = tmp_path / 'small.yaml'
    study.write_text(yaml.safe_dump(SMALL), encoding='utf-8')
    rows, table = track_study.run_track(str(tmp_path / 'out'), name=str(study),
                                        progress=False)
    assert len(rows) == 6 and all(r['completed'] for r in rows)
    out = tmp_path / 'out'
    data = json.loads((out / 'track.json').read_text(encoding='utf-8'))
    assert len(data['rows']) == 6
    for name in ('table.md', 'heatmap_comfort.png', 'roll_bump.png', 'roll_steer.png'):
        assert (out / name).exists(), name
    # the reference row is 1.00 in every column where it is not zero (there: absolute)
    ref = [line for line in table.splitlines() if line.startswith('| passive max')]
    assert len(ref) == 2
    assert all(c.strip('* ') in ('1.00', '–', '0') for line in ref
               for c in line.split('|')[2:-1])
    # on the bump, the soft passive car gives a lower seat acceleration than the stiff one
    bump = {r['controller']: r for r in rows if r['scenario'] == 'bump'}
    wk = 'seat_vertical_acc_wk_rms_m_s2'
    assert bump['passive min'][wk] < bump['passive max'][wk]
    assert bump['passive min']['tire_z_L.dynamic_load_ratio'] > 0.0


def test_unknown_reference_is_a_clear_error(tmp_path):
    from polode_ros.errors import ConfigError
    bad = dict(SMALL, reference='nobody')
    study = tmp_path / 'bad.yaml'
    study.write_text(yaml.safe_dump(bad), encoding='utf-8')
    with pytest.raises(ConfigError, match='reference'):
        track_study.load_track(str(study))


@pytest.mark.slow
def test_quick_track_holds_the_reference(tmp_path):
    # `study track --quick` (about a minute here): every scenario has its reference row,
    # and every passive-max run holds
    rows, _ = track_study.run_track(str(tmp_path), quick=True, progress=False)
    _, study = track_study.load_track()
    assert {r['scenario'] for r in rows} == set(study['quick'])
    assert all(r['completed'] for r in rows if r['controller'] == 'passive max')
