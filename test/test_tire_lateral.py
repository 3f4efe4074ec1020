# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Lateral tire: a linear spring-damper along x, measured from the file's geometry."""

import numpy as np
from polode_ros.mechanics.elements import tire_lateral
from polode_ros.models import load_model
import pytest


def test_law_energy_and_dissipation():
    p = np.array(tire_lateral.parameters({'stiffness': 1.5e5, 'damping': 300.0}, 0.0))
    out = np.zeros(6)
    tire_lateral.law(p, 0.01, -0.2, 0.0, np.zeros(0), out)
    assert out[0] == pytest.approx(1.5e5 * 0.01 - 300.0 * 0.2)
    assert out[1] == 1.5e5 and out[2] == 300.0
    h = 1e-30
    de = tire_lateral.energy(p, 0.01 + 1j * h, np.zeros(0)).imag / h
    assert de == pytest.approx(1.5e5 * 0.01)            # T = dE/dl for the spring part
    assert tire_lateral.dissipation(p, 0.01, -0.2, 0.0, np.zeros(0)) == pytest.approx(12.0)


def test_acts_along_x_from_the_contact_point():
    mech = load_model('half_car_dass_tires')
    e = mech.elements.index('tire_y_L')
    assert mech.element_len0[e] == pytest.approx(0.0)      # W_L right above road_L
    assert np.array_equal(mech.model.eaxis[e], [1.0, 0.0])
    # moving the wheel (and with it W_L) sideways by dx stretches it by dx
    from polode_ros.mechanics.dynamics import report
    q = mech.q0.copy()
    q[mech.coordinates.index('x_L')] += 0.004
    rep = report(mech, q[None], np.zeros((1, mech.n)), mech.u_nominal,
                 mech.state_at(mech.q0[mech.ind]), np.zeros(mech.n_inputs))
    assert rep.lengths[0, e] == pytest.approx(0.004)
    assert rep.tension[0, e] == pytest.approx(1.5e5 * 0.004)
