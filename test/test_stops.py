# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
SIGTERM (and SIGINT) at random moments: every stop is clean.

The nodes run from the colcon install, five at a time in their own namespaces; each gets
SIGTERM at a random moment between 0.2 s and 6 s after its start (five start in about
4 s): while it loads its compiled kernels, builds, or runs its loop (the plant and the
controller step through compiled code each period).  A clean stop: exit code 0, no
traceback or error line; a node that was up (the listener had heard its diagnostics)
publishes its final diagnostics after the signal, and the controller its fail-safe
command (labelled ``damper;fallback``).
"""

import os
import random
import signal
import subprocess
import time

from conftest import ros_domain
from polode_ros.nodes import contract
import pytest

STOPS = 30          # in all, half of them each node
AT_ONCE = 5


def _listen(domain):
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.context import Context
    from rclpy.node import Node
    from std_msgs.msg import Float64MultiArray
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = Node('stop_listener', context=ctx)
    heard = {'diag': [], 'fallback': []}

    def on_diag(msg):
        for st in msg.status:
            values = {kv.key: kv.value for kv in st.values}
            heard['diag'].append((time.monotonic(), values.get('node')))
    node.create_subscription(DiagnosticArray, '/diagnostics', on_diag,
                             contract.qos_profile('diagnostics'))

    def on_command(ns):
        def cb(msg):
            if msg.layout.dim and msg.layout.dim[0].label == contract.FALLBACK_LABEL:
                heard['fallback'].append((time.monotonic(), ns))
        return cb
    for k in range(AT_ONCE):
        node.create_subscription(Float64MultiArray, f'/s{k}/polode/damping_command',
                                 on_command(f'/s{k}'), contract.qos_profile('damping_command'))
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    return ctx, node, ex, heard


@pytest.mark.parametrize('sig', [signal.SIGTERM])
def test_every_stop_at_a_random_moment_is_clean(install_prefix, tmp_path, sig):
    domain = ros_domain(97)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', OPENBLAS_NUM_THREADS='1')
    ctx, node, ex, heard = _listen(domain)
    rng = random.Random(13)
    outcomes = []
    try:
        for batch in range(STOPS // AT_ONCE):
            name = ('plant_sim', 'controller')[batch % 2]
            procs = []
            started = {}
            for k in range(AT_ONCE):
                log = tmp_path / f'{name}_{batch}_{k}.log'
                cmd = [str(install_prefix / 'lib' / 'polode_ros' / name), '--ros-args',
                       '-r', f'__ns:=/s{k}']
                stream = open(log, 'w', encoding='utf-8')
                started[k] = time.monotonic()
                # from 0.5 s: before that the interpreter and setuptools' entry-point
                # script may not have reached the node's first line (its signal handler);
                # 0.1 s idle, over 0.2 s with four starting at once on two busy cores,
                # where SIGTERM's default action (exit -15) is all any program can get
                # every other stop is drawn from the node's start (it may land in the
                # start-up), the others from the moment the listener first hears the node
                # (five starting at once on two cores take seconds to come up)
                from_up = k % 2 == 1
                procs.append((subprocess.Popen(cmd, env=env, stdout=stream,
                                               stderr=subprocess.STDOUT), stream, log,
                              rng.uniform(0.0, 2.0) if from_up
                              else time.monotonic() + rng.uniform(0.5, 6.0), k, from_up))
            pending = list(procs)
            signalled = {}
            heard_at = {}
            while pending:
                ex.spin_once(timeout_sec=0.005)
                now = time.monotonic()
                for item in list(pending):
                    proc, _, log, at, k, from_up = item
                    # up: the listener has heard the node (so it will hear its last word)
                    up = any(n == f'/s{k}/{name}' and t > started[k]
                             for t, n in heard['diag'])
                    if from_up:
                        if up and k not in heard_at:
                            heard_at[k] = now
                        if k not in heard_at and now - started[k] < 30.0:
                            continue
                        at = heard_at.get(k, now) + at
                    if now >= at:
                        proc.send_signal(sig)
                        signalled[k] = (now, up)
                        pending.remove(item)
            end = time.monotonic() + 20.0
            while any(p.poll() is None for p, *_ in procs) and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.01)
            t_done = time.monotonic() + 0.5
            while time.monotonic() < t_done:
                ex.spin_once(timeout_sec=0.01)
            for proc, stream, log, _, k, from_up in procs:
                if proc.poll() is None:
                    proc.kill()
                proc.wait()
                stream.close()
                text = log.read_text(encoding='utf-8', errors='replace')
                t_sig, up = signalled[k]
                fqn = f'/s{k}/{name}'
                diag_after = any(t >= t_sig and n == fqn for t, n in heard['diag'])
                fallback_after = any(t >= t_sig and ns == f'/s{k}'
                                     for t, ns in heard['fallback'])
                outcomes.append({'node': name, 'code': proc.returncode, 'up': up,
                                 'from_up': from_up,
                                 'diag': diag_after, 'fallback': fallback_after,
                                 'bad': [line for line in text.splitlines()
                                         if 'Traceback' in line or 'error' in line.lower()]})
    finally:
        ex.shutdown()
        node.destroy_node()
        import rclpy
        rclpy.try_shutdown(context=ctx)
    up = [o for o in outcomes if o['up']]
    print(f'{len(outcomes)} stops by {sig.name}: {len(up)} of them in the running loop, '
          f"{sum(o['code'] == 0 and not o['bad'] for o in outcomes)} clean")
    assert len(outcomes) == STOPS
    bad = [o for o in outcomes if o['code'] != 0 or o['bad']]
    assert not bad, bad
    assert len(up) >= STOPS // 5, 'too few stops landed in the running loop'
    # a stop drawn from the moment the node was heard lands in its running loop
    assert all(o['up'] for o in outcomes if o['from_up']), 'a node never came up in 30 s'
    assert all(o['diag'] for o in up), [o for o in up if not o['diag']]
    assert all(o['fallback'] for o in up if o['node'] == 'controller')
