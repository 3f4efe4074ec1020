# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The spring law: closed form, energy, preload."""

import numpy as np
from polode_ros.errors import ConfigError
from polode_ros.mechanics.elements import spring
import pytest


def test_tension_is_k_stretch_minus_preload_and_the_derivative_of_its_energy():
    p = np.zeros(8)
    p[:3] = spring.parameters({'stiffness': 4.0e4}, 0.3, 1500.0)
    out = np.zeros(6)
    for length in (0.25, 0.3, 0.35):
        spring.law(p, length, 0.0, 0.0, np.zeros(0), out)
        assert out[0] == pytest.approx(4.0e4 * (length - 0.3) - 1500.0)
        assert out[1] == 4.0e4
        h = 1e-6
        de = (spring.energy(p, length + h, np.zeros(0))
              - spring.energy(p, length - h, np.zeros(0))) / (2 * h)
        assert de == pytest.approx(out[0], rel=1e-6)
    assert spring.energy(p, 0.3, np.zeros(0)) == 0.0


def test_schema_refuses_what_it_cannot_use():
    with pytest.raises(ConfigError, match='stiffness'):
        spring.parse({'stiffness': -1.0}, 'springs.s', 'f.yaml')
    with pytest.raises(ConfigError, match='preload'):
        spring.parse({'stiffness': 1.0, 'preload': 'lots'}, 'springs.s', 'f.yaml')
    assert spring.parse({'stiffness': 1, 'preload': 'auto'}, 'k', 'f')['preload'] == 'auto'
