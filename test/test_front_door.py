# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
What a new user meets first, through the real ``ros2`` command line and the colcon install.

The nodes started with no arguments run a stable realtime loop until stopped; parameters
change at run time with exactly what ``ros2 param set`` and the SetParameters service send;
stamps are ROS time; two cars in two namespaces do not cross-talk; a plant that leaves its
range keeps running.
"""

import os
import signal
import subprocess
import sys
import time

from conftest import ros_domain
import numpy as np
import pytest

ROS2 = os.path.join(os.path.dirname(sys.executable), 'ros2')
pytestmark = pytest.mark.skipif(not os.path.exists(ROS2), reason='the ros2 command line is '
                                'not installed (scripts/setup_env.sh installs it)')


class Probe:
    """An rclpy node of its own context on a test's domain: subscribes, calls, spins."""

    def __init__(self, domain):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        self.rclpy = rclpy
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = Node('front_door_probe', context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.got = {}

    def listen(self, topic, msg_type, key, qos=None):
        from rclpy.qos import qos_profile_sensor_data
        self.got[key] = []
        self.node.create_subscription(msg_type, topic,
                                      lambda m: self.got[key].append((time.monotonic(), m)),
                                      qos or qos_profile_sensor_data)

    def spin(self, seconds, until=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.01)
            if until is not None and until():
                return True
        return until is None

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.ctx)


def _env(domain):
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                OPENBLAS_NUM_THREADS='1', PYTHONUNBUFFERED='1')


def _start(args, env, log):
    # its own process group: Ctrl-C in a terminal signals ros2 run and the node alike
    return subprocess.Popen([ROS2, 'run', 'polode_ros', *args], env=env, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGINT)
    codes = []
    for p in procs:
        try:
            codes.append(p.wait(timeout=20))
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            codes.append(None)
    return codes


def _cli(env, *args):
    """Run a ros2 command; again (as a user would) while its discovery misses the node."""
    for _ in range(5):
        res = subprocess.run([ROS2, *args], env=env, capture_output=True, text=True,
                             timeout=60)
        out = res.stdout + res.stderr
        if 'Node not found' not in out:
            break
        time.sleep(1.0)
    return res.returncode, out


def _plant_diag(msgs, name='polode plant_sim'):
    rows = []
    for _, arr in msgs:
        for st in arr.status:
            if st.name.startswith(name):
                rows.append((st.level, st.message, {kv.key: kv.value for kv in st.values}))
    return rows


@pytest.fixture(scope='module')
def default_loop(install_prefix, tmp_path_factory):
    """plant_sim and controller started with no arguments, as `ros2 run` starts them."""
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    domain = ros_domain(80)
    env = _env(domain)
    log = open(tmp_path_factory.mktemp('front_door') / 'nodes.log', 'w+', encoding='utf-8')
    probe = Probe(domain)
    probe.listen('/polode/state', JointState, 'state')
    probe.listen('/polode/damping_command', Float64MultiArray, 'command')
    probe.listen('/diagnostics', DiagnosticArray, 'diagnostics')
    procs = [_start(['plant_sim'], env, log), _start(['controller'], env, log)]
    assert probe.spin(120.0, until=lambda: len(probe.got['command']) > 10 and _plant_diag(
        probe.got['diagnostics'])), 'no command or no plant diagnostics'
    # the plant runs passive until the controller's first command: where the controller came
    # up late (a busy machine), the roll has grown toward the passive level; 3 s of control
    # (600 commands) let that transient decay before the tests look at the loop
    probe.spin(30.0, until=lambda: len(probe.got['command']) > 600)
    yield {'probe': probe, 'env': env, 'procs': procs, 'log': log}
    codes = _stop(procs)
    probe.close()
    log.seek(0)
    text = log.read()
    log.close()
    assert codes == [0, 0], text[-3000:]
    assert 'Traceback' not in text


def test_defaults_run_a_stable_realtime_loop_until_stopped(default_loop):
    probe = default_loop['probe']
    n0 = len(probe.got['state'])
    before = _plant_diag(probe.got['diagnostics'])[-1][2]
    probe.spin(6.0)
    after = _plant_diag(probe.got['diagnostics'])[-1][2]
    states = probe.got['state'][n0:]
    published = int(after['states_published']) - int(before['states_published'])
    assert 5.0 * 200 * 0.9 < published < 7.0 * 200 * 1.05          # 200 Hz, realtime
    assert len(states) > 0.5 * published                            # best effort: most heard
    assert all(p.poll() is None for p in default_loop['procs'])     # still running
    now = time.time_ns()
    stamp = states[-1][1].header.stamp
    assert abs(stamp.sec * 10**9 + stamp.nanosec - now) < 1e9        # ROS time, not 0-based
    phi = [m.position[list(m.name).index('phi')] for _, m in states]
    # controlled: well below the passive DASS's steady 58.6 mrad under the same force
    assert max(abs(p) for p in phi) < 0.045
    cmds = np.array([m.data for _, m in probe.got['command']])
    assert np.all(np.isfinite(cmds)) and np.all(cmds >= 1000.0) and np.all(cmds <= 50000.0)
    plant = _plant_diag(probe.got['diagnostics'])
    assert plant and plant[-1][0] == b'\x00' and plant[-1][2]['divergences'] == '0'
    assert plant[-1][2]['command_publishers'] == '/controller'


def test_ros2_param_set_changes_array_parameters_at_run_time(default_loop):
    env, probe = default_loop['env'], default_loop['probe']
    code, out = _cli(env, 'param', 'set', '/controller', 'q_weights', '[20000.0, 400.0]')
    assert code == 0 and 'Set parameter successful' in out, out
    code, out = _cli(env, 'param', 'get', '/controller', 'q_weights')
    assert '[20000.0, 400.0]' in out, out
    code, out = _cli(env, 'param', 'set', '/controller', 'u_max', '[40000.0, 40000.0]')
    assert 'Set parameter successful' in out, out
    mark = len(probe.got['command'])
    probe.spin(1.5)
    after = np.array([m.data for _, m in probe.got['command'][mark + 5:]])
    assert after.size and np.all(after <= 40000.0)
    code, out = _cli(env, 'param', 'set', '/controller', 'u_max', '[40000.0]')
    assert 'Setting parameter failed' in out and 'expected 2 values' in out, out
    code, out = _cli(env, 'param', 'set', '/controller', 'model', 'half_car_mdss')
    assert 'Setting parameter failed' in out, out
    code, out = _cli(env, 'param', 'describe', '/plant_sim', 'excitation_frequency')
    assert 'damped roll frequency' in out and 'Read only: true' in out, out
    code, out = _cli(env, 'param', 'get', '/plant_sim', 'u_min')
    assert '[1000.0, 1000.0]' in out, out
    # a rate set at run time is the rate the diagnostics come at
    code, out = _cli(env, 'param', 'set', '/plant_sim', 'diagnostics_rate', '10.0')
    assert 'Set parameter successful' in out, out
    probe.spin(0.5)
    mark = len(probe.got['diagnostics'])
    probe.spin(2.0)
    plant = _plant_diag(probe.got['diagnostics'][mark:])
    assert len(plant) >= 15, len(plant)


def test_set_parameters_service_takes_what_the_cli_sends(default_loop):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    probe = default_loop['probe']
    client = probe.node.create_client(SetParameters, '/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=10.0)

    def call(name, **value):
        req = SetParameters.Request(parameters=[Parameter(name=name,
                                                          value=ParameterValue(**value))])
        fut = client.call_async(req)
        probe.spin(10.0, until=fut.done)
        return fut.result().results[0]

    arr = ParameterType.PARAMETER_DOUBLE_ARRAY
    res = call('q_weights', type=arr, double_array_value=[15000.0, 300.0])
    assert res.successful, res.reason
    res = call('window', type=arr, double_array_value=[0.0, 1.0e9])
    assert res.successful, res.reason
    res = call('reference_hold', type=ParameterType.PARAMETER_STRING_ARRAY,
               string_array_value=['x_G'])
    assert not res.successful and 'x_G' in res.reason, res.reason
    res = call('start_subscribers', type=ParameterType.PARAMETER_INTEGER, integer_value=2)
    assert not res.successful and 'read-only' in res.reason.lower(), res.reason
    res = call('r_weight', type=ParameterType.PARAMETER_INTEGER, integer_value=2)
    assert not res.successful
    res = call('step_deadline', type=ParameterType.PARAMETER_DOUBLE, double_value=2.0)
    assert res.successful, res.reason
    res = call('riccati', type=ParameterType.PARAMETER_STRING, string_value='sideways')
    assert not res.successful and 'one of' in res.reason
    code, out = _cli(default_loop['env'], 'param', 'get', '/controller', 'q_weights')
    assert '[15000.0, 300.0]' in out, out


def test_a_new_controller_keeps_the_warm_start(dass):
    """Weights or bounds changed at run time: the Riccati solve starts from the last S."""
    from polode_ros.control.factory import build_controller
    spec = {'type': 'lqr', 'q_weights': {'phi': 1e4, 'phi_dot': 400.0}}
    old = build_controller(dass, spec)
    x = np.concatenate([dass.q0[dass.ind], np.full(dass.ni, 0.05)])
    for k in range(3):
        old.step(0.005 * k, x, np.array([500.0]))
    new = build_controller(dass, dict(spec, q_weights={'phi': 2e4, 'phi_dot': 400.0},
                                      bounds={'u_L': [1000.0, 40000.0],
                                              'u_R': [1000.0, 40000.0]}))
    new.carry_over(old)
    assert new.s_prev is old.s_prev
    assert np.all(new.u_last <= 40000.0)
    cmd = new.step(0.015, x, np.array([500.0]))
    assert cmd.info['riccati_path'] == 'warm'
    cold = build_controller(dass, dict(spec, q_weights={'phi': 2e4, 'phi_dot': 400.0}))
    assert cold.s_prev is None


def test_two_cars_in_two_namespaces_do_not_cross_talk(install_prefix, tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import Float64MultiArray
    from rclpy.qos import QoSProfile
    domain = ros_domain(81)
    env = _env(domain)
    log = open(tmp_path / 'cars.log', 'w+', encoding='utf-8')
    probe = Probe(domain)
    for car in ('car1', 'car2'):
        probe.listen(f'/{car}/polode/applied_damping', Float64MultiArray, car,
                     QoSProfile(depth=100))
    probe.listen('/diagnostics', DiagnosticArray, 'diagnostics')
    procs = []
    for car, u_max in (('car1', 50000.0), ('car2', 20000.0)):
        ns = ['-r', f'__ns:=/{car}']
        procs.append(_start(['plant_sim', '--ros-args', *ns], env, log))
        procs.append(_start(['controller', '--ros-args', *ns, '-p', 'controller_type:=passive',
                             '-p', 'passive_u:=max', '-p', f'u_max:=[{u_max}, {u_max}]'],
                            env, log))
    try:
        came = probe.spin(120.0, until=lambda: all(
            any(m.data[0] != 3593.0 for _, m in probe.got[c]) for c in ('car1', 'car2')))
        probe.spin(3.0)
    finally:
        codes = _stop(procs)
        probe.close()
    log.seek(0)
    text = log.read()
    assert came, (text[-3000:], {c: len(probe.got[c]) for c in ('car1', 'car2')})
    assert codes == [0, 0, 0, 0] and 'Traceback' not in text, text[-3000:]
    passive = 3593.0        # the plant's own, before the first command and after a timeout
    for car, own, other in (('car1', 50000.0, 20000.0), ('car2', 20000.0, 50000.0)):
        applied = np.array([m.data for _, m in probe.got[car]])
        assert np.mean(applied == own) > 0.5, car
        assert not np.any(applied == other), car            # never the other car's command
        assert np.all((applied == own) | (applied == passive)), car
    # (a writer seen before its node's name is discovered shows as _NODE_NAME_UNKNOWN_)
    pubs = {row[2]['command_publishers'] for row in _plant_diag(probe.got['diagnostics'])
            if 'UNKNOWN' not in row[2]['command_publishers']}
    assert pubs <= {'', '/car1/controller', '/car2/controller'} and len(pubs - {''}) == 2


@pytest.mark.parametrize('action', ['reset', 'hold'])
def test_a_plant_that_leaves_its_range_keeps_running(install_prefix, tmp_path, action):
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState
    domain = ros_domain(82 + (action == 'hold'))
    env = _env(domain)
    log = open(tmp_path / 'plant.log', 'w+', encoding='utf-8')
    probe = Probe(domain)
    probe.listen('/polode/state', JointState, 'state')
    probe.listen('/diagnostics', DiagnosticArray, 'diagnostics')
    proc = _start(['plant_sim', '--ros-args', '-p', 'model:=half_car_mdss', '-p',
                   'excitation_amplitude:=100000.0', '-p', f'on_divergence:={action}'], env, log)
    try:
        assert probe.spin(120.0, until=lambda: any(
            int(r[2].get('divergences', 0)) > 0 for r in _plant_diag(probe.got['diagnostics'])))
        probe.spin(2.0)
        running = proc.poll() is None
    finally:
        codes = _stop([proc])
        probe.close()
    log.seek(0)
    text = log.read()
    assert running and codes == [0] and 'Traceback' not in text, text[-3000:]
    errors = [line for line in text.splitlines() if '[ERROR]' in line]
    assert errors and all('left its range' in e for e in errors), text[-2000:]
    rows = _plant_diag(probe.got['diagnostics'])
    assert any(r[0] == b'\x02' and 'left its range' in r[1] for r in rows)
    last = probe.got['state'][-1][1]
    if action == 'hold':      # the last valid configuration, at rest
        assert np.all(np.array(last.velocity) == 0.0)
        assert int(rows[-1][2]['divergences']) == 1
    else:                     # started again from rest: it diverges again and again
        assert int(rows[-1][2]['divergences']) >= 1
