# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``bench --take``: what the publisher check costs a message, on each executor.

Usage::

    bench --take [--rounds N] [--out DIR]

In one process, for each executor a node accepts (``events``, ``single``) and each way of
taking a message -- a plain node subscription (rclpy's take: no publisher identity) and a
:class:`polode_ros.nodes.bound_input.BoundInput` (the GID take, the envelope, the
deserialization) -- it publishes one contract-sized ``JointState``, spins the executor until
the callback has the message, and repeats ``N`` times (after 200 unmeasured rounds).  Each
row: wall and CPU microseconds a round (publish, the middleware's loopback, take, callback),
and the bound input's extra cost over the subscription on the same executor.  Writes
``bench.json`` and ``bench.md`` into DIR (``results/bench_take``).
"""

import argparse
import json
import os
import time

EXECUTORS = ('events', 'single')
PATHS = ('subscription', 'bound input')


def _executor(kind):
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor()


def time_rounds(kind, path, rounds, warm=200):
    """Return (wall us, CPU us) a round of ``path`` on executor ``kind`` (rclpy is up)."""
    from rclpy.node import Node
    from rclpy.qos import QoSProfile
    from sensor_msgs.msg import JointState

    from polode_ros.inputs.binding import SourceBinding
    from polode_ros.nodes.bound_input import BoundInput, destroy_inputs
    tag = f"{kind}_{path.replace(' ', '_')}"
    reader, writer = Node(f'take_reader_{tag}'), Node(f'take_writer_{tag}')
    got = [0]

    def count(_):
        got[0] += 1
    if path == 'bound input':
        BoundInput(reader, JointState, f'take_{tag}', QoSProfile(depth=1),
                   lambda env: count(env.message()), SourceBinding(60.0), 4096)
    else:
        reader.create_subscription(JointState, f'take_{tag}', count, QoSProfile(depth=1))
    pub = writer.create_publisher(JointState, f'take_{tag}', QoSProfile(depth=1))
    ex = _executor(kind)
    ex.add_node(reader)
    ex.add_node(writer)
    end = time.monotonic() + 10.0
    while pub.get_subscription_count() == 0 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.01)
    msg = JointState(name=['x_G', 'y_G', 'phi', 'l_1', 'l_2', 'l_3'], position=[0.1] * 6,
                     velocity=[0.2] * 6)
    result = None
    for n in (warm, rounds):
        got[0] = 0
        c0, t0 = time.process_time(), time.perf_counter()
        for k in range(n):
            pub.publish(msg)
            while got[0] <= k:
                ex.spin_once(timeout_sec=0.1)
        result = ((time.perf_counter() - t0) / n * 1e6, (time.process_time() - c0) / n * 1e6)
    ex.shutdown()
    destroy_inputs(reader)
    reader.destroy_node()
    writer.destroy_node()
    return result


def run(rounds=5000, domain=None):
    """Time every executor and path; returns the rows."""
    if domain is not None:
        os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    import rclpy
    rclpy.init()
    rows = []
    try:
        for kind in EXECUTORS:
            base = None
            for path in PATHS:
                wall, cpu = time_rounds(kind, path, rounds)
                base = wall if base is None else base
                rows.append({'executor': kind, 'take': path, 'rounds': rounds,
                             'wall_us': wall, 'cpu_us': cpu, 'extra_us': wall - base})
    finally:
        rclpy.try_shutdown()
    return rows


def markdown(rows):
    """Return the table of :func:`run`'s rows (markdown)."""
    lines = ['| executor | take | rounds | wall [us] a round | CPU [us] a round | extra over '
             'the subscription [us] |', '|---|---|---|---|---|---|']
    for r in rows:
        lines.append(f"| {r['executor']} | {r['take']} | {r['rounds']} | {r['wall_us']:.1f} | "
                     f"{r['cpu_us']:.1f} | {r['extra_us']:+.1f} |")
    return '\n'.join(lines) + '\n'


def main(argv=None, machine_info=None):
    """Entry point of ``bench --take``."""
    parser = argparse.ArgumentParser(prog='bench --take', description=__doc__.split('\n')[1])
    parser.add_argument('--rounds', type=int, default=5000)
    parser.add_argument('--out', default=os.path.join('results', 'bench_take'))
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error('--rounds must be at least 1')
    rows = run(args.rounds)
    text = markdown(rows)
    if machine_info is not None:
        text += '\nmachine: ' + ', '.join(f'{k} {v}' for k, v in machine_info().items()) + '\n'
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'bench.json'), 'w', encoding='utf-8') as stream:
        json.dump({'rows': rows}, stream, indent=2)
    with open(os.path.join(args.out, 'bench.md'), 'w', encoding='utf-8') as stream:
        stream.write(text)
    print(text, end='')
    return 0
