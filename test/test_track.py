# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Track scenarios as data: each kind fills its part of the input vector."""

import numpy as np
from polode_ros.errors import ConfigError
from polode_ros.models import load_model
from polode_ros.simulation.track import build_inputs
import pytest


@pytest.fixture(scope='module')
def car():
    return load_model('half_car_dass_tires')


def test_inputs_vector_layout(car):
    assert car.forces == ['F', 'a_y'] and car.roads == ['left', 'right']
    assert car.n_inputs == 6


def test_road_drives_both_tracks(car):
    inputs, duration = build_inputs(car, {'name': 'r', 'road': {'class': 'C', 'speed_kmh': 50,
                                                                'seed': 1}, 'duration': 6.0})
    t = np.linspace(0.0, duration, 60001)
    f, r = inputs.sample(t)
    assert duration == 6.0 and f.shape == (60001, 6)
    assert np.all(f[:, :2] == 0.0)
    assert np.std(f[:, 2]) > 1e-3 and np.std(f[:, 3]) > 1e-3       # heights, m
    assert not np.allclose(f[:, 2], f[:, 3])                         # independent tracks
    # the height's rate is the derivative of the height along time
    assert np.allclose(np.gradient(f[:, 2], t), f[:, 4], atol=0.02 * np.abs(f[:, 4]).max())
    assert np.array_equal(r[:, 2], f[:, 4])


def test_event_is_under_one_track(car):
    inputs, _ = build_inputs(car, {'name': 'b', 'event': {'kind': 'pothole', 'track': 'right',
                                                          'height': 0.05, 'length': 0.4,
                                                          'at': 5.0},
                                   'speed_kmh': 36.0, 'duration': 2.0})
    f, _ = inputs.sample(np.linspace(0.0, 2.0, 2001))
    assert np.all(f[:, 2] == 0.0) and f[:, 3].min() == pytest.approx(-0.05, rel=1e-3)
    # reached at x = 5 m, 36 km/h: t = 0.5 s
    t_hole = np.linspace(0.0, 2.0, 2001)[np.argmin(f[:, 3])]
    assert t_hole == pytest.approx(0.5 + 0.2 / 10.0, abs=2e-3)


def test_manoeuvre_and_force(car):
    inputs, duration = build_inputs(car, {'name': 's', 'manoeuvre': {
        'kind': 'step_steer', 'a_ss': 4.0, 'start': 1.0, 'duration': 5.0}})
    f, _ = inputs.sample(np.array([0.5, 4.0]))
    assert duration == 5.0 and f[1, 1] == pytest.approx(4.0) and f[0, 1] == 0.0
    inputs, _ = build_inputs(car, {'name': 'p', 'force': {'amplitude': 2000.0,
                                                          'frequency_hz': 0.5}}, quick=True)
    assert inputs(0.5)[0] == pytest.approx(2000.0)
    _, duration = build_inputs(car, {'name': 'p', 'force': {'amplitude': 1.0,
                                                            'frequency_hz': 1.0}}, quick=True)
    assert duration == 4.0


def test_bad_entries_are_clear_errors(car):
    with pytest.raises(ConfigError, match='exactly one of'):
        build_inputs(car, {'name': 'x', 'force': {}, 'road': {}})
    with pytest.raises(ConfigError, match='event.kind'):
        build_inputs(car, {'name': 'x', 'event': {'kind': 'wall', 'height': 1.0,
                                                  'length': 1.0}})
    hinged = load_model('half_car_dass')
    with pytest.raises(ConfigError, match='no frame_acceleration'):
        build_inputs(hinged, {'name': 'x', 'manoeuvre': {'kind': 'step_steer'}})


def test_a_scenario_is_found_by_name_and_a_wrong_name_lists_the_names():
    from polode_ros.simulation.track import scenario_entry
    entry, path = scenario_entry('bump')
    assert entry['event']['kind'] == 'bump' and path.endswith('study_track.yaml')
    with pytest.raises(ConfigError, match="no scenario 'bumpy'.*'road C 50'"):
        scenario_entry('bumpy')


@pytest.mark.parametrize('text, key', [
    ('model: [a\n', '<yaml>'), ('- 1\n', '<file>'), ('model: x\n', 'step'),
    ('model: x\nstep: 0.001\ncontrol_period: 0.005\ncontrollers: {}\nscenarios: []\n'
     'reference: p\nsetle: 2.0\n', 'setle')])    # a typo ran with the default before
def test_a_bad_track_file_names_the_file_and_the_key(tmp_path, text, key):
    from polode_ros.simulation.track import load_track
    path = tmp_path / 'track.yaml'
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_track(str(path))
    assert err.value.key == key and str(path) in str(err.value)
