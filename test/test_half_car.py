# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The paper's half-car results: roll frequencies, locked dampers, the free case's response."""

import numpy as np
from polode_ros.mechanics.diagnostics import kinematic_instant_centre, roll_frequency
from polode_ros.simulation.analysis import roll_frequency_response
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest


def test_mdss_with_locked_lower_dampers_has_the_dass_roll_frequency(dass, mdss):
    f_dass, _ = roll_frequency(dass)
    f_mdss, _ = roll_frequency(mdss, [1e8, 1e8, 3593.0, 3593.0])
    assert f_mdss == pytest.approx(f_dass, rel=0.01)
    # the paper's data give well under its quoted 1 Hz (DESIGN §4): about 0.71 Hz here
    assert 0.6 < f_dass < 0.85


def test_roll_inertia_about_the_kinematic_roll_centre(dass):
    kc = kinematic_instant_centre(dass, dass.q0)
    body, _ = dass.bodies['vehicle']
    d2 = np.sum((kc.point - np.array([0.0, 0.718])) ** 2)
    assert kc.j33 == pytest.approx(247.0 + 878.76 * d2, rel=1e-12)
    assert 1800 < kc.j33 < 2300        # the paper: "about 2000 kg m^2"


def test_small_amplitude_steady_state_equals_linear_frequency_response(dass):
    """At 200 N the free DASS is linear: its steady-state roll equals |G(j w)| F."""
    f, _ = roll_frequency(dass)
    amplitude = 200.0
    traj = simulate(dass, 14.0, 0.002, SineForce(1, 0, amplitude, f),
                    ConstantDamping(dass.u_nominal))
    period = 1.0 / f
    sel = traj.t >= traj.t[-1] - 4 * period
    phi = traj.x[sel, 0]
    measured = 0.5 * (phi.max() - phi.min())
    predicted = amplitude * roll_frequency_response(dass, dass.u_nominal, f)
    assert measured == pytest.approx(predicted, rel=0.02)


def test_paper_amplitude_shows_the_kinematic_nonlinearity(free_run, dass):
    """At the paper's 2 kN the roll is smaller than the linear prediction (stiffening)."""
    sc, _, _, fig = free_run
    predicted = sc.force.amplitude * roll_frequency_response(dass, sc.damping,
                                                             sc.frequency_hz)
    assert fig['roll_peak_to_peak_half_rad'] < predicted
    assert fig['roll_peak_to_peak_half_rad'] > 0.8 * predicted
