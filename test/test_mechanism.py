# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Kinematics: exact constraints, velocity transform, and roll centres by Kennedy's theorem."""

from conftest import rng
import numpy as np
from polode_ros.mechanics.diagnostics import kinematic_instant_centre
import pytest


def _line_intersection(p1, p2, p3, p4):
    """Intersection of line p1-p2 with line p3-p4 (plain 2x2 algebra)."""
    p1, p2, p3, p4 = (np.asarray(p, float) for p in (p1, p2, p3, p4))
    d1, d2 = p2 - p1, p4 - p3
    mat = np.array([[d1[0], -d2[0]], [d1[1], -d2[1]]])
    s, _ = np.linalg.solve(mat, p3 - p1)
    return p1 + s * d1


def kennedy_roll_centre(points, upper):
    """
    Roll centre by Kennedy's theorem, independent of the engine.

    Each wheel's instant centre relative to the body is the intersection of its two arms
    (``upper``-N and O-P); the body's centre relative to ground lies on the line through the
    wheel's ground hinge W and that point, for both wheels.
    """
    lines = []
    for side, w in (('L', (-0.91, 0.0)), ('R', (0.91, 0.0))):
        i_wb = _line_intersection(points[f'{upper}_{side}'], points[f'N_{side}'],
                                  points[f'O_{side}'], points[f'P_{side}'])
        lines.append((w, i_wb))
    return _line_intersection(lines[0][0], lines[0][1], lines[1][0], lines[1][1])


def _points(mech):
    return {name: p.at for name, p in mech.spec.points.items()}


def test_constraint_jacobian_matches_finite_differences(mdss, dass):
    g = rng(1)
    for mech in (dass, mdss):
        q = mech.q0 + 0.02 * g.standard_normal(mech.n)
        jac = mech.constraint_jacobian(q[None])[0]
        fd = np.empty_like(jac)
        for j in range(mech.n):
            e = np.zeros(mech.n)
            e[j] = 1e-6
            fd[:, j] = (mech.constraint_values((q + e)[None])[0]
                        - mech.constraint_values((q - e)[None])[0]) / 2e-6
        assert np.allclose(jac, fd, rtol=1e-7, atol=1e-9)


def test_dependent_solve_closes_links_exactly(dass, mdss):
    # Within the linkage's range: the DASS arms reach a toggle near 0.075 rad of roll.
    g = rng(2)
    for mech in (dass, mdss):
        for _ in range(20):
            qi = mech.q0[mech.ind] + g.uniform(-0.04, 0.04, mech.ni)
            q = mech.solve_dependent(qi[None], mech.q0[mech.dep][None])
            assert np.max(np.abs(mech.length_residual(q))) < 1e-12


def test_dof_of_the_paper_mechanisms(dass, mdss):
    assert dass.dof(dass.q0) == 1
    assert mdss.dof(mdss.q0) == 3
    assert mdss.dof(mdss.q0, ['u_L1', 'u_R1']) == 1
    assert mdss.dof(mdss.q0, ['u_L2', 'u_R2']) == 1
    assert mdss.dof(mdss.q0, mdss.dampers) == 0


def test_dass_roll_centre_is_kennedys(dass):
    kc = kinematic_instant_centre(dass, dass.q0)
    expected = kennedy_roll_centre(_points(dass), 'M')
    assert kc.valid and kc.dof == 1
    assert np.allclose(kc.point, expected, atol=1e-9)
    assert expected[1] < 0.0       # under the road plane, as the paper says (§4)


@pytest.mark.parametrize('locked, upper', [(('u_L1', 'u_R1'), 'M'), (('u_L2', 'u_R2'), 'Q')])
def test_mdss_roll_centres_rc1_rc2_are_kennedys(mdss, locked, upper):
    kc = kinematic_instant_centre(mdss, mdss.q0, locked)
    assert kc.valid and kc.dof == 1
    assert np.allclose(kc.point, kennedy_roll_centre(_points(mdss), upper), atol=1e-9)


def test_kennedy_holds_away_from_the_design_position(dass):
    # Rolled configuration: rebuild the points from the engine and construct again.
    q = dass.solve_dependent(np.array([[0.04]]), dass.q0[dass.dep][None])
    pos, _ = dass.point_positions(q)
    pts = {name: pos[0, dass.point_index[name]] for name in dass.spec.points}
    kc = kinematic_instant_centre(dass, q[0])
    # the wheels rotate about their fixed contact points W
    lines = []
    for side, w in (('L', (-0.91, 0.0)), ('R', (0.91, 0.0))):
        i_wb = _line_intersection(pts[f'M_{side}'], pts[f'N_{side}'], pts[f'O_{side}'],
                                  pts[f'P_{side}'])
        lines.append((w, i_wb))
    expected = _line_intersection(lines[0][0], lines[0][1], lines[1][0], lines[1][1])
    assert np.allclose(kc.point, expected, atol=1e-9)


def test_kinematic_centre_undefined_with_three_freedoms(mdss):
    kc = kinematic_instant_centre(mdss, mdss.q0)
    assert kc.dof == 3 and not kc.valid and np.all(np.isfinite(kc.point))
