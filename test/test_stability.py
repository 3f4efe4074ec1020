# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Static stability: the reduced potential Hessian, k*, and the stiffened MDSS."""

import json

import numpy as np
from polode_ros.mechanics import stability as st
from polode_ros.models import load_model
from polode_ros.studies import study
import pytest


def test_the_mdss_is_a_saddle_and_the_dass_is_not(mdss, dass):
    assert np.max(np.abs(st.potential_gradient(mdss))) < 1e-3   # the static equilibrium
    lam = st.stability(mdss)['eigenvalues']
    assert lam == sorted(lam) and lam[0] < -1e4 and lam[1] > 0
    assert st.stability(dass)['eigenvalues'][0] > 0
    assert st.stability(dass)['k_star'] == 0.0


def test_k_star_is_where_the_smallest_eigenvalue_crosses_zero(mdss):
    k_mat = st.potential_hessian(mdss)
    g_mat = st.parallel_stiffness(mdss)
    ks = st.k_star(k_mat, g_mat)
    assert 1e3 < ks < 1e6
    assert st.smallest_eigenvalue(k_mat + 0.999 * ks * g_mat) < 0
    assert st.smallest_eigenvalue(k_mat + 1.001 * ks * g_mat) > 0


def test_stiff_model_has_the_predicted_hessian(mdss):
    """Independent construction: the file's real parallel springs through the energy."""
    stiff = load_model('half_car_mdss_stiff')
    res = st.stability(mdss)
    predicted = np.array(res['eigenvalues_at_1.5_k_star'])
    got = np.array(st.stability(stiff)['eigenvalues'])
    assert got[0] > 0
    assert np.allclose(got, predicted, rtol=1e-4)
    # its main springs carry the MDSS's preload: the parallel ones are free at rest
    assert np.allclose(stiff.spring_preload[:2], mdss.spring_preload)
    assert stiff.spring_preload[2:] == pytest.approx(0.0)


def test_stability_command_prints_json_for_both_mounts(capsys):
    assert study.main(['stability', 'half_car_mdss', '--json']) == 0
    base = json.loads(capsys.readouterr().out)
    assert study.main(['stability', 'half_car_mdss', '--mount-B', '-0.6', '0.9', '--json']) == 0
    moved = json.loads(capsys.readouterr().out)
    assert moved['mount_B_L'] == [-0.6, 0.9] and base['mount_B_L'] == [-0.48, 1.0]
    for res in (base, moved):
        assert res['eigenvalues'][0] < 0 and res['k_star'] > 0
    assert moved['k_star'] != pytest.approx(base['k_star'], rel=1e-6)


def test_the_report_of_a_run_that_left_its_range_says_why(mdss, dass):
    from polode_ros.simulation.simulate import Trajectory
    from polode_ros.ros_tools.report import divergence_note

    def traj(mech):
        return Trajectory(mech, np.array([0.0, 7.28]), np.zeros((2, mech.nx)),
                          np.zeros((2, len(mech.dampers))), np.zeros((2, 1)),
                          np.zeros((2, mech.dep.size)), 'left its range')
    note = divergence_note(mdss, traj(mdss))
    assert 'saddle' in note and 'k* = 3.635e+04 N/m' in note and '7.28 s' in note
    assert 'statically stable' in divergence_note(dass, traj(dass))
