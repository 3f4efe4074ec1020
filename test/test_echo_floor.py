# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The transport floor: a real echo between two processes, timed as the plant times a command."""

import json
import os
import subprocess
import sys

from conftest import ros_domain
import pytest


@pytest.mark.parametrize('executor, qos', [('events', 'sensor_data')])   # bench: the others
def test_echo_round_trips_are_timed_and_counted(executor, qos):
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain(41 + (executor == 'single'))),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_PYTHON_CHECK_FIELDS='1')
    base = [sys.executable, '-m', 'polode_ros.bench.echo_floor']
    args = ['--executor', executor, '--qos', qos]
    echo = subprocess.Popen(base + ['echo'] + args, env=env, stdout=subprocess.PIPE, text=True)
    try:
        ping = subprocess.run(base + ['ping', '--rate', '200', '--seconds', '1.0'] + args,
                              env=env, capture_output=True, text=True, timeout=120)
    finally:
        echo.send_signal(2)
        out, _ = echo.communicate(timeout=30)
    assert ping.returncode == 0, ping.stderr
    r = json.loads(ping.stdout.strip().splitlines()[-1])
    # how many pings a second of 200 Hz sends, and how many a best-effort echo returns, is
    # the machine's share (a timer late under load skips its periods; a starved echo's
    # queue of 5 drops the oldest): counted, not bounded (the bench reports the rates).  The
    # window is judged at each callback's own time, so the warm-up's last tick, run late,
    # can land in it: at most one more than 200 Hz x 1 s (a fresh clone sent 201)
    assert 0 < r['answered'] <= r['sent'] <= 200 + 1
    assert r['answered_in_period'] <= r['answered'] == r['latency_count']
    assert 0 < r['latency_ms_median'] <= r['latency_ms_p99'] <= r['latency_ms_p999']
    assert r['latency_ms_p999'] <= r['latency_ms_max'] + 0.005
    e = json.loads(out.strip().splitlines()[-1])
    assert e['echoed'] >= r['answered'] and e['cpu_percent'] > 0


def test_bad_rate_is_one_line():
    run = subprocess.run([sys.executable, '-m', 'polode_ros.bench.echo_floor', 'ping',
                          '--rate', '0'], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and 'must be positive' in run.stderr
    assert 'Traceback' not in run.stderr
