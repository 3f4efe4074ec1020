# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``echo_floor``: the transport floor of a ROS loop on this machine -- a trivial echo.

Usage::

    echo_floor echo [--executor events|single] [--qos sensor_data|best_effort|reliable]
    echo_floor ping [--rate HZ] [--seconds S] [--executor ...] [--qos ...]

Two rclpy processes, as the plant and the controller are: ``ping`` publishes a JointState of
the DASS state's size on a steady-clock timer, ``echo`` publishes each one straight back;
``ping`` measures the round trip from its publication to the echo's arrival, the way the
plant measures a state's command.  ``ping`` prints one JSON line (round trips, the fraction
answered within their own period, latency median / p99 / p99.9, its CPU %); ``echo`` prints
its own CPU % as it stops.  The QoS names are ``bench --ros-loop``'s: ``sensor_data`` (the
contract's: best-effort out, reliable keep-last-1 back, as state and command),
``best_effort`` and ``reliable`` (both ways).
"""

import argparse
import json
import signal
import sys
import time

from polode_ros.inputs.latency import LatencyHistogram

PING, PONG = 'polode_bench/ping', 'polode_bench/pong'
# (out, back) contract profile names of each QoS choice
QOS = {'sensor_data': ('sensor_data', 'command'),
       'best_effort': ('sensor_data', 'command_best_effort'),
       'reliable': ('reliable', 'command')}
NAMES = ['x_G', 'y_G', 'phi', 'x_T1', 'y_T1', 'x_T2', 'y_T2']   # a state of the DASS's size


def profiles(qos):
    """Return the (ping, pong) QoSProfiles of a QoS choice."""
    from polode_ros.nodes import contract
    out, back = QOS[qos]
    return (contract.qos_profile('state', name=out),
            contract.qos_profile('damping_command', name=back))


def make_executor(kind):
    """Return an EventsExecutor (``events``) or a SingleThreadedExecutor (``single``)."""
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor()


def cpu_percent(cpu0, wall0):
    """CPU % of this process since (process_time, monotonic) = (cpu0, wall0)."""
    return 100.0 * (time.process_time() - cpu0) / max(time.monotonic() - wall0, 1e-9)


class Echo:
    """Publishes every ping straight back; keeps its CPU from the first ping on."""

    def __init__(self, node, qos):
        from sensor_msgs.msg import JointState
        p_in, p_out = profiles(qos)
        self.pub = node.create_publisher(JointState, PONG, p_out)
        node.create_subscription(JointState, PING, self.on_ping, p_in)
        self.count = 0
        self.start = None

    def on_ping(self, msg):
        """Publish the message back as it came."""
        self.pub.publish(msg)
        if self.start is None:
            self.start = (time.process_time(), time.monotonic())
        self.count += 1

    def report(self):
        """Return the echoes sent and the CPU % since the first."""
        cpu = cpu_percent(*self.start) if self.start else float('nan')
        return {'role': 'echo', 'echoed': self.count, 'cpu_percent': cpu}


class Ping:
    """Publishes a state-sized JointState each period; times each echo."""

    def __init__(self, node, qos, rate, seconds, warmup=1.0):
        import numpy as np
        from sensor_msgs.msg import JointState
        from rclpy.clock import Clock, ClockType
        p_out, p_in = profiles(qos)
        self.node = node
        self.period_ns = int(round(1e9 / rate))
        self.pub = node.create_publisher(JointState, PING, p_out)
        self.sub = node.create_subscription(JointState, PONG, self.on_pong, p_in)
        self.msg = JointState(name=NAMES, position=[0.0] * len(NAMES),
                              velocity=[0.0] * len(NAMES))
        self.view = np.frombuffer(self.msg.position, float)
        self.latency = LatencyHistogram()
        self.sent = self.answered = self.in_period = 0
        self.warmup, self.seconds = warmup, seconds
        self.t0 = None
        self.cpu0 = None
        self.done = False
        self.timer = node.create_timer(1.0 / rate, self.tick,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))

    def matched(self):
        """Whether the echo hears the pings and is heard back."""
        return self.pub.get_subscription_count() > 0 and self.sub.get_publisher_count() > 0

    def tick(self):
        """Publish the next ping, stamped with its monotonic send time."""
        now = time.monotonic()
        if self.t0 is None:
            if not self.matched():
                return
            self.t0 = now
        elapsed = now - self.t0
        if elapsed < self.warmup:
            measuring = False
        elif elapsed < self.warmup + self.seconds:
            measuring = True
            if self.cpu0 is None:
                self.cpu0 = (time.process_time(), now)
        else:
            self.done = True
            return
        ns = time.monotonic_ns()
        self.msg.header.stamp.sec, self.msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        self.msg.header.frame_id = 'm' if measuring else 'w'
        self.view[0] = elapsed
        self.pub.publish(self.msg)
        if measuring:
            self.sent += 1

    def on_pong(self, msg):
        """Time the round trip of a measured ping."""
        lat = time.monotonic_ns() - (msg.header.stamp.sec * 1_000_000_000
                                     + msg.header.stamp.nanosec)
        if msg.header.frame_id != 'm':
            return
        self.answered += 1
        self.latency.add(lat)
        if lat <= self.period_ns:
            self.in_period += 1

    def report(self):
        """Return the run's figures (JSON-ready)."""
        out = {'role': 'ping', 'rate_hz': 1e9 / self.period_ns, 'sent': self.sent,
               'answered': self.answered, 'answered_in_period': self.in_period,
               'in_period_fraction': self.in_period / max(self.sent, 1),
               'cpu_percent': cpu_percent(*self.cpu0) if self.cpu0 else float('nan')}
        out.update(self.latency.summary())
        return out


def main(argv=None):
    """Entry point of ``echo_floor``."""
    parser = argparse.ArgumentParser(prog='echo_floor', description=__doc__.split('\n')[1])
    parser.add_argument('role', choices=('echo', 'ping'))
    parser.add_argument('--rate', type=float, default=1000.0)
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--executor', choices=('events', 'single'), default='events')
    parser.add_argument('--qos', choices=tuple(QOS), default='sensor_data')
    parser.add_argument('--cpu', type=int, default=-1, help='pin to this CPU (-1: no)')
    args = parser.parse_args(argv)
    if args.rate <= 0 or args.seconds <= 0:
        parser.error('--rate and --seconds must be positive')
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(1))
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from polode_ros.nodes.ros_params import dds_profiles, pin_cpu
    try:
        pin_cpu(args.cpu)
    except Exception as err:   # noqa: BLE001 - one line
        parser.error(str(err))
    dds_profiles()
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(f'polode_echo_floor_{args.role}')
    role = (Echo(node, args.qos) if args.role == 'echo'
            else Ping(node, args.qos, args.rate, args.seconds))
    executor = make_executor(args.executor)
    executor.add_node(node)
    import gc
    gc.collect()
    gc.freeze()
    deadline = time.monotonic() + 120.0 + args.seconds     # never waits for ever
    drain = None            # the ping's last measured pings: their echoes, 1 s at most
    try:
        while not stop:
            executor.spin_once(timeout_sec=0.1 if drain is None else 0.01)
            if args.role == 'ping' and time.monotonic() > deadline:
                break
            if getattr(role, 'done', False):
                drain = drain or time.monotonic() + 1.0
                if role.answered >= role.sent or time.monotonic() > drain:
                    break
    finally:
        print(json.dumps(role.report()), flush=True)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0 if args.role == 'echo' or role.done else 1


if __name__ == '__main__':
    sys.exit(main())
