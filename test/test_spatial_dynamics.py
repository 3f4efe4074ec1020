# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The 3D engine (§2.3): energy, damper power, constraints, and the planar engine's results.

``spatial_elemental_planar`` is the §2.2 square embedded in 3D; the planar engine
(``elemental_square``) is the independent construction it must reproduce.
"""

import numpy as np
from polode_ros.mechanics.dynamics import Dynamics
from polode_ros.mechanics.spatial import attitude, spatial_dynamics as dyn
from polode_ros.mechanics.spatial.screw_axis import screw_axis
from polode_ros.models import load_body3d, load_model, resolve_config
import pytest
import yaml


def _moving(m, seed):
    rng = np.random.default_rng(seed)
    x = dyn.initial_state(m)
    x[0:3] += rng.normal(0, 0.01, 3)
    x[3:7] = attitude.product(x[3:7], attitude.exp_map(rng.normal(0, 0.02, 3)))
    x[7:13] = rng.normal(0, 0.2, 6)
    return dyn.project(m, x)


def test_with_every_damper_at_zero_the_energy_is_conserved():
    m = load_body3d('spatial_hexapod')
    x0 = _moving(m, 1)
    _, xs, _ = dyn.simulate(m, x0, 1.0, 1e-3, u=np.zeros(6))
    e = np.array([sum(dyn.energy(m, x)) for x in xs])
    assert np.max(np.abs(e - e[0])) < 1e-7 * abs(e[0] - sum(dyn.energy(m, dyn.initial_state(
        m)))) + 1e-9
    assert np.max(np.abs(np.linalg.norm(xs[:, 3:7], axis=1) - 1.0)) < 1e-14


@pytest.mark.parametrize('name', ['spatial_hexapod', 'spatial_elemental_planar'])
def test_every_dampers_power_is_negative_and_the_power_balance_holds(name):
    m = load_body3d(name)
    rng = np.random.default_rng(2)
    for seed in range(10):
        x = _moving(m, seed)
        u = rng.uniform(m.u_min, np.minimum(m.u_max, 2.0e4))
        powers = dyn.damper_powers(m, x, u)
        assert np.all(powers[m.damper_index] <= 0.0)
        # dE/dt along the motion, by a central step of E along dx/dt, is the elements'
        # non-conservative power: the dampers' (the rigid links do no work, gravity and
        # the springs are in E)
        xd = dyn.xdot(m, x, u)
        eps = 1e-6
        rate = (sum(dyn.energy(m, x + eps * xd)) - sum(dyn.energy(m, x - eps * xd))) / (2 * eps)
        assert abs(rate - powers[m.damper_index].sum()) < 1e-6 * max(1.0, abs(rate))


def test_the_rigid_links_hold_their_lengths():
    m = load_body3d('spatial_elemental_planar')
    x0 = dyn.initial_state(m)
    x0[7], x0[12] = 0.05, 0.4
    _, xs, _ = dyn.simulate(m, dyn.project(m, x0), 1.0, 1e-3)
    # to round-off of each length: 1e-12 m on the in-plane link, 1e-10 m on the 1e6 m ones
    scale = np.maximum(m.rigid_length, 1.0)
    worst = max(np.max(np.abs(dyn.constraint_rows(m, x)[1]) / scale) for x in xs)
    assert worst < 1e-15 * 1e3
    assert np.max(np.abs(xs[:, 2])) < 1e-9        # held in its plane


def _locked(name):
    """Return the elemental model with damper ``name`` a rigid link, the other free."""
    with open(resolve_config('spatial_elemental_planar'), encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    locked = next(d for d in data['dampers'] if d['name'] == name)
    data['links'].append({'name': name, 'between': locked['between']})
    data['dampers'] = [dict(d, nominal=0.0) for d in data['dampers'] if d['name'] != name]
    from polode_ros.mechanics.spatial.spatial_model import parse_body
    return parse_body(data, name)


def _frequency(m):
    """Return the undamped natural frequency at rest: the linearization's eigenvalues."""
    x0 = dyn.initial_state(m)
    u = np.zeros(len(m.dampers))
    h = 1e-7
    jac = np.column_stack([(dyn.xdot(m, x0 + h * e, u) - dyn.xdot(m, x0 - h * e, u)) / (2 * h)
                           for e in np.eye(x0.size)])
    lam = np.linalg.eigvals(jac)
    osc = lam[(np.abs(lam.real) < 1e-4) & (lam.imag > 1.0)]
    return osc.imag


@pytest.mark.parametrize('name, expected', [('c1', np.sqrt(150.0)), ('c2', np.sqrt(300.0))])
def test_the_locked_cases_have_the_frequencies_of_eq_5_and_7(name, expected):
    freq = _frequency(_locked(name))
    assert freq.size == 1 and abs(freq[0] - expected) < 1e-5 * expected


def test_the_planar_engines_dynamics_and_ic_path_are_reproduced():
    planar = load_model('elemental_square')
    m = load_body3d('spatial_elemental_planar')
    d2 = Dynamics(planar)
    rng = np.random.default_rng(5)
    u = np.array([3.0, 0.7])
    i_x, i_y, i_phi = (planar.coordinates.index(c) for c in ('x_G', 'y_G', 'phi'))
    for _ in range(20):
        x2 = d2.initial_state()
        x2[:planar.ni] += rng.normal(0, 0.02, planar.ni)
        x2[planar.ni:2 * planar.ni] = rng.normal(0, 0.5, planar.ni)
        ev = d2.evaluate(x2, np.zeros(planar.n_inputs))
        q, qd = ev.q[0], ev.qdot[0]
        acc2 = ev.f(u)[0][planar.ni:2 * planar.ni]
        x3 = np.concatenate([[q[i_x], q[i_y], 0.0], attitude.exp_map([0, 0, q[i_phi]]),
                             [qd[i_x], qd[i_y], 0.0], [0.0, 0.0, qd[i_phi]]])
        x3 = dyn.project(m, x3)
        a3 = dyn.xdot(m, x3, u)
        acc3 = {'x_G': a3[7], 'phi': a3[12]}
        for k, name in enumerate(planar.coordinates[j] for j in planar.ind):
            assert abs(acc3[name] - acc2[k]) < 1e-9 * max(1.0, abs(acc2[k])), name
        ic3 = screw_axis(x3, m.mass, m.inertia)['x_ic']
        omega = qd[i_phi]
        ic2 = np.array([q[i_x] - qd[i_y] / omega, q[i_y] + qd[i_x] / omega])
        # in the plane to 1e-9 m; out of it the 1e6 m links hold the body to first order
        # only: a point moved d in the plane tilts its link by d / 1e6, which leaves the
        # body an out-of-plane velocity of that order and moves the axis point by up to
        # 1e-8 m times its distance from G (several metres where omega is small)
        reach = max(1.0, float(np.linalg.norm(ic2 - q[[i_x, i_y]])))
        assert np.allclose(ic3[:2], ic2, atol=1e-9) and abs(ic3[2]) < 1e-8 * reach


def _nums(*values):
    return ' '.join(repr(float(v)) for v in np.ravel(values))


def _mjcf(m, x0):
    """Return the MJCF of a body model: a free body, its links as spatial tendons."""
    x_g, q = x0[0:3], x0[3:7]
    j = m.inertia
    sites_world = ''.join(f'<site name="a{e}" pos="{_nums(a)}"/>'
                          for e, a in enumerate(np.vstack([m.anchor, m.rigid_anchor])))
    sites_body = ''.join(f'<site name="p{e}" pos="{_nums(p)}"/>'
                         for e, p in enumerate(np.vstack([m.rho, m.rigid_rho])))
    tendons = []
    for e, module in enumerate(m.kinds):
        k, kl0p = ((m.params[e, 0], m.params[e, 2]) if module.__name__.endswith('spring')
                   else (0.0, 0.0))
        rest = (kl0p / k) if k > 0 else 0.0        # T = k l - (k l0 + P) = 0 there
        c = m.u_nominal[list(m.damper_index).index(e)] if e in m.damper_index else 0.0
        tendons.append(f'<spatial name="t{e}" stiffness="{_nums(k)}" springlength='
                       f'"{_nums(rest)}" damping="{_nums(c)}"><site site="a{e}"/>'
                       f'<site site="p{e}"/></spatial>')
    n_e = m.n_elements
    for r in range(m.rigid_length.size):
        tendons.append(f'<spatial name="t{n_e + r}"><site site="a{n_e + r}"/>'
                       f'<site site="p{n_e + r}"/></spatial>')
    eq = ''.join(f'<tendon tendon1="t{n_e + r}" solref="0.0002 1" solimp="0.9999 0.9999 '
                 f'0.001"/>' for r in range(m.rigid_length.size))
    inertia = _nums(j[0, 0], j[1, 1], j[2, 2], j[0, 1], j[0, 2], j[1, 2])
    return (f'<mujoco><option timestep="2e-4" integrator="RK4" gravity="{_nums(m.gravity)}"/>'
            f'<worldbody>{sites_world}<body name="b" pos="{_nums(x_g)}" quat="{_nums(q)}">'
            f'<freejoint/><inertial pos="0 0 0" mass="{_nums(m.mass)}" '
            f'fullinertia="{inertia}"/>{sites_body}</body></worldbody><tendon>'
            f'{"".join(tendons)}</tendon><equality>{eq}</equality></mujoco>')


# MuJoCo's rigid links are tendon equalities, soft (its constraint time constant 0.2 ms
# here): they agree to the compliance they leave, 3e-8 m; the hexapod has none and agrees
# to what two RK4 integrations of 1 ms and 0.2 ms leave, 2e-11 m (measured)
@pytest.mark.parametrize('name, pos_tol, vel_tol', [('spatial_hexapod', 1e-9, 1e-8),
                                                    ('spatial_car_body_8', 1e-9, 1e-8),
                                                    ('spatial_elemental_planar', 1e-6, 1e-5)])
def test_mujoco_builds_the_same_body_and_moves_it_the_same(name, pos_tol, vel_tol):
    mujoco = pytest.importorskip('mujoco')
    from polode_ros.mechanics.spatial import attitude as att
    m = load_body3d(name)
    x0 = _moving(m, 4)
    # MuJoCo starts from its own geometry: the reference pose, moved and launched
    mj = mujoco.MjModel.from_xml_string(_mjcf(m, dyn.initial_state(m)))
    data = mujoco.MjData(mj)
    data.qpos[:] = np.concatenate([x0[0:3], x0[3:7]])
    data.qvel[:] = x0[7:13]            # free joint: linear in world axes, angular in body
    t, xs, _ = dyn.simulate(m, x0, 2.0, 1e-3)
    assert np.ptp(xs[:, 0:3], axis=0).max() > 1e-3        # it moves: free and damped
    for k in range(1, 11):
        while data.time < t[200 * k] - 1e-9:
            mujoco.mj_step(mj, data)
        x = xs[200 * k]
        turn = att.product(np.array([x[3], -x[4], -x[5], -x[6]]), data.qpos[3:])
        assert np.max(np.abs(data.qpos[:3] - x[0:3])) < pos_tol
        assert 2.0 * np.linalg.norm(turn[1:]) < pos_tol          # attitude, rad
        assert np.max(np.abs(data.qvel - x[7:13])) < vel_tol
