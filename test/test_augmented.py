# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The estimator's augmented model: the plant's steps, the Jacobians, Van Loan, the road."""

import math

import numpy as np
from polode_ros.estimation.augmented import AugmentedModel, road_model
from polode_ros.models import load_model
from polode_ros.simulation import sensors as S
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.road import CLASSES, N0
from polode_ros.simulation.simulate import Plant
import pytest
import scipy.integrate
import scipy.linalg


@pytest.fixture(scope='module')
def tires():
    mech = load_model('half_car_dass_tires')
    return mech, AugmentedModel(mech, S.load_sensors(mech, 'sensors_unsprung'), 0.001)


def test_the_road_model_has_iso_8608s_rate_psd_below_its_band():
    beta, q = road_model('C', 20.0)
    s = (2 * math.pi * N0) ** 2 * CLASSES['C'] * 20.0
    assert beta == pytest.approx(2 * math.pi * 2.83 * 20.0)
    # the OU's one-sided PSD 2 q / (beta^2 + omega^2) at omega = 0 is ISO's S
    assert 2 * q / beta ** 2 == pytest.approx(s)


def test_the_layout_names_every_state_and_the_prior_its_deviations(tires):
    mech, model = tires
    assert model.names[:mech.nx] == mech.state_names()
    assert model.names[mech.nx:mech.nx + 4] == ['road.left', 'road.right', 'road_rate.left',
                                                'road_rate.right']
    biased = [n for n in model.names if n.startswith('bias.')]
    assert biased == ['bias.imu.ax', 'bias.imu.ay', 'bias.imu.wz', 'bias.wheel_L.ax',
                      'bias.wheel_L.ay', 'bias.wheel_R.ax', 'bias.wheel_R.ay']
    x0, p0 = model.prior(mech.dynamics().initial_state(), sigma_x=1e-3)
    assert x0.size == model.n == p0.shape[0]
    rate_var = model.q_c[mech.nx + 2, mech.nx + 2] / (2 * model.beta)   # stationary OU
    assert p0[mech.nx + 2, mech.nx + 2] == pytest.approx(rate_var)
    assert p0[-1, -1] == pytest.approx(0.49 ** 2)


def test_the_mean_takes_the_plants_own_steps():
    mech = load_model('half_car_dass')
    model = AugmentedModel(mech, S.load_sensors(mech), 0.001)
    plant = Plant(mech, 0.05, 0.001, SineForce(1, 0, 2000.0, 0.7), 0.005)
    xa, qd = model.prior(plant.x)[0], plant.qds[0]
    u = mech.u_nominal * 1.3
    while not plant.done:
        k0 = plant.k
        plant.advance(u)
        xa, qd, ok = model.propagate(xa, u, plant.forces[k0:plant.k + 1],
                                     plant.rates[k0:plant.k], qd)
        assert ok
        np.testing.assert_array_equal(xa[:mech.nx], plant.x)


def test_the_road_block_of_the_jacobian_against_central_differences(tires):
    mech, model = tires
    x = mech.dynamics().initial_state() + np.concatenate(
        [np.full(mech.ni, 0.002), np.full(mech.ni, 0.05)])
    xa = np.concatenate([x, [0.01, -0.004, 0.2, -0.1], np.zeros(model.nb)])
    qd = mech.q0[mech.dep]
    a = model.jacobian(xa, mech.u_nominal, np.zeros(2), qd)
    dyn = model.measure_model.dyn

    def f(xe):
        return dyn.f(xe[:mech.nx], mech.u_nominal, model.inputs(xe, np.zeros(2)))
    for j in range(mech.nx, mech.nx + 4):
        eps = 1e-6
        up, down = xa.copy(), xa.copy()
        up[j] += eps
        down[j] -= eps
        # central differences: truncation eps^2 |f'''| and rounding 1e-16 |f| / eps
        np.testing.assert_allclose(a[:mech.nx, j], (f(up) - f(down)) / (2 * eps),
                                   rtol=1e-6, atol=1e-5)
    assert a[mech.nx, mech.nx + 2] == 1.0 and a[mech.nx + 2, mech.nx + 2] == -model.beta


def test_van_loan_is_the_integral_of_the_propagated_noise(tires):
    mech, model = tires
    xa = model.prior(mech.dynamics().initial_state())[0]
    dt = 0.002
    phi, q_d = model.transition(xa, mech.u_nominal, np.zeros(2), mech.q0[mech.dep], dt)
    a = model.jacobian(xa, mech.u_nominal, np.zeros(2), mech.q0[mech.dep])
    np.testing.assert_allclose(phi, scipy.linalg.expm(a * dt), rtol=1e-12, atol=1e-14)

    def integrand(s):
        e = scipy.linalg.expm(a * s)
        return (e @ model.q_c @ e.T).ravel()
    want = scipy.integrate.quad_vec(integrand, 0.0, dt, epsabs=1e-16, epsrel=1e-10)[0]
    np.testing.assert_allclose(q_d, want.reshape(q_d.shape), rtol=1e-8, atol=1e-16)
    # the road rate's own entry: the OU's q (1 - exp(-2 beta dt)) / (2 beta)
    k = mech.nx + 2
    ou = model.q_c[k, k] * (1 - math.exp(-2 * model.beta * dt)) / (2 * model.beta)
    assert q_d[k, k] == pytest.approx(ou, rel=1e-10)


def test_the_measurement_jacobian_and_the_biases(tires):
    mech, model = tires
    xa = model.prior(mech.dynamics().initial_state())[0]
    xa[model.bias_index['imu.ax']] = 0.3
    z = model.measure(xa, mech.u_nominal, np.zeros(2), 'imu', mech.q0[mech.dep])
    exact = model.measure_model.exact(xa[:mech.nx], mech.u_nominal, model.inputs(xa, [0, 0]))
    assert z == pytest.approx(exact['imu'] + [0.3, 0.0, 0.0], abs=1e-12)
    h = model.measurement_jacobian(xa, mech.u_nominal, np.zeros(2), 'imu', mech.q0[mech.dep])
    assert h[0, model.bias_index['imu.ax']] == 1.0 and h[1, model.bias_index['imu.ax']] == 0.0
    # the gyroscope reads phi_dot: d wz / d phi_dot = 1
    assert h[2, mech.ni + mech.independent.index('phi')] == pytest.approx(1.0, abs=1e-8)


def test_the_noise_is_each_channels_variance(tires):
    mech, model = tires
    r = model.noise('strut_travel')
    assert r[0, 0] == pytest.approx(1e-5 ** 2 * 200.0 + 6.1e-5 ** 2 / 12)


def test_an_accelerometers_chain_rule_h_is_the_differenced_h(tires):
    # H = H_x + G A_i with A the dynamics Jacobian at the same point: the same matrix as
    # the whole law's central differences, to their error (eps^2 truncation, 1e-16/eps
    # rounding of channels of order 1e3: below 1e-6 of the largest entry)
    mech, model = tires
    rng = np.random.default_rng(3)
    xa = model.prior(mech.dynamics().initial_state())[0]
    xa[:mech.ni] += 0.02 * rng.standard_normal(mech.ni)
    xa[mech.ni:2 * mech.ni] += 0.3 * rng.standard_normal(mech.ni)
    u, force = 1.3 * mech.u_nominal, np.full(len(mech.forces), 500.0)
    dyn = model.measure_model.dyn
    dyn.evaluate(xa[:model.nx], model.inputs(xa, force))
    qd = dyn.qd_last.copy()
    a = model.jacobian(xa, u, force, qd)
    for name in model.sensors:
        whole = model.measurement_jacobian(xa, u, force, name, qd)
        chain = model.measurement_jacobian(xa, u, force, name, qd, a=a)
        assert np.abs(chain - whole).max() <= 1e-6 * np.abs(whole).max(), name
