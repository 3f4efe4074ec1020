# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The MR loop in ROS: plant_sim, controller and mr_damper_driver as three processes.

In lockstep they reproduce the offline run of the same loop (controller, driver, MR plant:
:class:`polode_ros.control.actuated.DrivenPolicy`) to 1e-9; the driver and the controller
go through their lifecycle with the real ``ros2 lifecycle`` command; bad commands get
currents inside [0, i_max] and are counted.
"""

import os
import signal
import subprocess
import sys
import time

from conftest import ros_domain
import numpy as np
from polode_ros.control.actuated import DrivenPolicy
from polode_ros.control.factory import build_controller
from polode_ros.control.mr_driver import MRDriver
from polode_ros.models import load_model, resolve_config
from polode_ros.params.settings import controller_spec, read_params_file
from polode_ros.ros_tools.closed_loop import run_closed_loop
from polode_ros.ros_tools.report import read_bag, trajectory_from_bag
from polode_ros.simulation.simulate import simulate
from polode_ros.simulation.track import build_inputs, scenario_entry
import pytest

ROS2 = os.path.join(os.path.dirname(sys.executable), 'ros2')
DURATION = 3.0            # s of the bump run (the left wheel meets the bump at 2.25 s)


def offline_mr_reference(duration):
    """Return the offline run of ``config/ros_mr.yaml``'s loop: controller, driver, plant."""
    path = resolve_config('ros_mr.yaml')
    pv = read_params_file(path, 'plant_sim')
    cv = read_params_file(path, 'controller')
    dv = read_params_file(path, 'mr_damper_driver')
    plant, ideal = load_model(pv['model']), load_model(cv['model'])
    entry, track = scenario_entry(pv['scenario'], pv['scenario_file'])
    inputs, length = build_inputs(plant, entry, track)
    ctl = build_controller(ideal, controller_spec(ideal, cv))
    driver = MRDriver(plant, dv['fail_safe'], dv['fail_safe_current'], dv['compensate_lag'])
    policy = DrivenPolicy(ctl, plant, driver, dv['control_period'])
    traj = simulate(plant, min(length, duration), pv['step'], inputs, policy,
                    control_period=pv['control_period'], stop_on_failure=True)
    return traj, pv, policy


@pytest.fixture(scope='module')
def mr_run(install_prefix, tmp_path_factory):
    """Run the three nodes in lockstep over the first 3 s of the bump, recorded, reported."""
    out = tmp_path_factory.mktemp('closed_loop_mr')
    return run_closed_loop('mr', str(out), prefix=str(install_prefix), domain=ros_domain(40),
                           timeout=600, extra_plant=['-p', f'duration:={DURATION}'])


def test_three_processes_in_lockstep_equal_the_offline_mr_run(mr_run):
    ref, pv, policy = offline_mr_reference(DURATION)
    msgs = read_bag(mr_run['bag'])
    traj, _, _, _ = trajectory_from_bag(msgs)
    sub = int(round(pv['control_period'] / pv['step']))
    coarse = ref.x[::sub]
    assert ref.failure is None and traj.t.size == coarse.shape[0]
    # every state, the MR dampers' internal states (z, e, applied current) among them
    assert np.max(np.abs(traj.x - coarse)) < 1e-9
    # the currents on the wire are the offline driver's, and inside [0, i_max]
    currents = np.array([m.data for _, m in msgs['coil_current']
                         if not m.layout.dim[0].label.endswith('fallback')])
    want = np.array([out.current for _, _, out in policy.log])
    # one answer per state; the last state's comes after the run's end and is not applied
    assert currents.shape == (want.shape[0] + 1, want.shape[1])
    assert np.max(np.abs(currents[:-1] - want)) < 1e-9
    assert np.all((currents >= 0.0) & (currents <= 2.0))
    assert np.ptp(currents) > 0.5            # the controller works the dampers
    counts = mr_run['summary']['plant_reported']
    assert int(counts['commands_applied']) == traj.t.size - 1
    assert int(counts['timeouts']) == 0 and int(counts['commands_stale']) == 0


def test_the_plant_reports_force_and_equivalent_damping_of_each_mr_damper(mr_run):
    msgs = read_bag(mr_run['bag'])
    force = np.array([m.data for _, m in msgs['damper_force']])
    applied = np.array([m.data for _, m in msgs['applied_damping']])
    expected = np.array([m.data for _, m in msgs['expected_damping']])
    assert force.shape == applied.shape and np.all(np.isfinite(applied))
    assert np.max(np.abs(force)) > 100.0          # N: the dampers carry load
    assert np.all(np.isfinite(expected))


# ------------------------------------------------------------------ lifecycle, bad input
def _env(domain):
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                OPENBLAS_NUM_THREADS='1', PYTHONUNBUFFERED='1')


def _lifecycle(env, *args):
    for _ in range(5):
        res = subprocess.run([ROS2, 'lifecycle', *args], env=env, capture_output=True,
                             text=True, timeout=60)
        out = res.stdout + res.stderr
        if 'Node not found' not in out and 'not available' not in out:
            break
        time.sleep(1.0)
    return out


def _change_state(env, node, body):
    """Call ``node``'s change_state service with ``body``; the CLI's output."""
    res = subprocess.run([ROS2, 'service', 'call', f'{node}/change_state',
                          'lifecycle_msgs/srv/ChangeState', body], env=env,
                         capture_output=True, text=True, timeout=60)
    return res.stdout + res.stderr


@pytest.mark.skipif(not os.path.exists(ROS2), reason='the ros2 command line is not installed')
def test_lifecycle_transitions_with_ros2_lifecycle_and_bad_commands(install_prefix, tmp_path):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    domain = ros_domain(41)
    env = _env(domain)
    logs = [open(tmp_path / f'{n}.log', 'w', encoding='utf-8') for n in ('driver', 'ctl')]
    procs = [subprocess.Popen([ROS2, 'run', 'polode_ros', name, '--ros-args', '-p',
                               'autostart:=false', '-p', 'command_timeout:=0.3'
                               if name == 'mr_damper_driver' else 'state_timeout:=0.5'],
                              env=env, stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
             for name, log in zip(('mr_damper_driver', 'controller'), logs)]
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = Node('lifecycle_probe', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    got = {'current': [], 'command': []}
    node.create_subscription(Float64MultiArray, '/polode/coil_current',
                             lambda m: got['current'].append(m), 10)
    node.create_subscription(Float64MultiArray, '/polode/damping_command',
                             lambda m: got['command'].append(m), 10)
    pub = node.create_publisher(Float64MultiArray, '/polode/damping_command', 10)

    def spin(seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)

    def send(values, seconds=0.6):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            msg = Float64MultiArray(data=[float(v) for v in values])
            msg.layout.dim = [MultiArrayDimension(label='damper', size=len(values),
                                                  stride=len(values))]
            pub.publish(msg)
            ex.spin_once(timeout_sec=0.02)

    try:
        assert 'unconfigured' in _lifecycle(env, 'get', '/mr_damper_driver')
        send([2.0e4, 2.0e4], 0.3)
        assert not got['current']                # unconfigured: nothing is commanded
        for target in ('/mr_damper_driver', '/controller'):
            assert 'successful' in _lifecycle(env, 'set', target, 'configure').lower()
        send([2.0e4, 2.0e4], 0.3)
        assert not got['current']                # inactive: silent
        assert 'successful' in _lifecycle(env, 'set', '/mr_damper_driver',
                                          'activate').lower()
        send([2.0e4, 2.0e4], 1.0)
        assert got['current']
        # bad commands: NaN, negative, the wrong length, huge -> currents inside [0, 2] A
        n_before = len(got['current'])
        for bad in ([float('nan'), 1e4], [-5e3, 1e4], [1e4], [1e12, 1e12]):
            send(bad, 0.3)
        values = np.array([m.data for m in got['current']])
        assert len(got['current']) > n_before
        assert np.all(np.isfinite(values)) and np.all((values >= 0.0) & (values <= 2.0))
        # deactivate: the fail-safe current (labelled so), then silence
        got['current'].clear()
        assert 'successful' in _lifecycle(env, 'set', '/mr_damper_driver',
                                          'deactivate').lower()
        spin(0.5)
        labels = [m.layout.dim[0].label for m in got['current']]
        assert 'damper;fallback' in labels
        assert all(m.data.tolist() == [0.0, 0.0] for m in got['current']
                   if m.layout.dim[0].label == 'damper;fallback')
        got['current'].clear()
        send([2.0e4, 2.0e4], 0.6)
        assert not got['current']
        # the controller: activate, deactivate sends its fallback command
        assert 'successful' in _lifecycle(env, 'set', '/controller', 'activate').lower()
        # a transition the state does not offer, by id: refused, and the node goes on (it
        # raised in the executor: a FATAL, and the node was gone); the same on the inactive
        # driver with an id no transition has
        assert 'success=False' in _change_state(env, '/controller', '{transition: {id: 2}}')
        assert 'active' in _lifecycle(env, 'get', '/controller')
        assert 'success=False' in _change_state(env, '/mr_damper_driver',
                                                '{transition: {id: 99}}')
        assert 'inactive' in _lifecycle(env, 'get', '/mr_damper_driver')
        got['command'].clear()
        assert 'successful' in _lifecycle(env, 'set', '/controller', 'deactivate').lower()
        spin(0.5)
        assert any(m.layout.dim[0].label == 'damper;fallback' for m in got['command'])
        # cleanup, then shutdown
        assert 'successful' in _lifecycle(env, 'set', '/mr_damper_driver', 'cleanup').lower()
        assert 'successful' in _lifecycle(env, 'set', '/mr_damper_driver',
                                          'shutdown').lower()
        assert 'finalized' in _lifecycle(env, 'get', '/mr_damper_driver')
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGINT)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
        for log in logs:
            log.close()
    text = (tmp_path / 'driver.log').read_text()
    assert 'Traceback' not in text, text


def test_a_bad_driver_start_stops_with_one_line(install_prefix):
    res = subprocess.run([os.path.join(str(install_prefix), 'lib', 'polode_ros',
                                       'mr_damper_driver'), '--ros-args', '-p',
                          'model:=half_car_dass_tires'], env=_env(ros_domain(42)),
                         capture_output=True, text=True, timeout=300)
    err = res.stderr.strip().splitlines()
    assert res.returncode == 2 and 'Traceback' not in res.stderr
    assert err[-1].startswith('mr_damper_driver: error:') and 'no MR dampers' in err[-1]
