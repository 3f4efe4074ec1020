# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Baselines: passive, skyhook and clipped-optimal behave as their definitions say."""

import numpy as np
from polode_ros.control.baselines import ClippedLQR, Passive, Skyhook
from polode_ros.mechanics.dynamics import damper_powers, Dynamics


def test_passive_is_constant_and_clipped(dass):
    ctl = Passive(dass, [1e9, 10.0])
    cmd = ctl.step(0.0, np.array([0.01, 0.2]), np.zeros(1))
    assert np.all(cmd.u == [dass.u_max[0], dass.u_min[1]]) and cmd.saturated.all()


def test_skyhook_on_off_switches_on_the_dissipative_condition(mdss):
    ctl = Skyhook(mdss, mode='on_off', u_min=[1e8, 1e8, 1e3, 1e3], u_max=[1e8, 1e8, 5e4, 5e4])
    dyn = Dynamics(mdss)
    x = np.concatenate([mdss.q0[mdss.ind], [0.05, -0.02, 0.3]])
    cmd = ctl.step(0.0, x, np.zeros(1))
    ev = dyn.evaluate(x, np.zeros(1))
    helps = ev.ldot[0] * x[5] * ev.damper_grad_r[0][:, 2] > 0
    expect = np.where(helps, [1e8, 1e8, 5e4, 5e4], [1e8, 1e8, 1e3, 1e3])
    assert np.all(cmd.u == expect)


def test_clipped_lqr_only_dissipates(mdss):
    ctl = ClippedLQR(mdss, {'phi': 1e4, 'phi_dot': 400.0, 'x_G_dot': 400.0, 'y_G_dot': 400.0},
                     u_min=[1e3] * 4, u_max=[5e4] * 4)
    dyn = Dynamics(mdss)
    g = np.random.default_rng(3)
    for _ in range(20):
        x = np.concatenate([mdss.q0[mdss.ind] + g.uniform(-0.01, 0.01, 3),
                            g.uniform(-0.3, 0.3, 3)])
        cmd = ctl.step(0.0, x, np.zeros(1))
        power = damper_powers(mdss, x, cmd.u, np.zeros(1), dyn.qd_last)[0]
        assert np.all(power <= 1e-12)
        assert np.all((cmd.u >= 1e3) & (cmd.u <= 5e4))


def _tires():
    from polode_ros.models import load_model
    return load_model('half_car_dass_tires')


def test_mount_motion_is_the_models():
    # the strut's stroke velocity from the mounts' velocities equals the kernel's l_dot
    from polode_ros.control.baselines import Groundhook
    mech = _tires()
    ctl = Groundhook(mech)
    rng = np.random.default_rng(2)
    x = mech.state_at(mech.q0[mech.ind] + rng.uniform(-0.01, 0.01, mech.ni),
                      rng.uniform(-0.3, 0.3, mech.ni))
    ldot, e, v_s, v_u, a_s = ctl.mounts(0.0, x, np.zeros(len(mech.forces)))
    ev = Dynamics(mech).evaluate(x, np.zeros(len(mech.forces)))
    assert np.allclose(ldot, ev.ldot[0], rtol=1e-10, atol=1e-12)
    assert np.allclose(np.linalg.norm(e, axis=1), 1.0) and np.all(a_s == 0.0)
    # the second call differences the velocities: a constant-velocity state gives zero
    _, _, _, _, a2 = ctl.mounts(0.01, x, np.zeros(len(mech.forces)))
    assert np.allclose(a2, 0.0)


def _switched(ctl, ldot, e, v_s, v_u, a_s):
    ctl.mounts = lambda t, x, f: (np.array(ldot, float), np.array(e, float),
                                  np.array(v_s, float), np.array(v_u, float),
                                  np.array(a_s, float))
    u, _ = ctl.decide(0.0, None, None)
    return u == ctl.u_max


def test_two_state_laws_switch_as_their_papers_say():
    from polode_ros.control.baselines import ADD, Groundhook, SkyhookADD
    mech = _tires()
    up = [[0.0, 1.0], [0.0, 1.0]]
    # groundhook: the wheel rises while the strut shortens -> the damper pushes it down
    gh = Groundhook(mech)
    on = _switched(gh, [-0.1, 0.1], up, [[0, 0]] * 2, [[0, 0.2], [0, 0.2]], [[0, 0]] * 2)
    assert list(on) == [True, False]
    # ADD: body acceleration along the strut and the stroke velocity of one sign
    add = ADD(mech)
    on = _switched(add, [0.1, 0.1], up, [[0, 0]] * 2, [[0, 0]] * 2, [[0, 2.0], [0, -2.0]])
    assert list(on) == [True, False]
    # SH-ADD: slow motion (|a| < alpha |v|) follows skyhook, fast follows ADD
    mix = SkyhookADD(mech, alpha=10.0)
    on = _switched(mix, [0.1, 0.1], up, [[0, 0.5], [0, 0.01]], [[0, 0]] * 2,
                   [[0, -1.0], [0, -1.0]])
    assert list(on) == [True, False]      # damper 0 by skyhook (v_s l_dot > 0), 1 by ADD
