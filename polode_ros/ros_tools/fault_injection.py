# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Feed the controller node bad state messages and check what it does (no plant needed).

``python -m polode_ros.ros_tools.fault_injection [--params FILE] [--executor single|events]
[--json]`` starts the controller node in this process with a test node beside it, on the
executor named, and publishes one case after another (valid states, wrong names, missing
velocities, NaN, absurd values, time going backwards or far ahead, a burst of duplicates, a
silence, a restarted source) and prints, for each case, which counters moved and what
commands came out.  Every command must be finite
and inside the bounds; exit code 1 if any is not, or a case did not do what it should.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

STATE_TIMEOUT = 1.0


def _cases(mech, x0_pos, x0_vel):
    """(name, list of (names, positions, velocities, stamp offset s), expected counter)."""
    names = list(mech.coordinates)
    good = (names, list(x0_pos), list(x0_vel))
    rev = (names[::-1], list(x0_pos)[::-1], list(x0_vel)[::-1])
    roll = names.index('phi') if 'phi' in names else 0
    big_roll = list(x0_pos)
    big_roll[roll] = 3.0
    fast = list(x0_vel)
    fast[0] = 1e6
    nan_pos = list(x0_pos)
    nan_pos[0] = float('nan')
    inf_vel = list(x0_vel)
    inf_vel[-1] = float('inf')
    neg_inf_pos = list(x0_pos)
    neg_inf_pos[roll] = float('-inf')
    wrong = ['bogus'] + names[1:]
    return [
        ('valid state', [good], 'commands_sent'),
        ('names in another order', [rev], 'commands_sent'),
        ('wrong joint names', [(wrong, good[1], good[2])], 'rejected_names'),
        ('repeated joint name', [([names[0]] * len(names), good[1], good[2])],
         'rejected_names'),
        ('missing velocities', [(names, good[1], [])], 'rejected_sizes'),
        ('arrays of unequal length', [(names, good[1][:-1], good[2])], 'rejected_sizes'),
        ('NaN position', [(names, nan_pos, good[2])], 'rejected_nonfinite'),
        ('+inf velocity', [(names, good[1], inf_vel)], 'rejected_nonfinite'),
        ('-inf roll', [(names, neg_inf_pos, good[2])], 'rejected_nonfinite'),
        ('roll of 3 rad', [(names, big_roll, good[2])], 'rejected_range'),
        ('1e6 m/s', [(names, good[1], fast)], 'rejected_range'),
        ('time going backwards', [good + (-0.5,)], 'rejected_time'),
        ('stamp 10 s in the future', [good + (10.0,)], 'rejected_future'),
        ('stamp 5 s in the past (stale)', [good + (-5.0,)], 'rejected_stale'),
        ('burst of 50 duplicates', [good + ('same',)] * 50, 'rejected_time'),
        ('a second publisher (valid state)', [good + ('other',)], 'states_other_publisher'),
        ('1000 entries (over the size limit)',
         [(names, [0.0] * 1000, [0.0] * 1000)], 'states_oversize'),
        # stamped one 5 ms period after the valid state before it, not at the clock: the
        # bound grows with the time between the stamps (0.1 m is allowed after 14 ms), and a
        # loaded CI run took longer than that to hand the first state to the controller
        ('position jump of 0.1 m in one period',
         [(names, [v + (0.1 if k == 0 else 0.0) for k, v in enumerate(x0_pos)], good[2],
           0.005)], 'rejected_jump'),
        ('silence longer than state_timeout', [], 'stale_timeouts'),
        ('states resume after the silence (a new run)', [good + ('restart',)],
         'source_restarts'),
        ('valid state after the restart', [good], 'commands_sent'),
        ('the source has no state (no positions, no velocities)', [(names, [], [])],
         'states_unavailable'),
        ('a state after the source had none (a new run)', [good], 'source_restarts'),
    ]


def run(params_file, domain=None, executor='single'):
    """Run every case on ``executor`` (``single`` or ``events``); one result per case."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from polode_ros.nodes import contract
    from polode_ros.nodes.controller import DampingController

    if domain is not None:
        os.environ['ROS_DOMAIN_ID'] = str(domain)
    rclpy.init(args=['--ros-args', '--params-file', params_file,
                     '-p', f'controller:state_timeout:={STATE_TIMEOUT}',
                     '-p', 'controller:window:=[-1.0e+9, 1.0e+9]'])
    results = []
    try:
        ctl = DampingController()
        probe = Node('fault_probe')
        pub = probe.create_publisher(JointState, contract.topic('state')['name'],
                                     contract.qos_profile('state'))
        other = Node('second_state_publisher')
        pub_other = other.create_publisher(JointState, contract.topic('state')['name'],
                                           contract.qos_profile('state'))
        got = []
        probe.create_subscription(Float64MultiArray, contract.topic('damping_command')['name'],
                                  lambda m: got.append(np.array(m.data)),
                                  contract.qos_profile('damping_command'))
        if executor == 'events':
            from rclpy.experimental import EventsExecutor
            ex = EventsExecutor()
        else:
            ex = SingleThreadedExecutor()
        ex.add_node(ctl)
        ex.add_node(probe)
        ex.add_node(other)

        def spin(seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                ex.spin_once(timeout_sec=0.01)

        deadline = time.monotonic() + 5.0
        while ((pub.get_subscription_count() == 0 or pub_other.get_subscription_count() == 0)
               and time.monotonic() < deadline):
            spin(0.05)
        mech = ctl.mech
        q0 = mech.q0
        qdot0 = np.zeros(mech.n)
        qdot0[mech.ind] = 0.05
        u_lo, u_hi = ctl.ctl.u_min, ctl.ctl.u_max
        clock = ctl.get_clock()
        last = {'ns': None}

        def stamp_for(offset):
            now = clock.now().nanoseconds
            if offset == 'same':
                return last['ns']
            if offset == 'other':
                return max(now, (last['ns'] or 0) + 1_000_000)
            if offset == 'restart':
                return now                             # a new run, stamped with ROS time
            if isinstance(offset, float):
                return (last['ns'] or now) + int(offset * 1e9)
            return max(now, (last['ns'] or 0) + 1_000_000)

        good = (list(mech.coordinates), list(q0), list(qdot0))
        for name, msgs, counter in _cases(mech, q0, qdot0):
            if msgs and counter != 'source_restarts':
                msgs = [good] + msgs        # a fresh valid state first: not stale
            before = ctl.counts_now()
            n_got = len(got)
            if not msgs:
                spin(2.5 * STATE_TIMEOUT)
            for item in msgs:
                names, pos, vel = item[:3]
                ns = stamp_for(item[3] if len(item) > 3 else None)
                msg = JointState()
                contract.ns_to_stamp(ns, msg.header.stamp)
                msg.name, msg.position, msg.velocity = names, pos, vel
                seen = ctl.counts_now()
                (pub_other if item[3:] == ('other',) else pub).publish(msg)
                if len(item) <= 3 or item[3] == 'restart':
                    last['ns'] = ns
                # one message at a time: the next goes once the controller has taken this
                # one (a count moved), so none is superseded in its queue by the next
                wait = time.monotonic() + 0.2
                while ctl.counts_now() == seen and time.monotonic() < wait:
                    ex.spin_once(timeout_sec=0.002)
            spin(0.15)
            after = ctl.counts_now()
            moved = {k: after[k] - before.get(k, 0) for k in after
                     if after[k] != before.get(k, 0)}
            cmds = got[n_got:]
            safe = all(c.size == len(mech.dampers) and np.all(np.isfinite(c))
                       and np.all(c >= u_lo) and np.all(c <= u_hi) for c in cmds)
            results.append({'case': name, 'expected': counter, 'counters': moved,
                            'commands': len(cmds), 'commands_safe': bool(safe),
                            'ok': bool(safe and moved.get(counter, 0) > 0)})
        ex.shutdown()
        probe.destroy_node()
        other.destroy_node()
        ctl.destroy_node()
    finally:
        rclpy.try_shutdown()
    return results


def main(argv=None):
    """Entry point: run the cases and print the table."""
    from polode_ros.models import resolve_config
    parser = argparse.ArgumentParser(prog='fault_injection', description=__doc__.split('\n')[1])
    parser.add_argument('--params', default='ros_dass_realtime.yaml',
                        help='ROS parameters file of the controller (config name or path)')
    parser.add_argument('--executor', choices=('single', 'events'), default='single',
                        help='the executor the controller and the test nodes spin on')
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args(argv)
    results = run(resolve_config(args.params), executor=args.executor)
    if args.json:
        print(json.dumps(results, indent=1))
    else:
        for r in results:
            print(f"{'ok  ' if r['ok'] else 'FAIL'} {r['case']:<40} {r['counters']} "
                  f"commands {r['commands']} safe {r['commands_safe']}")
    return 0 if all(r['ok'] for r in results) else 1


if __name__ == '__main__':
    sys.exit(main())
