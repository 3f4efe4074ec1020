# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Every parameter either node accepts at run time takes effect (set through SetParameters).

Both nodes run in this process on one executor (realtime DASS, 200 Hz), with a probe node that
calls their ``set_parameters`` services and listens to the loop's topics.  Each parameter is
set to a new value and its effect observed: on the topics where the loop shows it, else on
the object the loop reads it from.  Type-specific controller parameters of another type are
refused, with the reason.
"""

import os
import threading
import time

from conftest import ros_domain
import numpy as np
from polode_ros.nodes import contract
from polode_ros.params.settings import CONTROLLER, PLANT
import pytest


@pytest.fixture(scope='module')
def loop():
    os.environ['ROS_DOMAIN_ID'] = str(ros_domain(90))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.srv import SetParameters
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Float64MultiArray

    from polode_ros.nodes.controller import DampingController
    from polode_ros.nodes.plant_sim import PlantSim
    rclpy.init()
    plant, ctl = PlantSim(), DampingController()
    probe = Node('param_probe')
    got = {'force': [], 'applied': [], 'command': [], 'diag': []}

    def keep(key, value):
        got[key].append((time.monotonic(), value))
    # the realtime plant sends its force on the state (inputs_on state): the magnitude
    # along the model's direction, which is x for the DASS's lateral force
    probe.create_subscription(
        JointState, contract.topic('state')['name'],
        lambda m: keep('force', contract.state_inputs(m.name, m.effort)['external_force']),
        contract.qos_profile('state'))
    probe.create_subscription(Float64MultiArray, contract.topic('applied_damping')['name'],
                              lambda m: keep('applied', np.array(m.data)),
                              contract.qos_profile('applied_damping'))
    probe.create_subscription(Float64MultiArray, contract.topic('damping_command')['name'],
                              lambda m: keep('command', np.array(m.data)),
                              contract.qos_profile('damping_command'))
    probe.create_subscription(DiagnosticArray, '/diagnostics',
                              lambda m: [keep('diag', (s.name, s.message)) for s in m.status],
                              contract.qos_profile('diagnostics'))
    clients = {name: probe.create_client(SetParameters, f'/{name}/set_parameters')
               for name in ('plant_sim', 'controller')}
    ex = SingleThreadedExecutor()
    for node in (plant, ctl, probe):
        ex.add_node(node)
    thread = threading.Thread(target=ex.spin, daemon=True)
    thread.start()
    for client in clients.values():
        assert client.wait_for_service(timeout_sec=30.0)

    def set_param(node, name, value):
        from rclpy.parameter import Parameter
        req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        fut = clients[node].call_async(req)
        end = time.monotonic() + 10.0
        while not fut.done() and time.monotonic() < end:
            time.sleep(0.01)
        assert fut.done(), f'{node} {name}: no answer'
        return fut.result().results[0]

    def since(key, t0, wait):
        time.sleep(wait)
        return [v for t, v in got[key] if t >= t0]

    deadline = time.monotonic() + 60.0
    while len(got['command']) < 50 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert got['command'], 'the loop did not start'
    yield {'plant': plant, 'ctl': ctl, 'set': set_param, 'since': since}
    ex.shutdown(timeout_sec=2.0)
    thread.join(timeout=5.0)
    for node in (plant, ctl, probe):
        node.destroy_node()
    rclpy.try_shutdown()


def _ok(res):
    assert res.successful, res.reason


def test_every_run_time_parameter_is_covered():
    runtime = {p.name for p in PLANT if not p.read_only}
    assert runtime == {'excitation_amplitude', 'u_min', 'u_max', 'passive_damping',
                       'command_timeout', 'on_divergence', 'diagnostics_rate'}
    runtime = {p.name for p in CONTROLLER if not p.read_only}
    other_types = {'passive_u', 'skyhook_mode', 'c_sky', 'sh_add_alpha', 'mpc_horizon_steps',
                   'mpc_r_delta'}
    assert runtime == set(CONTROLLER_EFFECTS) | other_types


def test_plant_amplitude_bounds_passive_timeout_and_diagnostics_rate(loop):
    s, plant = loop['set'], loop['plant']
    _ok(s('plant_sim', 'excitation_amplitude', 500.0))
    t0 = time.monotonic()
    force = np.abs(loop['since']('force', t0 + 0.2, 1.8))
    assert 350.0 < force.max() <= 500.0 + 1e-9
    _ok(s('plant_sim', 'u_max', [20000.0, 20000.0]))
    _ok(s('plant_sim', 'u_min', [5000.0, 5000.0]))
    t0 = time.monotonic()
    applied = np.array(loop['since']('applied', t0 + 0.1, 1.0))
    assert applied.max() <= 20000.0 and applied.min() >= 5000.0
    # a timeout shorter than the round trip: every period runs on the passive damping
    _ok(s('plant_sim', 'passive_damping', [7000.0, 7000.0]))
    _ok(s('plant_sim', 'command_timeout', 1e-4))
    assert plant.cmd_in.binding.timeout_s == 1e-4
    t0 = time.monotonic()
    applied = np.array(loop['since']('applied', t0 + 0.1, 1.0))
    assert np.mean(np.all(applied == 7000.0, axis=1)) > 0.9
    _ok(s('plant_sim', 'command_timeout', 0.5))
    t0 = time.monotonic()
    applied = np.array(loop['since']('applied', t0 + 0.1, 1.0))
    assert np.mean(np.all(applied == 7000.0, axis=1)) < 0.5
    _ok(s('plant_sim', 'diagnostics_rate', 10.0))
    t0 = time.monotonic()
    rows = [r for r in loop['since']('diag', t0 + 0.3, 2.0) if r[0].startswith('polode plant')]
    assert 14 <= len(rows) <= 22        # 10 Hz over 1.7 s (2 Hz before)


# parameter: (new value, the effect seen on the running controller node)
CONTROLLER_EFFECTS = {
    'q_weights': ([2.0e4, 400.0], lambda n: n.ctl.q[0, 0] == 2.0e4),
    # the DASS's state is (phi, phi_dot): the names in the other order swap the weights
    'q_state_names': (['phi_dot', 'phi'], lambda n: n.ctl.q[0, 0] == 400.0),
    'r_weight': (3.0, lambda n: np.allclose(np.diag(n.ctl.r), 3.0)),
    'riccati': ('finite', lambda n: n.ctl.riccati == 'finite'),
    'horizon': (0.5, lambda n: n.ctl.horizon == 0.5),
    'reference_hold': (['phi'], lambda n: n.ctl.reference.held.size == 1),
    'stroke_velocity_min': (1e-3, lambda n: n.ctl.stroke_velocity_min == 1e-3),
    'u_min': ([2000.0, 2000.0], lambda n: np.all(n.ctl.u_min == 2000.0)),
    'u_max': ([30000.0, 30000.0], lambda n: np.all(n.ctl.u_max == 30000.0)),
    'fallback_damping': ([4000.0, 4000.0], lambda n: np.all(n.ctl.fallback == 4000.0)),
    'window': ([0.0, 1.0e9], lambda n: n.ctl.window == (0.0, 1.0e9)),
    'state_timeout': (0.8, lambda n: n.state_in.binding.timeout_s == 0.8),
    'step_deadline': (2.0, lambda n: n.values['step_deadline'] == 2.0),
    'diagnostics_rate': (5.0, lambda n: n.diag_timer.timer_period_ns == 200_000_000),
}


@pytest.mark.parametrize('name', list(CONTROLLER_EFFECTS))
def test_controller_parameter_takes_effect(loop, name):
    value, effect = CONTROLLER_EFFECTS[name]
    node = loop['ctl']
    _ok(loop['set']('controller', name, value))
    assert effect(node), name
    assert node.get_parameter(name).value == value or list(
        node.get_parameter(name).value) == value


def test_controller_commands_follow_new_bounds(loop):
    _ok(loop['set']('controller', 'u_max', [25000.0, 25000.0]))
    t0 = time.monotonic()
    cmds = np.array(loop['since']('command', t0 + 0.1, 1.0))
    assert cmds.size and cmds.max() <= 25000.0


@pytest.mark.parametrize('name, value', [('c_sky', 1.0e4), ('skyhook_mode', 'continuous'),
                                         ('passive_u', 'max'), ('sh_add_alpha', 10.0),
                                         ('mpc_horizon_steps', 10), ('mpc_r_delta', 0.5)])
def test_a_parameter_of_another_controller_type_is_refused(loop, name, value):
    res = loop['set']('controller', name, value)
    assert not res.successful and 'runs lqr' in res.reason


def test_bounds_outside_the_model_are_refused_at_run_time(loop):
    res = loop['set']('controller', 'u_max', [1e12, 1e12])
    assert not res.successful and "model's damper bounds" in res.reason
    assert loop['ctl'].ctl.u_max.max() <= 5e4


@pytest.mark.parametrize('node', ['plant_sim', 'controller'])
def test_use_sim_time_is_refused_at_run_time_and_the_loop_goes_on(loop, node):
    res = loop['set'](node, 'use_sim_time', True)
    assert not res.successful and 'set at start' in res.reason
    who = loop['plant'] if node == 'plant_sim' else loop['ctl']
    assert who.get_parameter('use_sim_time').value is False
    assert loop['set'](node, 'use_sim_time', False).successful     # no change: accepted
    t0 = time.monotonic()
    assert len(loop['since']('command', t0, 0.5)) > 20     # 200 Hz: the loop still runs


@pytest.mark.parametrize('node', ['plant_sim', 'controller'])
def test_an_undeclared_parameter_is_refused_by_its_name(loop, node):
    # rclpy's own reason read "Invalid access to undeclared parameter(s): []"
    res = loop['set'](node, 'bogus_gain', 1.0)
    assert not res.successful and "'bogus_gain'" in res.reason, res.reason


# last: the plant holds its configuration from here on
def test_plant_on_divergence_hold_takes_effect(loop):
    s = loop['set']
    _ok(s('plant_sim', 'on_divergence', 'hold'))
    _ok(s('plant_sim', 'excitation_amplitude', 1.0e6))     # the linkage leaves its range
    t0 = time.monotonic()
    rows = [r for r in loop['since']('diag', t0, 3.0) if r[0].startswith('polode plant')]
    assert any('hold' in msg for _, msg in rows), rows[-3:]
