# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The §3 reference pendulum: its equation of motion, its energy, its instant centre P."""

import os

import numpy as np
from polode_ros.mechanics import diagnostics as diag
from polode_ros.mechanics.mechanism import load_mechanism
from polode_ros.models.pendulum import PendulumParams, PendulumReference
from polode_ros.simulation.excitation import ConstantForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest

PARAMS = PendulumParams(mass=1.0, inertia=(0.75 ** 2 + 0.5 ** 2) / 12, length=0.5,
                        pivot=(0.0, 1.5), force=4.0, theta0=0.0, omega0=1.5)


@pytest.fixture(scope='module')
def ref():
    return PendulumReference(PARAMS, 5.0)


def test_motion_satisfies_its_equation_of_motion(ref):
    """Newton about P from the body state: J_P phi_ddot = (x_G - P) x F, F towards O."""
    t = np.linspace(1e-3, 5.0, 2001)      # the solution starts at 0: keep t - h inside
    h = 1e-4
    x_r, xdot_r = ref.states(t)
    xp, _ = ref.states(t + h)
    xm, _ = ref.states(t - h)
    accel = (xp[:, 5] - xm[:, 5]) / (2 * h)              # independent: difference of the rate
    g = x_r[:, :2]
    f = -PARAMS.force * g / np.linalg.norm(g, axis=1)[:, None]
    arm = g - PARAMS.pivot
    torque = arm[:, 0] * f[:, 1] - arm[:, 1] * f[:, 0]
    j_p = PARAMS.inertia + PARAMS.mass * PARAMS.length ** 2
    assert np.max(np.abs(j_p * accel - torque)) < 1e-6
    assert np.allclose(xdot_r[:, 5], accel, atol=1e-6)
    # G on the circle of radius l about P, and the rates are the derivative of the positions
    assert np.allclose(np.linalg.norm(arm, axis=1), PARAMS.length, atol=1e-12)
    assert np.allclose((xp[:, :3] - xm[:, :3]) / (2 * h), x_r[:, 3:], atol=1e-6)
    # the swing reaches about 0.5 rad and comes back: a real oscillation
    assert 0.4 < np.max(np.abs(x_r[:, 2])) < 0.7
    assert np.sum(np.diff(np.sign(x_r[:, 5])) != 0) >= 4


def test_energy_is_conserved(ref):
    e = ref.energy(np.linspace(0.0, 5.0, 501))
    assert np.ptp(e) < 1e-8 * abs(e[0])


def test_instant_centre_is_the_pivot(ref):
    x_r, _ = ref.states(np.linspace(0.05, 4.95, 400))
    omega = x_r[:, 5]
    moving = np.abs(omega) > 1e-3
    ic, valid = diag.dynamic_instant_centre(x_r[:, :2], x_r[:, 3:5], omega)
    assert valid[moving].all()
    assert np.allclose(ic[moving], PARAMS.pivot, atol=1e-9)


def test_the_engine_built_as_a_hinged_body_moves_the_same(ref, tmp_path):
    """Independent construction: the engine, the body held by two bars from P, the pull spring."""
    path = os.path.join(tmp_path, 'pendulum.yaml')
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(f"""name: pendulum
gravity: [0.0, 0.0]
diagnostics_body: body
bodies:
  body: {{joint: free, coordinates: [x_G, y_G, phi], mass: 1.0,
          inertia: {PARAMS.inertia!r}, centre_of_mass: [0.0, 1.0]}}
points:
  G: {{body: body, at: [0.0, 1.0]}}
  C: {{body: body, at: [0.375, 1.25]}}
  P: {{body: ground, at: [0.0, 1.5]}}
  O: {{body: ground, at: [0.0, 0.0]}}
links:                       # two bars from P: the body turns about P, rigidly
  - {{name: rod, between: [P, G]}}
  - {{name: brace, between: [P, C]}}
springs:
  - {{name: pull, between: [G, O], stiffness: 0.0, preload: -4.0}}
independent: [phi]
""")
    mech = load_mechanism(path)
    traj = simulate(mech, 5.0, 1e-3, ConstantForce(np.zeros(0)), ConstantDamping([]),
                    x0=np.array([0.0, 1.5]))
    theta, rate, _ = ref.angle(traj.t)
    assert np.max(np.abs(traj.x[:, 0] - theta)) < 1e-4
    assert np.max(np.abs(traj.x[:, 1] - rate)) < 1e-3
