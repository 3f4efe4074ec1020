# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The compiled model structure: what the mechanism puts in each table."""

import numpy as np
from polode_ros.mechanics.elements import KIND
from polode_ros.mechanics.model import Model


def test_the_model_tables_describe_the_half_car(dass, mdss):
    for mech in (dass, mdss):
        m = mech.model
        assert isinstance(m, Model) and m.n == mech.n
        assert m.ea.size == len(mech.elements) == m.ekind.size == m.eparam.shape[0]
        # each damping command is taken by exactly one element, and that one takes it
        assert np.array_equal(m.eu[m.uel], np.arange(len(mech.dampers)))
        assert np.sum(m.eu >= 0) == len(mech.dampers)
        kinds = {mech.elements[e]: k for e, k in enumerate(m.ekind)}
        assert all(kinds[d] == KIND['damper'] for d in mech.dampers)
        assert all(kinds[s] == KIND['spring'] for s in mech.springs)
        assert m.nz == 0 and np.all(m.enz == 0)
        # a spring's parameters: k, its length at rest, k l0 + preload
        for k, s in enumerate(mech.springs):
            e = mech.elements.index(s)
            assert m.eparam[e, 0] == mech.spring_k[k]
            assert np.isclose(m.eparam[e, 2], mech.spring_k[k] * m.eparam[e, 1]
                              + mech.spring_preload[k])
