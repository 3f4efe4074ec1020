# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The nodes' parameter tables: documented as declared, values checked."""

import os
import sys

from conftest import ROOT
from polode_ros.params.settings import (check_value, CONTROLLER, DRIVER, ESTIMATOR,
                                        markdown_table, PLANT)
import pytest


@pytest.mark.parametrize('node, table', [('plant_sim', PLANT), ('controller', CONTROLLER),
                                         ('mr_damper_driver', DRIVER),
                                         ('state_estimator', ESTIMATOR)])
def test_the_docs_give_every_parameter_from_its_table(node, table, tmp_path):
    # the ROS usage page includes the table docs/generate.py writes from the declarations
    sys.path.insert(0, os.path.join(ROOT, 'docs'))
    import generate
    generate.write_all(str(tmp_path))
    with open(tmp_path / f'params_{node}.md', encoding='utf-8') as stream:
        assert stream.read() == markdown_table(table)
    with open(os.path.join(ROOT, 'docs', 'ros.md'), encoding='utf-8') as stream:
        page = stream.read()
    assert (f'## {node} parameters\n\n```{{include}} _generated/params_{node}.md\n```'
            in page)
    for p in table:
        assert f'`{p.name}`' in markdown_table(table)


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
    from polode_ros.params.settings import resolve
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
