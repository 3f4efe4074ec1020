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
