# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The compiled sensor laws: accelerations and the Jacobian against independent constructions."""

import math

import numpy as np
from polode_ros.models import load_model
from polode_ros.simulation import sensors as S
import pytest


@pytest.fixture(scope='module')
def tires():
    return load_model('half_car_dass_tires')


def _point_velocity(mech, q, qdot, point):
    """v_P = v_body + omega J R r from full coordinates and rates."""
    k = mech.point_index[point]
    qe, qde = np.concatenate([q, [0.0]]), np.concatenate([qdot, [0.0]])
    th, w = qe[mech.p_th[k]], qde[mech.p_th[k]]
    rx, ry = mech.p_r[k]
    rot = np.array([math.cos(th) * rx - math.sin(th) * ry, math.sin(th) * rx + math.cos(th) * ry])
    return np.array([qde[mech.p_tx[k]] - w * rot[1], qde[mech.p_ty[k]] + w * rot[0]])


def _specific_force_by_differences(model, x, u, force, point, eps=1e-5):
    """f_P from central differences of v_P (real Newton) along x_dot, rotated into the body."""
    mech = model.mech
    q, _, xdot = model.kinematics(x, u, force)

    def velocity(xe):
        qe, qdot, _ = model.kinematics(xe, u, force)
        return _point_velocity(mech, qe, qdot, point)
    a = (velocity(x + eps * xdot) - velocity(x - eps * xdot)) / (2 * eps)
    frame = model.frame_dirs.T @ np.asarray(force, float)[model.frame_index]
    f = a + frame - np.asarray(mech.spec.gravity)
    th = np.concatenate([q, [0.0]])[mech.p_th[mech.point_index[point]]]
    return np.array([math.cos(th) * f[0] + math.sin(th) * f[1],
                     -math.sin(th) * f[0] + math.cos(th) * f[1]])


def test_a_point_of_a_dependent_body_against_real_central_differences():
    """The links' accelerations against central differences of the point velocity."""
    mech = load_model('half_car_dass')          # phi alone independent: x_G, y_G dependent
    sensors = S.parse_sensors(mech, {'sensors': {'imu': {'point': 'B_L'}}})
    model = S.MeasurementModel(mech, sensors)
    x = mech.state_at(mech.q0[mech.ind] + 0.02, [0.4])
    force = np.array([1500.0])
    got = model.exact(x, mech.u_nominal, force)['imu'][:2]
    # central differences: truncation eps^2 |v'''| and rounding 1e-16 |v| / eps, both
    # about 1e-9 of |a| here
    want = _specific_force_by_differences(model, x, mech.u_nominal, force, 'B_L')
    assert got == pytest.approx(want, rel=1e-6, abs=1e-7)


def test_a_frame_acceleration_is_felt_and_gravity_is_not_an_acceleration(tires):
    model = S.MeasurementModel(tires, S.load_sensors(tires))
    x = tires.dynamics().initial_state()
    force = np.zeros(tires.n_inputs)
    force[tires.forces.index('a_y')] = 3.0
    f = model.exact(x, tires.u_nominal, force)['imu']
    want = _specific_force_by_differences(model, x, tires.u_nominal, force, 'G')
    assert f[:2] == pytest.approx(want, rel=1e-6, abs=1e-7)
    # at rest, at the instant the frame starts to accelerate, no spring has deflected: the
    # body keeps its inertial motion (a_rel = -a_frame) and an accelerometer, which feels
    # forces only, reads 0 across and g up
    assert f[:2] == pytest.approx([0.0, 9.81], abs=1e-9)


def test_the_measurement_jacobian_against_central_differences(tires):
    sensors = S.load_sensors(tires, 'sensors_unsprung')
    model = S.MeasurementModel(tires, sensors)
    rng = np.random.default_rng(11)
    x = tires.dynamics().initial_state() + np.concatenate(
        [rng.normal(0, 0.004, tires.ni), rng.normal(0, 0.1, tires.ni), np.zeros(tires.nz)])
    force = np.zeros(tires.n_inputs)
    nf = len(tires.forces)
    force[nf:] = [0.01, -0.005, 0.2, -0.1]          # the road's heights and rates
    roads = np.arange(nf, tires.n_inputs)
    u = tires.u_nominal * 1.2
    eps = 1e-5          # not the kernel's own step (1e-6)
    for sensor in sensors:
        model.read(sensor, x, u, force)
        h = model.jacobian(sensor, x, u, force, roads)
        for j in range(tires.nx + roads.size):
            xu, xd, fu, fd = x.copy(), x.copy(), force.copy(), force.copy()
            if j < tires.nx:
                xu[j] += eps
                xd[j] -= eps
            else:
                fu[roads[j - tires.nx]] += eps
                fd[roads[j - tires.nx]] -= eps
            diff = (model.read(sensor, xu, u, fu) - model.read(sensor, xd, u, fd)) / (2 * eps)
            # central differences, both: truncation eps^2 |h'''| (1e-10 here) and rounding
            # 1e-16 |h| / eps (|h| about 10 m/s^2: 1e-10), the links closed to 1e-14 m
            # over the step: 1e-8
            np.testing.assert_allclose(h[:, j], diff, rtol=1e-6, atol=1e-6,
                                       err_msg=f'{sensor.name} column {j}')
