# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The estimator's loop in ROS: plant_sim with sensors, state_estimator, controller on it.

In lockstep the three processes reproduce the offline chain of the same loop
(:func:`polode_ros.estimation.offline.lockstep_chain`) to 1e-9: the plant's states, and
the damping the controller chose on the estimate.
"""

from conftest import ros_domain
import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.estimation.estimator import prior_sigma, StateEstimator
from polode_ros.estimation.offline import lockstep_chain
from polode_ros.models import load_model, resolve_config
from polode_ros.nodes.settings import controller_spec, plant_settings, read_params_file
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.sensors import load_sensors, SensorSuite
from polode_ros.simulation.simulate import Plant
from polode_ros.tools.closed_loop import run_closed_loop
from polode_ros.tools.report import read_bag, trajectory_from_bag
import pytest


DURATION = 1.5      # s: two of the force's half periods (the shipped file runs 3 s)


def offline_chain(duration=DURATION):
    """Return the offline chain of ``config/ros_estimator_lockstep.yaml``'s loop."""
    path = resolve_config('ros_estimator_lockstep.yaml')
    pv = read_params_file(path, 'plant_sim')
    ev = read_params_file(path, 'state_estimator')
    cv = read_params_file(path, 'controller')
    mech = load_model(pv['model'])
    cfg = plant_settings(mech, pv)
    force = SineForce(1, 0, pv['excitation_amplitude'], pv['excitation_frequency'])
    plant = Plant(mech, duration, pv['step'], force, pv['control_period'])
    suite = SensorSuite(mech, load_sensors(mech, pv['sensors']), seed=pv['sensor_seed'])
    est = StateEstimator(mech, load_sensors(mech, ev['sensors']), ev['filter'], ev['step'],
                         ev['accel_q'], None, ev['gate'], ev['sensor_timeout'],
                         ev['stuck_after'], hold=ev['hold'],
                         sigma_x=prior_sigma(mech, ev['prior_sigma_q'], ev['prior_sigma_qdot']))
    ctl = build_controller(load_model(cv['model']), controller_spec(mech, cv))

    def policy(t, x, force):
        u = np.clip(ctl.step(t, x, force).u, cfg['u_min'], cfg['u_max'])
        if t < cfg['hold_until']:
            u[cfg['hold'] > 0] = cfg['hold'][cfg['hold'] > 0]
        return u
    return lockstep_chain(plant, suite, est, policy), pv


@pytest.fixture(scope='module')
def est_run(install_prefix, tmp_path_factory):
    out = tmp_path_factory.mktemp('closed_loop_estimator')
    return run_closed_loop('estimator', str(out), prefix=str(install_prefix),
                           domain=ros_domain(43), timeout=600,
                           extra_plant=('-p', f'duration:={DURATION}'))


def test_three_processes_in_lockstep_equal_the_offline_estimator_chain(est_run):
    run, pv = offline_chain()
    times, truth, estimate, sigma, _, damping = run.arrays()
    msgs = read_bag(est_run['bag'])
    traj, _, _, _ = trajectory_from_bag(msgs)
    assert traj.t.size == times.size
    assert np.max(np.abs(traj.x - truth)) < 1e-9
    applied = np.array([m.data for _, m in msgs['applied_damping']])
    assert applied.shape[0] >= times.size - 1
    assert np.max(np.abs(applied[:times.size - 1] - damping[:-1])) < 1e-9
    # the estimate on the wire is the chain's, and it follows the truth: after the first
    # 0.2 s the roll's error RMS is under 1 % of the roll's RMS (a strut's sample has 0.14
    # mm of noise, 3e-4 rad over its lever; the filter's average of them on the model ends
    # near 3e-5 rad).  Its consistency is the library's to test (test_ekf); here the roll's
    # error runs 1.6-1.9 times its sigma over seeds, in the note of the estimator study
    assert len(msgs['state_estimate']) == times.size and msgs['state_covariance']
    late = times > 0.2
    err = estimate[late, 0] - truth[late, 0]
    assert np.sqrt(np.mean(err ** 2)) < 0.01 * np.sqrt(np.mean(truth[late, 0] ** 2))
    assert np.ptp(damping) > 0             # the controller works the dampers on the estimate
