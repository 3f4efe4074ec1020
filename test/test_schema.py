# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Validation shared by the element modules."""

from polode_ros.errors import ConfigError
from polode_ros.mechanics.elements import schema
import pytest


def test_numbers_must_be_finite_numbers_with_their_sign():
    assert schema.number(3, 'k', 'f') == 3.0
    for value, opts, why in ((True, {}, 'expected a number'), ('1', {}, 'expected a number'),
                             (float('inf'), {}, 'finite'), (0.0, {'positive': True}, 'positive'),
                             (-1.0, {'nonneg': True}, 'negative')):
        with pytest.raises(ConfigError, match=why) as err:
            schema.number(value, 'springs.s.stiffness', 'f.yaml', **opts)
        assert str(err.value).startswith('f.yaml: springs.s.stiffness: ')


def test_damping_command_fields():
    got = schema.damping_command({'nominal': 3593, 'bounds': [1000, 50000]}, 'dampers.u', 'f')
    assert got == {'nominal': 3593.0, 'bounds': (1000.0, 50000.0)}
    with pytest.raises(ConfigError, match='missing'):
        schema.need({}, 'travel', 'bump_stops.b', 'f')
