# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Scenario files: a model, a force law, a damping and the run's steps, validated."""

import numpy as np
from polode_ros.errors import ConfigError
from polode_ros.simulation.scenario import load_scenario, parse_scenario
import pytest


def test_the_shipped_free_scenario(dass):
    sc = load_scenario('scenario_free')
    assert sc.mech.name == 'half_car_dass' and sc.duration > 0 and sc.step > 0
    assert np.array_equal(sc.damping, dass.u_nominal)
    assert sc.force(0.0).shape == (1,)


def test_bad_scenarios_name_the_key():
    with pytest.raises(ConfigError, match='model'):
        parse_scenario({'name': 'x'}, 'x.yaml')
    with pytest.raises(ConfigError, match='u_Q'):
        parse_scenario({'model': 'half_car_dass', 'duration': 1.0, 'damping': {'u_Q': 1.0}},
                       'x.yaml')


@pytest.mark.parametrize('data, key', [
    ({'model': 'half_car_dass', 'duration': 1.0, 'durration': 2.0}, 'durration'),
    ({'model': 'half_car_dass', 'duration': 1.0, 'excitation': {'amplitud': 1.0}},
     'excitation.amplitud')])
def test_a_key_a_scenario_does_not_have_is_refused(data, key):
    # docs/studies.md says so; a typo ran with the default before
    with pytest.raises(ConfigError, match=f'{key}: not a scenario key'):
        parse_scenario(data, 'x.yaml')
