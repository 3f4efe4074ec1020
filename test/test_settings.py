# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The nodes' parameter tables: documented in the README as declared, values checked."""

import os

from conftest import ROOT
from polode_ros.nodes.settings import (check_value, CONTROLLER, DRIVER, ESTIMATOR,
                                       markdown_table, PLANT)
import pytest


@pytest.mark.parametrize('head, table', [('### plant_sim parameters', PLANT),
                                         ('### controller parameters', CONTROLLER),
                                         ('### mr_damper_driver parameters', DRIVER),
                                         ('### state_estimator parameters', ESTIMATOR)])
def test_readme_documents_every_parameter_as_declared(head, table):
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as stream:
        text = stream.read()
    assert head + '\n\n' + markdown_table(table) in text


@pytest.mark.parametrize('name, value, reason', [
    ('step_deadline', 0.0, 'below'), ('start_subscribers', 1.5, 'expected'),
    ('command_timeout', float('nan'), 'finite'), ('timing_mode', 'fast', 'one of'),
])
def test_bad_values_are_refused_with_the_reason(name, value, reason):
    p = next(p for p in PLANT + CONTROLLER if p.name == name)
    got = check_value(p, value)
    assert got is not None and reason in got and got.startswith(name)


def test_arrays_as_rclpy_delivers_them_are_accepted():
    """``ros2 param set`` sends double_array_value; rclpy hands over an array.array."""
    import array
    p = next(p for p in CONTROLLER if p.name == 'q_weights')
    for value in (array.array('d', [2e4, 400.0]), (2e4, 400.0), [2e4, 400.0]):
        assert check_value(p, value) is None
    assert 'finite' in check_value(p, array.array('d', [float('nan')]))


def test_every_default_is_real_and_follows_the_model():
    from polode_ros.models import load_model
    from polode_ros.nodes.settings import resolve
    for table in (PLANT, CONTROLLER):
        values = resolve(table, {})
        for p in table:
            v = values[p.name]
            assert v is not None and v != [''] and v != [-1.0], p.name
    plant = resolve(PLANT, {'model': 'half_car_mdss'})
    mdss = load_model('half_car_mdss')
    assert plant['damper_names'] == mdss.dampers and plant['u_max'] == mdss.u_max.tolist()
    assert plant['timing_mode'] == 'realtime' and plant['duration'] == float('inf')
    assert plant['start_subscribers'] == 0
    assert resolve(PLANT, {'timing_mode': 'lockstep'})['start_subscribers'] == 1
    dass = resolve(PLANT, {})
    assert dass['model'] == 'half_car_dass'
    assert dass['excitation_frequency'] == pytest.approx(0.7099, abs=1e-4)
