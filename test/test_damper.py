# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The tunable damper law: T = u l_dot, its power, its schema."""

import numpy as np
from polode_ros.errors import ConfigError
from polode_ros.mechanics.elements import damper
import pytest


def test_tension_power_and_derivatives():
    out = np.zeros(6)
    damper.law(np.zeros(8), 0.4, -0.2, 5000.0, np.zeros(0), out)
    assert list(out[:4]) == [-1000.0, 0.0, 5000.0, -0.2]
    assert damper.dissipation(np.zeros(8), 0.4, -0.2, 5000.0, np.zeros(0)) == 200.0
    # the power the damper delivers, -T l_dot, is the negative of what it dissipates
    assert -out[0] * -0.2 == -200.0


def test_bounds_are_checked():
    for bounds, why in (([-1.0, 5.0], 'u_min must be >= 0'), ([5.0, 1.0], 'greater'),
                        ([1.0], 'list of 2')):
        with pytest.raises(ConfigError, match=why):
            damper.parse({'bounds': bounds, 'nominal': 1.0}, 'dampers.d', 'f.yaml')
    with pytest.raises(ConfigError, match='nominal'):
        damper.parse({'bounds': [1.0, 2.0]}, 'dampers.d', 'f.yaml')
