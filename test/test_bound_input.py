# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Bound inputs on every executor a node accepts: another publisher's message is never used.

Each test runs its nodes in this process on the executor named (``events``: rclpy's
EventsExecutor, the realtime default; ``single``: the single-threaded one).  One message is
published at a time and the executor spun until it has been handled, so every count is exact.
"""

import os
import time

from conftest import ros_domain
import numpy as np
from polode_ros.inputs.binding import SourceBinding
from polode_ros.nodes import contract
import pytest

EXECUTORS = ('events', 'single')


@pytest.fixture
def ros(request):
    """Start rclpy on this test's own domain; yield a factory of executors; shut down."""
    os.environ['ROS_DOMAIN_ID'] = str(ros_domain(120 + len(request.node.name) % 50))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy
    rclpy.init()
    made = []

    def executor(kind):
        if kind == 'events':
            from rclpy.experimental import EventsExecutor
            ex = EventsExecutor()
        else:
            from rclpy.executors import SingleThreadedExecutor
            ex = SingleThreadedExecutor()
        made.append(ex)
        return ex
    yield executor
    for ex in made:
        ex.shutdown()
    rclpy.try_shutdown()


def spin_until(ex, done, timeout=10.0):
    """Spin ``ex`` until ``done()`` or ``timeout`` s (then False)."""
    end = time.monotonic() + timeout
    while not done():
        if time.monotonic() > end:
            return False
        ex.spin_once(timeout_sec=0.01)
    return True


def _pair(ex, node, topic, msg_type, qos):
    """Two publisher nodes on ``topic``, matched with ``node``'s reader, on ``ex``."""
    from rclpy.node import Node
    pubs = []
    for name in ('first_publisher', 'second_publisher'):
        other = Node(name)
        ex.add_node(other)
        pubs.append(other.create_publisher(msg_type, topic, qos))
    ex.add_node(node)
    assert spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs))
    return pubs


def _reader(name, topic, qos, keep, every=False):
    """Return (node, bound input, kept): a Float64MultiArray reader that binds what it takes."""
    from rclpy.node import Node
    from std_msgs.msg import Float64MultiArray

    from polode_ros.nodes.bound_input import BoundInput
    node = Node(name)
    got = []

    def take(env):
        got.append(keep(env))
        bound.binding.accept(env.source, time.monotonic())
    bound = BoundInput(node, Float64MultiArray, topic, qos, take, SourceBinding(60.0),
                       max_bytes=256, every=every)
    return node, bound, got


@pytest.mark.parametrize('kind', EXECUTORS)
def test_another_publisher_is_dropped_unseen_and_an_oversized_message_unread(ros, kind):
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Float64MultiArray

    from polode_ros.nodes.bound_input import bound_inputs, destroy_inputs
    ex = ros(kind)
    node, bound, got = _reader('bound_reader', 'bound_topic', QoSProfile(depth=10),
                               lambda env: (env.source, list(env.message().data)))
    first, second = _pair(ex, node, 'bound_topic', Float64MultiArray, QoSProfile(depth=10))
    assert bound.identified and bound_inputs(node) == [bound]

    def send(pub, data):
        seen = len(got) + bound.binding.dropped + bound.oversize
        pub.publish(Float64MultiArray(data=data))
        assert spin_until(ex, lambda: len(got) + bound.binding.dropped + bound.oversize > seen)

    for k in range(10):
        send(first if k % 2 == 0 else second, [float(k)])
    send(first, [0.0] * 100)                  # 800 bytes of data: over max_bytes
    send(second, [0.0] * 100)
    # the first publisher bound the input; the second's messages never reached the callback
    assert [d for _, d in got] == [[0.0], [2.0], [4.0], [6.0], [8.0]]
    assert len({s for s, _ in got}) == 1
    assert bound.binding.dropped == 6 and bound.oversize == 1
    destroy_inputs(node)
    assert bound_inputs(node) == [] and bound.buf is None
    node.destroy_node()


@pytest.mark.parametrize('kind', EXECUTORS)
def test_a_reader_of_every_reading_takes_a_burst_in_order_and_none_of_another(ros, kind):
    # the state estimator's sensor inputs (every=True): each admitted message of a turn
    # reaches the callback, in order, where the others act on the newest only; published
    # as a burst (no spin between), the bound publisher's ten all come and the second
    # publisher's are dropped unseen -- on the events executor, the realtime default, too
    from std_msgs.msg import Float64MultiArray

    from polode_ros.nodes.bound_input import destroy_inputs
    ex = ros(kind)
    qos = contract.qos_profile('imu', 'lockstep', True)       # the estimator's sensor reader
    node, bound, got = _reader('every_reader', 'every_topic', qos,
                               lambda env: (list(env.message().data),
                                            env.info['last_of_turn']), every=True)
    first, second = _pair(ex, node, 'every_topic', Float64MultiArray, qos)
    first.publish(Float64MultiArray(data=[-1.0]))             # binds the input to the first
    assert spin_until(ex, lambda: len(got) == 1)
    for k in range(10):
        first.publish(Float64MultiArray(data=[float(k)]))
        second.publish(Float64MultiArray(data=[100.0 + k]))
    assert spin_until(ex, lambda: len(got) == 11 and bound.binding.dropped == 10)
    assert [d for d, _ in got] == [[-1.0]] + [[float(k)] for k in range(10)]
    # each turn's newest says so (the estimator estimates at the newest force of a turn)
    assert got[0][1] and got[-1][1]
    destroy_inputs(node)
    node.destroy_node()


@pytest.mark.parametrize('kind', EXECUTORS)
def test_the_mr_driver_takes_commands_from_one_controller_and_copies_no_label(ros, kind):
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    from polode_ros.inputs.state_gate import joint_state_entries
    from polode_ros.nodes.mr_damper_driver import MRDamperDriver
    ex = ros(kind)
    driver = MRDamperDriver()
    n = len(driver.mech.dampers)
    probe = Node('current_probe')
    currents = []
    probe.create_subscription(Float64MultiArray, contract.topic('coil_current')['name'],
                              lambda m: currents.append((m.layout.dim[0].label,
                                                         np.array(m.data))),
                              contract.qos_profile('coil_current'))
    ex.add_node(probe)
    controller, rogue = _pair(ex, driver, contract.topic('damping_command')['name'],
                              Float64MultiArray, contract.qos_profile('damping_command'))
    assert spin_until(ex, lambda: driver.pub_current.get_subscription_count() > 0)

    def send(pub, label, value):
        before = len(currents) + driver.cmd_in.binding.dropped + driver.cmd_in.oversize
        msg = Float64MultiArray(data=[value] * n)
        msg.layout.dim = [MultiArrayDimension(label=label, size=n, stride=n)]
        pub.publish(msg)
        assert spin_until(ex, lambda: len(currents) + driver.cmd_in.binding.dropped
                          + driver.cmd_in.oversize > before)

    # the state the commands answer (its rates by stamp; a command waits for its state)
    plant = Node('plant_probe')
    ex.add_node(plant)
    pub_state = plant.create_publisher(JointState, contract.topic('state')['name'],
                                       contract.qos_profile('state'))
    assert spin_until(ex, lambda: pub_state.get_subscription_count() > 0)
    mech = driver.mech
    qdot = np.full(mech.n, 0.0)
    x = mech.state_at(mech.q0[mech.ind], qdot[mech.ind])
    names, position, velocity = joint_state_entries(mech, mech.q0, qdot, x)
    state = JointState(name=list(names), position=list(position), velocity=list(velocity))
    contract.ns_to_stamp(1_000_000_000, state.header.stamp)
    pub_state.publish(state)
    assert spin_until(ex, lambda: driver.counts['rates_received'] == 1)
    stamp = contract.command_label(1_000_000_000)
    send(controller, stamp, 2000.0)
    send(rogue, contract.FALLBACK_LABEL, 0.0)          # a false fallback: dropped unseen
    send(rogue, stamp, 1.0e5)
    send(controller, 'damper;' + 'x' * 100_000, 3000.0)    # the bound one, oversized
    send(controller, 'damper;' + 'x' * 500, 3000.0)        # under the size limit
    labels = [label for label, _ in currents]
    assert labels == [stamp, 'damper']                     # made from what they say
    assert driver.cmd_in.binding.dropped == 2 and driver.cmd_in.oversize == 1
    for _, i in currents:
        assert np.all(np.isfinite(i)) and np.all((i >= 0) & (i <= driver.mech.u_max))
    from polode_ros.nodes.bound_input import destroy_inputs
    destroy_inputs(driver)
    driver.destroy_node()
    probe.destroy_node()
    plant.destroy_node()
