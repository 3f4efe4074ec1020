# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The two nodes as separate processes from the colcon install: contract, lockstep, bag."""

import os
import subprocess

from conftest import ros_domain
import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.models import load_model, resolve_config
from polode_ros.nodes import contract
from polode_ros.params.settings import controller_spec, plant_settings, read_params_file
from polode_ros.ros_tools.closed_loop import run_closed_loop
from polode_ros.ros_tools.report import read_bag, trajectory_from_bag
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import simulate
import pytest


def offline_reference(scenario, plant=None, controller=None):
    """Run a ROS scenario file in the library: same plant, same controller, no ROS."""
    path = resolve_config(f'ros_{scenario}.yaml')
    pv = dict(read_params_file(path, 'plant_sim'), **(plant or {}))
    cv = dict(read_params_file(path, 'controller'), **(controller or {}))
    mech = load_model(pv['model'])
    cfg = plant_settings(mech, pv)
    force = SineForce(1, 0, pv['excitation_amplitude'], pv['excitation_frequency'])
    ctl = build_controller(load_model(cv['model']), controller_spec(mech, cv))
    log = []

    def policy(t, x, F):
        cmd = ctl.step(t, x, F)
        log.append((t, cmd.u.copy()))
        u = np.clip(cmd.u, cfg['u_min'], cfg['u_max'])
        if t < cfg['hold_until']:
            u[cfg['hold'] > 0] = cfg['hold'][cfg['hold'] > 0]
        return u
    policy.wants_force = True
    traj = simulate(mech, pv['duration'], pv['step'], force, policy,
                    control_period=pv['control_period'], stop_on_failure=True)
    return traj, log, pv


HOG_S = 120.0           # s: a CPU hog's most (it is stopped with the run)
STALL_S = 1.5           # s: the controller stopped mid-run, past every default timeout


@pytest.fixture(scope='module')
def ros_run(install_prefix, tmp_path_factory):
    """
    Run the lockstep DASS loop on a loaded machine: it must still equal the offline run.

    Two CPU hogs keep both cores busy for the whole run, and the controller is stopped
    (SIGSTOP) for ``STALL_S`` 8 s after the plant starts: past the plant's command_timeout
    and the controller's state_timeout (0.5 s each), which a wall-clock wait in lockstep
    would have turned into passive damping or a fallback.
    """
    import signal
    import subprocess
    import sys
    import threading
    import time
    out = tmp_path_factory.mktemp('closed_loop')
    hogs = [subprocess.Popen([sys.executable, '-c', 'import time\nend = time.monotonic() + '
                              f'{HOG_S}\nwhile time.monotonic() < end: pass'])
            for _ in range(2)]
    stalled = []

    def stall(procs):
        def later():
            time.sleep(8.0)
            ctl = procs['controller']
            if ctl.poll() is None:
                ctl.send_signal(signal.SIGSTOP)
                time.sleep(STALL_S)
                ctl.send_signal(signal.SIGCONT)
                stalled.append(STALL_S)
        threading.Thread(target=later, daemon=True).start()
    try:
        run = run_closed_loop('dass', str(out), prefix=str(install_prefix),
                              domain=ros_domain(1), timeout=900, on_start=stall)
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
    return dict(run, stalled=stalled)


def test_every_contract_topic_with_its_type_and_layout(ros_run):
    with open(os.path.join(ros_run['bag'], 'metadata.yaml'), encoding='utf-8') as stream:
        assert 'storage_identifier: mcap' in stream.read()      # Jazzy's default storage
    msgs = read_bag(ros_run['bag'])
    for key in ('state', 'external_force', 'applied_damping', 'damping_command',
                'roll_centre', 'diagnostics', 'clock'):
        assert msgs[key], key
    mech = load_model('half_car_dass')
    state = msgs['state'][0][1]
    assert list(state.name) == mech.coordinates
    assert len(state.position) == len(state.velocity) == mech.n
    assert state.header.frame_id == contract.load_contract()['frame_id']
    cmd = msgs['damping_command'][5][1]
    assert len(cmd.data) == len(mech.dampers)
    assert cmd.layout.dim[0].size == len(mech.dampers)
    assert contract.parse_command_label(cmd.layout.dim[0].label) is not None
    names = {st.name for _, arr in msgs['diagnostics'] for st in arr.status}
    assert {'polode controller: loop', 'polode plant_sim: loop'} <= names


def test_lockstep_ros_run_equals_the_offline_library_run(ros_run):
    traj_ref, log_ref, pv = offline_reference('dass')
    msgs = read_bag(ros_run['bag'])
    traj, cmds, plant_diag, _ = trajectory_from_bag(msgs)
    sub = int(round(pv['control_period'] / pv['step']))
    ref_x = traj_ref.x[::sub]
    assert traj.t.size == ref_x.shape[0] == 3001
    assert np.allclose(traj.t, traj_ref.t[::sub], rtol=0, atol=1e-12)
    assert np.max(np.abs(traj.x - ref_x)) < 1e-9
    ros_u = np.array([u for _, u in cmds[:len(log_ref)]])
    ref_u = np.array([u for _, u in log_ref[:len(ros_u)]])
    assert ros_u.shape[0] >= 3000
    assert np.max(np.abs(ros_u - ref_u) / np.maximum(ref_u, 1.0)) < 1e-9


def test_bag_holds_every_published_message(ros_run):
    summary = ros_run['summary']
    counts = summary['messages_in_bag']
    plant, ctl = summary['plant_reported'], summary['controller_reported']
    assert counts['/polode/state'] == int(plant['states_published'])
    assert counts['/polode/damping_command'] == int(ctl['commands_sent'])
    assert counts['/polode/roll_centre'] == int(ctl['roll_centres_sent'])
    assert int(plant['timeouts']) == 0 and int(plant['commands_rejected']) == 0
    # the stall (and the hogs) changed nothing: lockstep waits on simulated time, which
    # stood still; no stale state, no fallback, no reset (at the run's end neither)
    assert ros_run['stalled'] == [STALL_S]
    assert int(ctl.get('stale_timeouts', 0)) == 0 and int(ctl.get('source_restarts', 0)) == 0
    # and the report says so: clean; the law's one "no authority" period (at 11.985 s, as
    # offline) is a decision, counted apart
    assert summary['verdict'] == {'verdict': 'clean', 'events': [], 'text': 'clean'}
    assert int(ctl['no_authority']) == 1 and int(ctl['fallbacks']) == 0


def test_report_from_the_bag_matches_the_offline_figures(ros_run):
    from polode_ros.simulation.analysis import series
    from polode_ros.simulation.metrics import window_metrics
    traj_ref, _, pv = offline_reference('dass')
    sub = int(round(pv['control_period'] / pv['step']))
    from polode_ros.simulation.simulate import Trajectory
    coarse = Trajectory(traj_ref.mech, traj_ref.t[::sub], traj_ref.x[::sub],
                        traj_ref.u[::sub], traj_ref.force[::sub], traj_ref.qd_guess[::sub])
    m_ref = window_metrics(coarse, series(coarse), [], (5.0, 15.0),
                           {'phi': 1e4, 'phi_dot': 400.0}, 1.0,
                           np.array([True, True]), (traj_ref.mech.u_min, traj_ref.mech.u_max))
    m = ros_run['summary']['metrics']
    for key in ('roll_rms_rad', 'roll_peak_rad', 'dissipated_J', 'lqr_cost', 'J33_eq_mean'):
        assert m[key] == pytest.approx(m_ref[key], rel=1e-6), key
    assert os.path.getsize(os.path.join(ros_run['out'], 'table.md')) > 0


def test_the_mpc_in_ros_gives_the_offline_mpcs_commands(install_prefix, tmp_path):
    """The controller node with controller_type mpc, in lockstep: the offline run's commands."""
    run = run_closed_loop('dass', str(tmp_path), prefix=str(install_prefix),
                          domain=ros_domain(33), timeout=600,
                          extra_plant=['-p', 'duration:=3.0'],
                          extra_controller=['-p', 'controller_type:=mpc', '-p',
                                            'mpc_horizon_steps:=5'])
    traj_ref, log_ref, pv = offline_reference(
        'dass', plant={'duration': 3.0},
        controller={'controller_type': 'mpc', 'mpc_horizon_steps': 5})
    msgs = read_bag(run['bag'])
    traj, cmds, _, _ = trajectory_from_bag(msgs)
    sub = int(round(pv['control_period'] / pv['step']))
    assert traj.t.size == traj_ref.x[::sub].shape[0] == 601
    # the same arithmetic in both (OSQP is deterministic: the same QP, the same iterates)
    assert np.max(np.abs(traj.x - traj_ref.x[::sub])) < 1e-9
    ros_u = np.array([u for _, u in cmds[:len(log_ref)]])
    ref_u = np.array([u for _, u in log_ref[:len(ros_u)]])
    assert ros_u.shape[0] >= 600
    assert np.max(np.abs(ros_u - ref_u) / np.maximum(ref_u, 1.0)) < 1e-9
    ctl = run['summary']['controller_reported']
    assert int(ctl['fallbacks']) == 0


@pytest.mark.parametrize('override, reason', [
    ('u_min:=[-5.0, 1000.0]', 'must not be negative'),
    ('u_min:=[60000.0, 60000.0]', 'exceeds u_max'),
    ("damper_names:=['u_X', 'u_R']", 'unknown damper'),
    ('r_weight:=-1.0', 'r_weight'),
])
def test_bad_start_up_values_stop_with_one_line(install_prefix, override, reason):
    exe = os.path.join(install_prefix, 'lib', 'polode_ros', 'controller')
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain(2)),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    res = subprocess.run([exe, '--ros-args', '--params-file',
                          resolve_config('ros_dass.yaml'), '-p', override], env=env,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    err = res.stderr.strip()
    assert 'Traceback' not in err and len(err.splitlines()) == 1, err
    assert err.startswith('controller: error:') and reason in err, err


@pytest.mark.parametrize('overrides, reason', [
    (['scenario:=bumpy'], "no scenario 'bumpy'"),
    (['model:=half_car_dass', 'scenario:=bump'], 'has no road tracks'),
    (['model:=half_car_dass', 'scenario:=step steer gentle'], 'no frame_acceleration'),
])
def test_a_scenario_the_model_cannot_run_stops_with_one_line(install_prefix, overrides,
                                                             reason):
    exe = os.path.join(install_prefix, 'lib', 'polode_ros', 'plant_sim')
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain(2)),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    args = [a for o in overrides for a in ('-p', o)]
    res = subprocess.run([exe, '--ros-args', '--params-file', resolve_config('ros_track.yaml'),
                          *args], env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    err = res.stderr.strip()
    assert 'Traceback' not in err and len(err.splitlines()) == 1, err
    assert err.startswith('plant_sim: error:') and reason in err, err


def test_malformed_params_file_stops_with_one_line(install_prefix, tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('controller:\n  ros__parameters:\n    model: [unclosed\n')
    exe = os.path.join(install_prefix, 'lib', 'polode_ros', 'plant_sim')
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain(3)),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    res = subprocess.run([exe, '--ros-args', '--params-file', str(bad)], env=env,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    err = res.stderr.strip()
    assert 'Traceback' not in err and len(err.splitlines()) == 1, err


@pytest.mark.parametrize('body, key, reason', [
    ('u_min: [60000.0, 60000.0]', 'u_min', 'exceeds u_max'),
    ('u_min: [1000.0, 1000.0, 1000.0, 1000.0]', 'u_min', 'expected 2 values'),
    ('q_state_names: [phi, theta_dot]\n    q_weights: [1.0, 2.0]', 'q_weights.theta_dot',
     'unknown state'),
    ('model: /nowhere/car.yaml', '<file>', 'no such file'),
])
def test_bad_value_in_a_params_file_names_file_key_and_reason(install_prefix, tmp_path, body,
                                                              key, reason):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('controller:\n  ros__parameters:\n    ' + body + '\n')
    exe = os.path.join(install_prefix, 'lib', 'polode_ros', 'controller')
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain(5)),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    res = subprocess.run([exe, '--ros-args', '--params-file', str(bad)], env=env,
                         capture_output=True, text=True, timeout=120)
    err = res.stderr.strip()
    assert res.returncode == 2 and len(err.splitlines()) == 1, err
    where = '/nowhere/car.yaml' if key == '<file>' else str(bad)
    assert f'{where}' in err and f': {key}: ' in err and reason in err, err


def test_bad_value_at_run_time_is_refused_and_the_old_one_kept():
    os.environ['ROS_DOMAIN_ID'] = str(ros_domain(4))
    import rclpy
    from rclpy.parameter import Parameter

    from polode_ros.nodes.controller import DampingController
    rclpy.init(args=['--ros-args', '--params-file', resolve_config('ros_dass.yaml')])
    try:
        node = DampingController()
        old = list(node.get_parameter('u_min').value)
        for bad, why in (([-5.0, 1000.0], 'negative'), ([60000.0, 60000.0], 'exceeds'),
                         ([1000.0], 'expected 2 values')):
            res = node.set_parameters([Parameter('u_min', value=bad)])[0]
            assert not res.successful and why in res.reason, res.reason
            assert list(node.get_parameter('u_min').value) == old
        res = node.set_parameters([Parameter('model', value='half_car_mdss')])[0]
        assert not res.successful and 'read-only' in res.reason
        good = node.set_parameters([Parameter('u_max', value=[40000.0, 40000.0])])[0]
        assert good.successful and np.all(node.ctl.u_max == 40000.0)
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


# ------------------------------------------------------------------ the test track in ROS
TRACK_RUNS = {'bump': [], 'step steer gentle': ['-p', 'scenario:=step steer gentle',
                                                '-p', 'duration:=4.0']}


def offline_track_reference(overrides):
    """Run the track case of ``config/ros_track.yaml`` in the library (no ROS)."""
    from polode_ros.simulation.track import build_inputs, scenario_entry
    path = resolve_config('ros_track.yaml')
    pv = read_params_file(path, 'plant_sim')
    pv.update({k: float(v) if k == 'duration' else v for k, v in
               (o.split(':=') for o in overrides[1::2])})
    cv = read_params_file(path, 'controller')
    mech = load_model(pv['model'])
    entry, track = scenario_entry(pv['scenario'], pv['scenario_file'])
    inputs, duration = build_inputs(mech, entry, track)
    ctl = build_controller(mech, controller_spec(mech, cv))
    cfg = plant_settings(mech, pv)
    nf = len(mech.forces)

    def policy(t, x, y):
        return np.clip(ctl.step(t, x, y[:nf]).u, cfg['u_min'], cfg['u_max'])
    policy.wants_force = True
    return simulate(mech, min(duration, pv['duration']), pv['step'], inputs, policy,
                    control_period=pv['control_period'], stop_on_failure=True), pv


@pytest.fixture(scope='module', params=list(TRACK_RUNS))
def track_run(request, install_prefix, tmp_path_factory):
    """One test-track scenario through both nodes (lockstep), recorded, reported."""
    out = tmp_path_factory.mktemp('closed_loop_track')
    run = run_closed_loop('track', str(out), prefix=str(install_prefix),
                          domain=ros_domain(2 + list(TRACK_RUNS).index(request.param)),
                          timeout=900, extra_plant=TRACK_RUNS[request.param])
    return request.param, run


def test_a_track_scenario_in_ros_equals_the_offline_track_run(track_run):
    from polode_ros.mechanics.dynamics import report
    from polode_ros.simulation.analysis import series
    from polode_ros.simulation.metrics import track_metrics
    from polode_ros.simulation.simulate import Trajectory
    name, run = track_run
    ref, pv = offline_track_reference(TRACK_RUNS[name])
    msgs = read_bag(run['bag'])
    traj, _, plant_diag, _ = trajectory_from_bag(msgs)
    assert plant_diag['scenario'] == name
    sub = int(round(pv['control_period'] / pv['step']))
    coarse = Trajectory(ref.mech, ref.t[::sub], ref.x[::sub], ref.u[::sub], ref.force[::sub],
                        ref.qd_guess[::sub])
    assert traj.t.size == coarse.t.size and ref.failure is None
    assert np.max(np.abs(traj.x - coarse.x)) < 1e-9
    # the plant published the inputs it applied: force, a_y and the road under each tire
    assert np.max(np.abs(traj.force - coarse.force)) < 1e-12
    moving = np.ptp(coarse.force, axis=0) > 0
    k_ay = ref.mech.forces.index('a_y')
    assert moving[k_ay] == (name != 'bump') and moving[len(ref.mech.forces)] == (name == 'bump')
    # the track's figures from the bag are the offline run's, sample for sample
    s = series(coarse)
    rep = report(ref.mech, s['q'], s['qdot'], coarse.u, coarse.x, coarse.force)
    want = track_metrics(coarse, s, rep)
    got = run['summary']['track_metrics']
    assert set(got) == set(want)
    for key, value in want.items():
        assert got[key] == pytest.approx(value, rel=1e-6, abs=1e-12), key
    if name == 'bump':      # the 5 cm bump at 40 km/h throws the left wheel off the road
        assert got['tire_z_L.lift_offs'] >= 1 and got['tire_z_R.lift_offs'] == 0
